#pragma once
// Exact diagonal balancing of a square matrix (Parlett and Reinsch 1969,
// "Balancing a matrix for calculation of eigenvalues and eigenvectors";
// LAPACK dgebal, job 'S'): a similarity by powers of two, so it changes no
// eigenvalue and rounds nothing, that brings each index's off-diagonal row
// and column 1-norms within a factor of two of each other. The frequency
// response and the loop scan forms balance A before their reductions
// (analysis/); the plant sizes the Jacobian steps of each GNC controller
// by the balancing of its companion form, which spans ten decades
// (models/transfer_function.h BalancingScale).

#include <Eigen/Dense>

namespace lvlin {

/// Returns the scaling d (powers of two, |log2 d_i| <= 400) and overwrites
/// a with S^{-1} a S, S = diag(d).
Eigen::VectorXd BalanceInPlace(Eigen::MatrixXd& a);

}  // namespace lvlin
