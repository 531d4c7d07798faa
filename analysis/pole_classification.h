#pragma once
// Which side of the imaginary axis each eigenvalue of A (n x n) lies on, as
// far as double precision can tell: the one stability classification of
// poles in lvlin (the eigen table, the open- and closed-loop counts of the
// margins and their Nyquist contour, the disk margins, the reports).
//
// Criterion (LAPACK Users' Guide, 3rd ed., sec. 4.8, the eigenvalue error
// bound of xGEEVX). A is balanced, B = D^-1 P^T A P D (LAPACK dgebal,
// balanc = 'B': a permutation and a diagonal similarity by powers of 2, so B
// has exactly A's eigenvalues). The QR algorithm computes the eigenvalues of
// B + E with ||E|| of the order of eps ||B||, and a simple eigenvalue
// lambda_i moves by at most ||E|| / s_i to first order, s_i = |y_i^H x_i| the
// reciprocal condition number of lambda_i in B (unit right and left
// eigenvectors x_i, y_i; LAPACK RCONDE). Each pole gets the radius
//
//   r_i = kRoundoffFactor * eps * ||B||_1 / s_i          (+inf when s_i = 0)
//
// and is
//   unstable                  Re(lambda_i) >  r_i   (clearly right of the axis)
//   stable                    Re(lambda_i) < -r_i   (clearly left of the axis)
//   within round-off of the   |Re(lambda_i)| <= r_i: rounding alone can put it
//   imaginary axis            on either side; it is neither counted unstable
//                             nor called stable, and is reported apart.
//
// Why balanced, and why per eigenvalue: a diagonal similarity D A D^-1 has
// A's eigenvalues, and balancing maps both to (nearly) the same B, so the
// classification does not depend on the units of the states (an unbalanced
// model with ||A||_1 = 6.5e10 and ||B||_1 = 1e3 has a round-off radius 1e7
// times smaller than a tolerance taken from ||A||). A well-conditioned pole
// at 1e-3 rad/s (s_i near 1, ||B||_1 ~ 1e3) has r_i ~ 1e-12 and is counted;
// the split eigenvalues of a Jordan-like cluster (positions and velocities
// of a rigid body, a double integrator) have s_i ~ |lambda_i|^(m-1) for a
// block of order m, so r_i grows with the split itself and the cluster is
// reported within round-off.
//
// kRoundoffFactor = 100: A itself is known only to a few ulps of ||B||
// (rounding in forming it: a numerical Jacobian's entries of 1e-13 on a
// lift-off model with ||B||_1 = 1.2e3), the QR algorithm adds a backward error
// of p(n) eps ||B|| for a modest p(n), and a Jordan block of order m whose
// data moves by k eps ||B|| splits to a radius delta with delta / r_i ~ m k
// (first-order theory underestimates a defective eigenvalue's motion). On
// the lift-off model the near-zero cluster (roll angle and rate, the two
// lateral drift roots) sits at |Re| = 28 eps ||B|| / s_i and moves by 6% when
// entries below 1e-14 are zeroed; 100 covers it, and keeps r_i below 1e-9
// for every pole with s_i above 2e-2 of a matrix with ||B||_1 up to 1e3 (a
// well-conditioned unstable pole at 1e-3 rad/s is counted).
//
// A pole within round-off of the axis whose |lambda_i| <= r_i is also within
// round-off of the origin (`near_origin`): the Nyquist contour goes round
// the origin there, not round j Im(lambda_i).

#include <complex>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "analysis/eigen_decomposition.h"

namespace lvlin {

enum class PoleSide {
  kStable,    ///< Re(lambda) < -r
  kUnstable,  ///< Re(lambda) > r
  kNearAxis,  ///< |Re(lambda)| <= r: within round-off of the imaginary axis
};

/// "stable", "unstable", "within round-off of the imaginary axis".
std::string ToString(PoleSide side);

struct ClassifiedPole {
  std::complex<double> value;    ///< lambda_i, 1/s (LAPACK's order: conjugates adjacent)
  double rcond = 0.0;            ///< s_i in the balanced matrix
  double roundoff_radius = 0.0;  ///< r_i, 1/s (above)
  PoleSide side = PoleSide::kNearAxis;
  bool near_origin = false;      ///< kNearAxis and |lambda_i| <= r_i
};

struct PoleClassification {
  static constexpr double kRoundoffFactor = 100.0;

  std::vector<ClassifiedPole> poles;
  double balanced_norm_1 = 0.0;  ///< ||B||_1

  int size() const { return static_cast<int>(poles.size()); }
  /// Poles on `side`, leaving out those with |lambda| < slow_limit_rad_s.
  int Count(PoleSide side, double slow_limit_rad_s = 0.0) const;
  Eigen::VectorXcd Values() const;
};

/// The classification of A's eigenvalues (LAPACK dgeevx, through
/// ComputeEigenvalueConditions). Throws std::invalid_argument if `a` is not
/// square or holds NaN/Inf, std::runtime_error if the QR algorithm fails.
PoleClassification ClassifyPoles(const Eigen::MatrixXd& a);

/// The same from a decomposition made by ComputeEigenDecomposition (its
/// eigenvalue conditions; same values). Throws std::invalid_argument if
/// `eig` carries no conditions (value_rcond is not one per eigenvalue).
PoleClassification ClassifyPoles(const EigenDecomposition& eig);

/// The same from eigenvalues, their s_i and ||B||_1 (the criterion above).
/// Throws std::invalid_argument if the sizes differ.
PoleClassification ClassifyPoles(const Eigen::VectorXcd& values, const Eigen::VectorXd& rcond,
                                 double balanced_norm_1);

}  // namespace lvlin
