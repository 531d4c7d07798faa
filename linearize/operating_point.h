#pragma once
// OperatingPoint: where a System is linearised. Produced by Trim() (or built
// by hand from a reference state) and consumed by Linearize().
//
// The point is (t, x, injection): flight time t [s], nonlinear state x (size
// System::num_states()) and the signal injection that holds trimmed signal
// values (a trim may free a signal such as a command offset; see
// linearize/trim.h). An empty injection means nothing is injected.

#include <Eigen/Dense>
#include <limits>
#include <string>

#include "lib/signals.h"

namespace lvlin {

struct OperatingPoint {
  double t = 0.0;                ///< flight time [s]
  Eigen::VectorXd x;             ///< nonlinear state, size num_states()
  SignalInjection injection;     ///< trimmed signal values (may be empty)
  /// Norm of the trimmed (scaled) residuals at x [1/s]; NaN if not trimmed.
  double trim_residual_norm = std::numeric_limits<double>::quiet_NaN();
};

}  // namespace lvlin
