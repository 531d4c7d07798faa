#pragma once
// The tests' vehicle, built in code: a simplified rigid VEGA-like first
// stage at lift-off, with the analysis request the tests use on it.
//
//   const VehicleCase c = testing::TestVehicle();
//   const RunCaseResult r = RunCase(c, testing::TestVehicleRequest());
//
// It is NOT the shipped lift-off case. cases/liftoff.toml is lvlin's one
// data set of the reference vehicle, with every number's source
// (docs/references.md); this vehicle keeps the round numbers below, no
// bending modes, no wind and no slice aerodynamics, so that a test's closed
// forms and pinned values stay readable. A test about the shipped vehicle
// loads the case file (tests/utilities/paths.h LVLIN_SOURCE_DIR).
//
// TestVehicle(): a VEGA-like first stage (P80) at lift-off, from
// docs/references.md section 3 where it gives numbers:
//   lift-off mass 137 t, height about 30 m, diameter 3 m; thrust about 2.2 MN
//   at ignition with a 2.45 MN peak (about 250 t) at 7 s, burn about 107 s;
//   nozzle inertia 1.40e3 kg m^2 (taken about the pivot); flexseal stiffness
//   8.709e5 N m/rad, damping 9.97e3 N m s/rad; EMA lever arm 1.35 m, stroke
//   +-0.141 m; roller-screw lead 10 mm; TVC loop about 6.4 Hz, damping 0.7.
// Chosen (no public primary source; plausible and mutually consistent):
//   CG station 12 m -> 17 m, pitch inertia 8.0e6 -> 5.5e6 kg m^2, roll
//   1.6e5 -> 0.9e5 kg m^2, mass history from an Isp of about 280 s; pivot at
//   station 2 m; nozzle mass 800 kg with its CG 0.9 m aft of the pivot;
//   rotor inertia 2e-3 kg m^2; rod stiffness 1e8 N/m and damping 2e4 N s/m
//   (an 80 Hz local mode, 5 % damping); aerodynamic tables of a slender
//   3 m body; IMU at station 26 m; PD attitude controllers K_A = 2,
//   K_R = 0.4 s (G7's example values) with a 0.02 s derivative filter; a
//   pitch programme to 62 deg at burn-out; launch azimuth north.
// TVC gains: with the nozzle load reflected to the actuator (m_L = J_pivot /
// arm^2 = 768 kg, k_L = K_flexseal / arm^2 = 4.78e5 N/m) and the motor-screw
// m_eq = 2e-3 (2 pi / 0.01)^2 = 790 kg, the second-order small loop
//   (m_eq + m_L) s^2 + (K_v + c_L) s + (K_v K_p + k_L),  c_L = C_flexseal / arm^2
// has omega = 2 pi 6.4 rad/s and zeta = 0.7 for K_v = 2 zeta omega (m_eq + m_L)
// - c_L = 8.22e4 N s/m and K_p = ((m_eq + m_L) omega^2 - k_L) / K_v = 24.8 1/s.
// Piston 1 steers yaw (radial +y_B), piston 2 pitch (radial -z_B); both
// extend to turn the nozzle positively.

#include <numbers>
#include <utility>
#include <vector>

#include "app/analysis_request.h"
#include "models/piston.h"
#include "models/tvc_loop_design.h"
#include "models/vehicle_params.h"

