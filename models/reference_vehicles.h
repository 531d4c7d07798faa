#pragma once
// Reference vehicles built in code, for tests, benchmarks and as the
// starting point of shipped cases (cases/liftoff.toml holds the same numbers
// with their sources). The vehicle alone: the analyses to run on it are the
// application's (app/analysis_request.h; the tests' request of this vehicle
// is tests/utilities/reference_requests.h).
//
// VegaLikeLiftoffCase(): a VEGA-like first stage (P80) at lift-off, from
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

#include "models/vehicle_params.h"

namespace lvlin {

VehicleCase VegaLikeLiftoffCase();

/// Gains of a TVC small loop whose command response is the second order of
/// natural frequency omega (rad/s) and damping zeta with unit static gain,
/// for total reflected mass `mass` (kg), load stiffness `load_stiffness`
/// (N/m) and load damping `load_damping` (N s/m, the pivot damping reflected
/// to the actuator), rigid rod (see TvcLoopParams).
///
/// Proportional-integral (the default): the closed loop's third pole p is
/// placed on the zero -integral_gain / position_gain of the command path,
/// p = load_stiffness / (2 zeta omega mass), so that
///   stroke / cmd = omega^2 / (s^2 + 2 zeta omega s + omega^2)
/// exactly and the integral removes the static error against the spring
/// (load disturbances decay with p):
///   rate_gain = mass (2 zeta omega + p) - load_damping,
///   position_gain = (mass (omega^2 + 2 zeta omega p) - load_stiffness) / rate_gain,
///   integral_gain = mass omega^2 p / rate_gain.
/// Proportional (integral = false): the same poles without the integral,
///   rate_gain = 2 zeta omega mass - load_damping,
///   position_gain = (mass omega^2 - load_stiffness) / rate_gain,
/// with static gain 1 - load_stiffness / (mass omega^2).
TvcLoopParams DesignTvcLoop(double omega, double zeta, double mass, double load_stiffness,
                            double load_damping = 0, bool integral = true);

}  // namespace lvlin
