// libFuzzer target: the Nastran punch reader (lib/nastran_punch.h):
// ReadPunchEigenvectors, then ModalConditionFromPunch with the grids of the
// unit test's fixture (400, 966, 1212 for stations sn400, sn966, pivot), once
// with every eigenvector and once with modes 7 to 10 selected.

#include <string>
#include <vector>

#include "lib/nastran_punch.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace lvlin;
  static const std::vector<std::string> stations = {"sn400", "sn966", "pivot"};
  const auto file = fuzz::WriteBytes(fuzz::ScratchFolder() / "modes.pch", fuzz::Bytes(data, size));
  return fuzz::Expect([&] {
    const PunchFile punch = ReadPunchEigenvectors(file);
    PunchMapping all;
    all.station_grids = {{"sn400", 400}, {"sn966", 966}, {"pivot", 1212}};
    all.damping_ratio = 0.005;
    fuzz::Expect([&] { ModalConditionFromPunch(punch, 72.0, stations, all); });
    PunchMapping selected = all;
    for (int mode = 7; mode <= 10; ++mode) selected.modes.push_back({mode, "", std::nullopt, std::nullopt, 1.0});
    selected.expected_mode_count = 10;
    fuzz::Expect([&] { ModalConditionFromPunch(punch, 72.0, stations, selected); });
  });
}
