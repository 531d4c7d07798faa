// libFuzzer target: the MATLAB .mat reader (lib/mat_io.h ReadMat: the level 5
// layout check of lib/mat5_layout.h, then libmatio).

#include "lib/mat_io.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace lvlin;
  const auto file = fuzz::WriteBytes(fuzz::ScratchFolder() / "model.mat", fuzz::Bytes(data, size));
  return fuzz::Expect([&] { ReadMat(file); });
}