namespace lvlin::testing {

constexpr double kTestVehicleDeg = std::numbers::pi / 180.0;

inline Table1D TestVehicleTable(std::vector<double> x, std::vector<double> y) {
  return Table1D(std::move(x), std::move(y));
}

inline VehicleCase TestVehicle() {
  VehicleCase c;
  c.name = "vega-like-liftoff";
  const std::vector<double> t = {0, 20, 40, 60, 80, 100, 107};
  c.mass.mass = TestVehicleTable(t, {137000, 120500, 104500, 88500, 73000, 59500, 56000});
  c.mass.cg_station = TestVehicleTable({0, 107}, {12.0, 17.0});
  Eigen::MatrixXd inertia(2, 6);
  inertia << 1.6e5, 8.0e6, 8.0e6, 0, 0, 0,  //
      0.9e5, 5.5e6, 5.5e6, 0, 0, 0;
  c.mass.inertia = TableVec({0, 107}, inertia);

  c.thrust.thrust = TestVehicleTable({0, 7, 20, 60, 90, 100, 107}, {2.2e6, 2.45e6, 2.25e6, 1.95e6, 1.6e6, 1.1e6, 0.2e6});

  NozzleParams& n = c.nozzle;
  n.pivot_station = 2.0;
  n.mass = 800;
  n.cg_offset = 0.9;
  const double i0 = 1400.0 - n.mass * n.cg_offset * n.cg_offset;  // 752 kg m^2 about the CG
  n.inertia_cg = Eigen::Vector3d(400, i0, i0).asDiagonal();
  n.stiffness_pitch = n.stiffness_yaw = 8.709e5;
  n.damping_pitch = n.damping_yaw = 9.97e3;

  const double arm = 1.35;
  const Eigen::Vector3d pivot(n.pivot_station, 0, 0);
  // piston1: yaw (radial +y_B); piston2: pitch (radial -z_B).
  const std::array<Eigen::Vector3d, 2> radial = {Eigen::Vector3d(0, arm, 0), Eigen::Vector3d(0, 0, -arm)};
  MotorParams motor;  // 2e-3 kg m^2, 10 mm lead
  const double m_load = 1400.0 / (arm * arm);
  const double k_load = n.stiffness_pitch / (arm * arm);
  const double c_load = n.damping_pitch / (arm * arm);
  const TvcLoopParams loop =
      DesignTvcLoop(2.0 * std::numbers::pi * 6.4, 0.7, MotorEquivalentMass(motor) + m_load, k_load, c_load);
  for (int i = 0; i < 2; ++i) {
    PistonParams& p = c.pistons[i];
    p.attach = pivot + radial[i];
    p.anchor = pivot + radial[i] + Eigen::Vector3d(1.2, 0, 0);
    p.rod_stiffness = 1.0e8;
    p.rod_damping = 2.0e4;
    p.motor = motor;
    p.loop = loop;
    p.loop.stroke_limit = 0.141;
    p.loop.rate_limit = 0.4;
  }

  AeroParams& a = c.aero;
  a.reference_area = std::numbers::pi * 1.5 * 1.5;
  a.cn_alpha = TestVehicleTable({0, 0.8, 1.0, 1.5, 2.5, 4.0}, {2.3, 2.5, 2.9, 3.0, 2.7, 2.5});
  a.ca = TestVehicleTable({0, 0.8, 1.05, 1.5, 2.5, 4.0}, {0.35, 0.38, 0.75, 0.60, 0.45, 0.35});
  a.cp_station = TestVehicleTable({0, 1.0, 2.0, 4.0}, {20.5, 19.5, 19.0, 18.5});

  c.imu.station = 26.0;

  c.gnc.pitch = Pd(2.0, 0.8, 0.02);
  c.gnc.yaw = Pd(2.0, 0.8, 0.02);
  c.gnc.roll = Gain(0);
  c.gnc.pitch_programme =
      TestVehicleTable({0, 5, 15, 30, 50, 75, 107}, {0, 0, 5 * kTestVehicleDeg, 18 * kTestVehicleDeg, 35 * kTestVehicleDeg, 50 * kTestVehicleDeg, 62 * kTestVehicleDeg});

  c.launch.azimuth = 0;
  return c;
}

/// The request of TestVehicle(): linearised at lift-off (t = 0, the
/// case's initial state), GNC open at gnc.piston_cmd, the piston commands
/// and the wind disturbance in, the nozzle, piston, hinge, attitude,
/// aerodynamic and GNC signals out; Bode pairs from piston1.cmd to
/// nozzle.yaw and piston2.force; the GNC pitch and yaw loops broken at the
/// channel commands and the two actuator loops at the motor commands.
inline AnalysisRequest TestVehicleRequest() {
  AnalysisRequest r;
  r.flight_time = 0;
  r.inputs = {"piston1.cmd", "piston2.cmd", "wind.disturbance.y", "wind.disturbance.z"};
  r.outputs = {"nozzle.pitch", "nozzle.yaw", "piston1.pos", "piston2.pos", "piston1.force",
               "piston2.force", "nozzle.hinge_force.x", "nozzle.hinge_force.y", "nozzle.hinge_force.z",
               "nozzle.hinge_torque.x", "nozzle.hinge_torque.y", "nozzle.hinge_torque.z", "body.pitch",
               "body.yaw", "body.roll", "body.rate.p", "body.rate.q", "body.rate.r", "imu.att.pitch",
               "imu.att.yaw", "imu.rate.q", "imu.rate.r", "aero.alpha", "aero.beta", "gnc.pitch_cmd",
               "gnc.yaw_cmd", "gnc.piston_cmd"};
  r.openings = {"gnc.piston_cmd"};
  r.bode = {{"piston1.cmd", "nozzle.yaw"}, {"piston1.cmd", "piston2.force"}};
  r.loops = {{"gnc.pitch", "gnc.pitch_cmd", "gnc.pitch_cmd", {"gnc.pitch_cmd"}, -1.0},
             {"gnc.yaw", "gnc.yaw_cmd", "gnc.yaw_cmd", {"gnc.yaw_cmd"}, -1.0},
             {"actuator.piston1", "piston1.motor_cmd", "piston1.motor_cmd", {"piston1.motor_cmd"}, -1.0},
             {"actuator.piston2", "piston2.motor_cmd", "piston2.motor_cmd", {"piston2.motor_cmd"}, -1.0}};
  return r;
}

}  // namespace lvlin::testing
