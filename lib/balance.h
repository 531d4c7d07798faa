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
#include <Eigen/SparseCore>

namespace lvlin {

/// Returns the scaling d (powers of two, |log2 d_i| <= 400) and overwrites
/// a with S^{-1} a S, S = diag(d).
Eigen::VectorXd BalanceInPlace(Eigen::MatrixXd& a);

/// The same on a sparse matrix, visiting its nonzeros only (O(nnz) a sweep):
/// the sparse frequency response takes A balanced, so that its LU's pivot
/// test does not mistake a badly scaled A (a companion-form controller's
/// row of 1e9) for a singular one.
Eigen::VectorXd BalanceInPlace(Eigen::SparseMatrix<double>& a);

}  // namespace lvlin
