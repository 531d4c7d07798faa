#pragma once
// Ridders' polynomial extrapolation of a central difference (C. J. F. Ridders,
// "Accurate computation of F'(x) and F'(x)F''(x)", Adv. Eng. Software 4(2),
// 1982; Numerical Recipes 3rd ed. section 5.7, routine dfridr).
//
// For a smooth vector function g(s) of one scalar s, the central difference
//     D(h) = (g(h) - g(-h)) / (2h) = g'(0) + c2 h^2 + c4 h^4 + ...
// is evaluated for a decreasing sequence h_k = h0 / con^k and extrapolated to
// h -> 0 in a Neville tableau (each column removes one more even power of h).
// The estimate returned is the tableau entry whose difference from its
// neighbours is smallest, and that difference is the error estimate. Unlike a
// single central difference it does not depend on guessing the optimal step:
// h0 should be "large" (the scale over which g varies, not a small number).
//
// This is lvlin's independent check of the central-difference Jacobians, and
// the method used where a derivative of a cheap function (a chart map of the
// state manifold) must be accurate to near round-off.
//
// Every component is extrapolated independently (its own best entry and error).
// Costs 2 * table_size evaluations of g at most; stops early when the error
// grows (round-off has taken over).

#include <Eigen/Dense>
#include <functional>
#include <string>

namespace lvlin {

struct RiddersOptions {
  /// Step reduction factor between tableau rows. 1.4 is dfridr's value: a
  /// ratio close to 1 keeps successive steps correlated so extrapolation works,
  /// but too close wastes evaluations.
  double con = 1.4;
  /// Maximum number of step sizes (dfridr's NTAB = 10): h shrinks at most by
  /// con^9 ~ 21 from h0.
  int table_size = 10;
  /// Stop once the highest-order estimate moved by more than safe x the best
  /// error so far (dfridr's SAFE = 2): round-off now dominates.
  double safe = 2.0;
  /// "" or the first bad field (lib/option_check.h): con > 1 (the step must
  /// shrink), table_size >= 2 (one row extrapolates nothing), safe > 1.
  std::string Validate() const;
};

struct RiddersResult {
  Eigen::VectorXd derivative;  ///< g'(0), size of g
  Eigen::VectorXd error;       ///< estimated absolute error of each component
  int evaluations = 0;         ///< calls of g
};

/// g'(0) of g: R -> R^k by Ridders' extrapolation starting at step h0 > 0.
/// Throws std::invalid_argument if h0 <= 0, the options are not valid
/// ("RiddersDerivative: <Validate()>") or g's size changes between calls.
RiddersResult RiddersDerivative(const std::function<Eigen::VectorXd(double)>& g, double h0,
                                const RiddersOptions& options = {});

}  // namespace lvlin
