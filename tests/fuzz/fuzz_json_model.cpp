// libFuzzer target: the JSON model (lib/json_io.h ReadJson).

#include "lib/json_io.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace lvlin;
  const auto file = fuzz::WriteBytes(fuzz::ScratchFolder() / "model.json", fuzz::Bytes(data, size));
  return fuzz::Expect([&] { ReadJson(file); });
}
