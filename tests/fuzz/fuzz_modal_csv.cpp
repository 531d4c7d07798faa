// libFuzzer target: the modal CSV of one flight condition (lib/modal_data.h
// ReadModalCsv) for the stations of the shipped lift-off case (the seeds are
// its mode files), without and with one load station.

#include <string>
#include <vector>

#include "lib/modal_data.h"
#include "tests/fuzz/fuzz_support.h"

namespace {

std::vector<std::string> LiftoffStations() {
  std::vector<std::string> s = {"pivot", "piston1.anchor", "piston2.anchor", "imu"};
  for (int i = 1; i <= 30; ++i) s.push_back((i < 10 ? "slice0" : "slice") + std::to_string(i));
  return s;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace lvlin;
  static const std::vector<std::string> stations = LiftoffStations();
  const auto file = fuzz::WriteBytes(fuzz::ScratchFolder() / "modes.csv", fuzz::Bytes(data, size));
  fuzz::Expect([&] { ReadModalCsv(file, 0.0, stations, {}); });
  return fuzz::Expect([&] { ReadModalCsv(file, 0.0, stations, {"slice12"}); });
}
