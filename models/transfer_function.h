#pragma once
// SISO transfer functions for the GNC attitude controller and filters, and
// their state-space realisation for the nonlinear plant.
//
//   G(s) = (b_0 s^m + ... + b_m) / (a_0 s^n + ... + a_n),   m <= n, a_0 != 0
//
// Coefficients in DESCENDING powers of s (MATLAB's tf(num, den) order).
// Frequencies are in rad/s here; the case file gives Hz (`_hz` keys) and
// converts at the edge.
//
// Realize() gives the controllable canonical form (n states):
//   with a_0 normalised to 1 and D = b_0 / a_0 (zero for m < n), the strictly
//   proper remainder N(s) - D A(s) = c_1 s^(n-1) + ... + c_n and
//       A = [ 0     1      0   ...  0  ]     B = [0 ... 0 1]^T   (n x 1)
//           [ ...                   1  ]     C = [c_n ... c_1]   (1 x n)
//           [-a_n -a_(n-1) ...   -a_1  ]     D   scalar
//   (n x n). State x_1 is the output of 1/A(s) applied to u, x_(k+1) = x_k'.
// A static gain (n = 0) realises as 0 states and D = b_0 / a_0.

#include <Eigen/Dense>
#include <complex>
#include <vector>

#include "lib/errors.h"

namespace lvlin {

struct TransferFunction {
  std::vector<double> num;  ///< numerator, descending powers of s
  std::vector<double> den;  ///< denominator, descending powers of s
};

struct SisoStateSpace {
  Eigen::MatrixXd A;     ///< n x n
  Eigen::VectorXd B;     ///< n
  Eigen::RowVectorXd C;  ///< 1 x n
  double D = 0;
  int order() const { return static_cast<int>(A.rows()); }
};

/// The diagonal similarity x = S z (powers of two) that balances the
/// realisation: lib/balance.h on [A B; C 0], the input and output unscaled.
/// In z the entries are of the size of the poles, where a high-order
/// companion form's span ten decades (a PD with two second-order filters:
/// a_n ~ 1e9, C ~ 1e8). The plant scales its controller states' Jacobian
/// steps by S, so that a step moves the command by as little as any other
/// state's step does; with one step for every controller state, a
/// companion form's step moved the command by radians, into the actuator's
/// limits, and the linear model of a channel closed inside the plant came
/// out wrong.
Eigen::VectorXd BalancingScale(const SisoStateSpace& ss);

/// Controllable canonical realisation (see above). Leading zeros of the
/// numerator are dropped. Throws InputError at `where` when the denominator
/// is empty or its leading coefficient is 0, when the numerator's degree
/// exceeds the denominator's (improper) or when a coefficient is not finite.
SisoStateSpace Realize(const TransferFunction& tf, const InputLocation& where = {});

/// G(s) by Horner's rule.
std::complex<double> Evaluate(const TransferFunction& tf, std::complex<double> s);
/// C (sI - A)^-1 B + D.
std::complex<double> Evaluate(const SisoStateSpace& ss, std::complex<double> s);

/// Static gain k.
TransferFunction Gain(double k);
/// Series connection a(s) b(s) (polynomial products).
TransferFunction Cascade(const TransferFunction& a, const TransferFunction& b);
/// PD with a first-order filter on the derivative:
///   kp + kd s / (tau s + 1) = ((kp tau + kd) s + kp) / (tau s + 1);
/// tau = 0 (no filter) is allowed only with kd = 0 (else improper, InputError).
TransferFunction Pd(double kp, double kd, double tau_filter_s);
/// PID with a filtered derivative:
///   kp + ki / s + kd s / (tau s + 1)
///   = ((kp tau + kd) s^2 + (kp + ki tau) s + ki) / (tau s^2 + s).
TransferFunction Pid(double kp, double ki, double kd, double tau_filter_s);
/// First-order lag 1 / (tau s + 1).
TransferFunction FirstOrderLag(double tau_s);
/// General second-order section, unit gain at s = 0:
///   (s^2/wn^2 + 2 zn s/wn + 1) / (s^2/wd^2 + 2 zd s/wd + 1)
/// (wn, wd in rad/s > 0, zn >= 0, zd > 0; InputError otherwise).
TransferFunction SecondOrderFilter(double num_omega_rad_s, double num_zeta, double den_omega_rad_s,
                                   double den_zeta);
/// Notch at omega: SecondOrderFilter(omega, zeta_num, omega, zeta_den); the depth
/// at omega is zeta_num / zeta_den.
TransferFunction Notch(double omega_rad_s, double zeta_num, double zeta_den);
/// Second-order low-pass omega^2 / (s^2 + 2 zeta omega s + omega^2).
TransferFunction LowPass2(double omega_rad_s, double zeta);

}  // namespace lvlin
