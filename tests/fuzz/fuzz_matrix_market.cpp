// libFuzzer target: the Matrix Market form of a linear model
// (lib/matrix_market_io.h ReadMatrixMarket, CHOLMOD behind a line scan): one
// input split into A.mtx, B.mtx, C.mtx, D.mtx and names.json at the byte
// 0x1e (tests/fuzz/fuzz_support.h).

#include "lib/matrix_market_io.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace lvlin;
  const auto dir = fuzz::WriteFiles(fuzz::ScratchFolder() / "mtx", fuzz::Bytes(data, size),
                                    {"A.mtx", "B.mtx", "C.mtx", "D.mtx", "names.json"});
  return fuzz::Expect([&] { ReadMatrixMarket(dir); });
}
