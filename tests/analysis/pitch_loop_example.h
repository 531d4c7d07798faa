#pragma once
// The shipped example model cases/example/pitch_loop.mat, built in code.
//
// A rigid launcher's pitch plane at maximum dynamic pressure, G7 Table 1
// (A. L. Greensite, NASA CR-826, 1967, "G7"): drift and nozzle inertia neglected, so
//     theta'' = mu_alpha * alpha + mu_c * delta,   alpha = theta + alpha_wind
// with mu_alpha = 3.75 1/s^2 (aerodynamically unstable) and mu_c = 4.54 1/s^2;
// a first-order servo delta' = K_c (delta_c - delta), K_c = 15 1/s (G7's
// low-frequency actuator form); and G7's attitude-plus-rate autopilot
// delta_c = -K_A (theta + K_R theta'), K_A = 2, K_R = 0.4 s, whose sensed
// signal passes a first-order lag omega_f/(s + omega_f), omega_f = 50 rad/s
// (not in G7: it stands for the sensor, filter and computation lags of every
// real loop, and gives the loop its high-frequency phase crossover).
//
// The loop is opened at the actuator command: input `actuator.cmd` is delta_c,
// output `gnc.feedback` is the lagged K_A (theta + K_R q), and the GNC closes
// actuator.cmd = -gnc.feedback, so
//     L(s) = G(gnc.feedback <- actuator.cmd)(s)
//          = K_A (1 + K_R s) omega_f/(s + omega_f) K_c/(s + K_c) mu_c/(s^2 - mu_alpha)
// under unity negative feedback: `lvlin analyze ... --loop actuator.cmd:gnc.feedback`.
// Closed form: L(0) = -K_A mu_c / mu_alpha (gain margin -20 log10(2.4213) =
// -7.68 dB at 0 Hz); phase crossover where atan(K_R w) = atan(w/omega_f) +
// atan(w/K_c), i.e. w^2 = omega_f K_c (1 - (1/omega_f + 1/K_c)/K_R).
//
// States x = [theta, q, delta, f], inputs u = [delta_c, alpha_wind],
// outputs y = [theta, q, delta, alpha, f]; SI units (rad, rad/s).
//
// Regenerate the shipped file (after changing this code on purpose):
//     LVLIN_WRITE_EXAMPLE=1 build/tests/analysis_test_example_case

#include <cmath>
#include <complex>
#include <string>

#include "lib/linear_model.h"

namespace lvlin::example {

struct PitchLoopParams {
  double mu_alpha = 3.75;  ///< 1/s^2, N_alpha l_alpha / J (G7 Table 1)
  double mu_c = 4.54;      ///< 1/s^2, T_c l_c / J (G7 Table 1)
  double K_A = 2.0;        ///< rad/rad, attitude gain (G7 Table 1)
  double K_R = 0.4;        ///< s, rate gain over attitude gain (G7 Table 1)
  double K_c = 15.0;       ///< 1/s, first-order servo bandwidth (G7 Eq. 33 low-frequency form)
  double omega_f = 50.0;   ///< rad/s, sensor/computation lag (not in G7, see above)
};

inline LinearModel PitchLoopModel(const PitchLoopParams& p = {}) {
  LinearModel m;
  m.A.setZero(4, 4);
  m.B.setZero(4, 2);
  m.C.setZero(5, 4);
  m.D.setZero(5, 2);
  // x = [theta, q, delta, f]
  m.A(0, 1) = 1.0;                       // theta' = q
  m.A(1, 0) = p.mu_alpha;                // q' = mu_alpha (theta + alpha_w) + mu_c delta
  m.A(1, 2) = p.mu_c;
  m.B(1, 1) = p.mu_alpha;
  m.A(2, 2) = -p.K_c;                    // delta' = K_c (delta_c - delta)
  m.B(2, 0) = p.K_c;
  m.A(3, 0) = p.omega_f * p.K_A;         // f' = omega_f (K_A (theta + K_R q) - f)
  m.A(3, 1) = p.omega_f * p.K_A * p.K_R;
  m.A(3, 3) = -p.omega_f;
  // y = [theta, q, delta, alpha, f]
  m.C(0, 0) = 1.0;
  m.C(1, 1) = 1.0;
  m.C(2, 2) = 1.0;
  m.C(3, 0) = 1.0;
  m.D(3, 1) = 1.0;
  m.C(4, 3) = 1.0;
  m.state_names = {"body.pitch", "body.rate.q", "nozzle.pitch", "gnc.feedback_lag"};
  m.state_units = {"rad", "rad/s", "rad", "rad"};
  m.input_names = {"actuator.cmd", "wind.alpha"};
  m.input_units = {"rad", "rad"};
  m.output_names = {"body.pitch", "body.rate.q", "nozzle.pitch", "aero.alpha", "gnc.feedback"};
  m.output_units = {"rad", "rad/s", "rad", "rad", "rad"};
  m.provenance.source =
      "rigid launcher pitch loop at max q, G7 Table 1 (NASA CR-826, 1967); "
      "tests/analysis/pitch_loop_example.h";
  m.provenance.lvlin_version = "0.1.0";
  m.provenance.notes =
      "mu_alpha 3.75, mu_c 4.54 1/s^2; servo K_c 15 1/s; autopilot K_A 2, K_R 0.4 s with a "
      "50 rad/s sensor lag; loop opened at actuator.cmd, closed by actuator.cmd = -gnc.feedback";
  return m;
}

/// L(j w) of the example loop, closed form (for tests).
inline std::complex<double> PitchLoopL(double omega, const PitchLoopParams& p = {}) {
  const std::complex<double> s(0.0, omega);
  return p.K_A * (1.0 + p.K_R * s) * p.omega_f / (s + p.omega_f) * p.K_c / (s + p.K_c) * p.mu_c /
         (s * s - p.mu_alpha);
}

}  // namespace lvlin::example
