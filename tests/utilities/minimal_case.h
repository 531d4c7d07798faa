#pragma once
// Small valid case files shared by the case-reader tests
// (tests/models/test_case_loader.cpp: the vehicle's sections;
// tests/app/test_analysis_request.cpp: [analysis]). Their line numbers are
// pinned by the messages the tests expect.

#include <gtest/gtest.h>

#include <string>

namespace lvlin::testing {

/// A small valid case, every required key once (the tests pin its line numbers).
inline constexpr const char* kMinimalCase = R"([mass]
time_s = [0.0, 10.0]
mass_kg = [1000.0, 900.0]
cg_station_m = [5.0, 5.5]
Jxx_kg_m2 = [100.0, 90.0]
Jyy_kg_m2 = [5000.0, 4500.0]
Jzz_kg_m2 = [5000.0, 4500.0]

[thrust]
time_s = [0.0, 10.0]
thrust_N = [20000.0, 20000.0]

[nozzle]
pivot_station_m = 1.0
mass_kg = 10.0
cg_offset_m = 0.2
inertia_cg_kg_m2 = [1.0, 2.0, 2.0]
stiffness_Nm_rad = 1000.0
damping_Nms_rad = 10.0

[piston1]
anchor_m = [1.5, 0.3, 0.0]
attach_m = [0.9, 0.3, 0.0]
rod_stiffness_N_m = 1.0e7
rod_damping_Ns_m = 100.0

[piston1.loop]
position_gain_1_s = 40.0
rate_gain_Ns_m = 1000.0

[piston2]
anchor_m = [1.5, 0.0, 0.3]
attach_m = [0.9, 0.0, 0.3]
rod_stiffness_N_m = 1.0e7

[piston2.loop]
position_gain_1_s = 40.0
rate_gain_Ns_m = 1000.0

[aero]
reference_area_m2 = 0.5
mach = [0.0, 1.0]
cn_alpha_1_rad = [2.0, 3.0]
ca = [0.3, 0.5]
cp_station_m = [7.0, 7.5]

[imu]
station_m = 8.0

[analysis]
inputs = ["piston1.cmd", "piston2.cmd"]
outputs = ["nozzle.yaw", "piston2.force"]
openings = ["gnc.piston_cmd"]
)";

/// `text` with the one occurrence of `from` replaced by `to` (fails the
/// test otherwise).
inline std::string EditCase(std::string text, const std::string& from, const std::string& to) {
  const size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  EXPECT_EQ(text.find(from, at + 1), std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

/// The minimal case with two nozzles: "core" on the axis and "side" off it.
inline std::string TwoNozzleCase() {
  const std::string m = kMinimalCase;
  const size_t from = m.find("[thrust]"), to = m.find("[aero]");
  std::string nozzles;
  const char* names[2] = {"core", "side"};
  const char* pivots[2] = {"[1.0, 0.0, 0.0]", "[1.0, 0.5, 0.0]"};
  for (int k = 0; k < 2; ++k) {
    const std::string y = k == 0 ? "0.0" : "0.5";
    const std::string y1 = k == 0 ? "0.3" : "0.8";
    nozzles += std::string("[[nozzles]]\nname = \"") + names[k] + "\"\npivot_m = " + pivots[k] +
               "\nmass_kg = 10.0\ncg_offset_m = 0.2\ninertia_cg_kg_m2 = [1.0, 2.0, 2.0]\n"
               "stiffness_Nm_rad = 1000.0\ndamping_Nms_rad = 10.0\n\n"
               "[nozzles.thrust]\ntime_s = [0.0, 10.0]\nthrust_N = [10000.0, " +
               (k == 0 ? "10000.0" : "0.0") + "]\n\n"
               "[nozzles.piston1]\nanchor_m = [1.5, " + y1 + ", 0.0]\nattach_m = [0.9, " + y1 +
               ", 0.0]\nrod_stiffness_N_m = 1.0e7\n\n[nozzles.piston1.loop]\nposition_gain_1_s = 40.0\n"
               "rate_gain_Ns_m = 1000.0\n\n"
               "[nozzles.piston2]\nanchor_m = [1.5, " + y + ", 0.3]\nattach_m = [0.9, " + y +
               ", 0.3]\nrod_stiffness_N_m = 1.0e7\n\n[nozzles.piston2.loop]\nposition_gain_1_s = 40.0\n"
               "rate_gain_Ns_m = 1000.0\n\n";
  }
  std::string out = m.substr(0, from) + nozzles + m.substr(to);
  out = EditCase(out, "inputs = [\"piston1.cmd\", \"piston2.cmd\"]", "inputs = [\"core.piston1.cmd\", \"side.piston2.cmd\"]");
  out = EditCase(out, "outputs = [\"nozzle.yaw\", \"piston2.force\"]", "outputs = [\"core.nozzle.yaw\", \"side.piston2.force\"]");
  return out;
}

}  // namespace lvlin::testing
