#pragma once
// Eigendecomposition of a real square matrix A (n x n) through LAPACK dgeev
// (balancing, Hessenberg reduction, Francis double-shift QR, then right and
// left eigenvectors by back substitution on the Schur form, dtrevc):
//
//   A V = V diag(lambda)          columns v_i of unit 2-norm (dgeev's scaling)
//   W A = diag(lambda) W,  W V = I   rows w_i^T of W = V^{-1} (left eigenvectors)
//
// dgeev returns left eigenvectors u_i with u_i^H A = lambda_i u_i^H and unit
// 2-norm. Rows of V^{-1} are w_i^T = u_i^H / (u_i^H v_i): s_i = |u_i^H v_i| is
// the reciprocal condition number of lambda_i, and with unit v_i the exact
// 1-norm condition number of V follows in O(n^2):
//   rcond = 1 / (||V||_1 ||W||_1).
// No explicit inverse (an O(n^3) complex LU) is formed unless a check fails:
//   - W V = I is probed on a fixed vector x, ||W (V x) - x|| / ||x|| <=
//     kBiorthogonalityTol (1e-8). It fails when an eigenvalue is repeated
//     with a full eigenspace (LAPACK's left and right vectors of one
//     eigenspace need not be biorthogonal) or V is near singular;
//   - rcond <= kDefectiveRcond (1e-10): V is near singular.
// Then V is factored by a pivoted LU, as the eigen table always did: if its
// rcond estimate is at most kDefectiveRcond, A is (numerically) defective,
// e.g. a double integrator, and `left` stays empty; otherwise W = V^{-1}
// (the rows of V^{-1} are one valid choice of left eigenvectors),
// `left_from_inverse` is set and rcond is recomputed from that W. (The LU
// estimate can exceed the exact rcond; deciding by it keeps the defective
// verdict, and so the participation fallback, of the former Eigen path.)
//
// The eigenvalues and vectors come from LAPACK dgeevx with balanc = 'B' and
// sense = 'E' (the same balancing and QR iteration as dgeev), which also
// returns the reciprocal condition number s_i of every eigenvalue of the
// balanced matrix and that matrix's 1-norm: the inputs of the pole
// classification (analysis/pole_classification.h).
//
// Eigenvalues come in LAPACK's order: a complex-conjugate pair is adjacent,
// positive imaginary part first, with exactly equal real parts and opposite
// imaginary parts.
//
// OpenBLAS may use its own threads inside dgeev; the results of this call do
// not depend on the callers' thread counts (lib/parallel_for.h).

#include <complex>

#include <Eigen/Dense>

namespace lvlin {

struct EigenDecomposition {
  /// Below this reciprocal 1-norm condition number of V, A is taken as defective.
  static constexpr double kDefectiveRcond = 1e-10;
  /// Largest accepted ||W V x - x|| / ||x|| before falling back to V^{-1}.
  static constexpr double kBiorthogonalityTol = 1e-8;

  Eigen::VectorXcd values;  ///< lambda_i, 1/s
  Eigen::MatrixXcd right;   ///< V: column i is v_i, unit 2-norm
  Eigen::MatrixXcd left;    ///< W: row i is w_i^T, W V = I; empty when defective()
  double rcond = 0.0;       ///< 1 / (||V||_1 ||W||_1), exact; 0 when defective
  bool left_from_inverse = false;  ///< W is the explicit inverse (see above)
  /// s_i of lambda_i in the balanced matrix (LAPACK RCONDE, in (0, 1]); empty
  /// when the decomposition was not made by ComputeEigenDecomposition.
  Eigen::VectorXd value_rcond;
  double balanced_norm_1 = 0.0;  ///< 1-norm of LAPACK's balanced A (ABNRM)

  int size() const { return static_cast<int>(values.size()); }
  /// True when V is numerically singular (no left eigenvectors).
  bool defective() const { return values.size() > 0 && left.size() == 0; }
};

/// Eigenvalues and right and left eigenvectors of `a` (see above). Throws
/// std::invalid_argument if `a` is not square or holds NaN/Inf, and
/// std::runtime_error if the QR algorithm does not converge.
EigenDecomposition ComputeEigenDecomposition(const Eigen::MatrixXd& a);

/// Eigenvalues only (dgeev without vectors: about half the time). Same order
/// and exceptions as ComputeEigenDecomposition.
Eigen::VectorXcd ComputeEigenvalues(const Eigen::MatrixXd& a);

/// Eigenvalues with the reciprocal condition number s_i of each (LAPACK
/// dgeevx, balanc = 'B', sense = 'E'; the eigenvectors it needs are dropped):
/// the same values and order as ComputeEigenDecomposition.
struct EigenvalueConditions {
  Eigen::VectorXcd values;       ///< lambda_i, 1/s
  Eigen::VectorXd rcond;         ///< s_i in the balanced matrix
  double balanced_norm_1 = 0.0;  ///< 1-norm of the balanced matrix
};
/// Same exceptions as ComputeEigenDecomposition.
EigenvalueConditions ComputeEigenvalueConditions(const Eigen::MatrixXd& a);

/// Cheap (O(n^2)) check that `eig` belongs to `a`: the sizes match and the
/// residual of all eigenpairs at once, ||A V x - V Lambda x||_inf for a fixed
/// x with |x_i| <= 1, is at most 1e-8 n (||A||_1 + max |lambda|). Throws
/// std::invalid_argument naming `who` otherwise.
void CheckEigenDecompositionOf(const Eigen::MatrixXd& a, const EigenDecomposition& eig,
                               const char* who);

}  // namespace lvlin
