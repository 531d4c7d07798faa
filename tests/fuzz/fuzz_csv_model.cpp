// libFuzzer target: the CSV form of a linear model (lib/csv_io.h
// ReadCsvModel): one input split into A.csv, B.csv, C.csv, D.csv and
// names.json at the byte 0x1e (tests/fuzz/fuzz_support.h).

#include "lib/csv_io.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace lvlin;
  const auto dir = fuzz::WriteFiles(fuzz::ScratchFolder() / "csv", fuzz::Bytes(data, size),
                                    {"A.csv", "B.csv", "C.csv", "D.csv", "names.json"});
  return fuzz::Expect([&] { ReadCsvModel(dir); });
}
