#pragma once
// Eigenvalues of a large sparse A in a frequency band, by shift-invert
// Arnoldi (Saad, "Numerical Methods for Large Eigenvalue Problems", 2nd ed.,
// SIAM 2011, ch. 6 and 8).
//
// For a shift sigma = j 2 pi f on the band, the operator
//     Op = (sigma I - A)^{-1}      (KLU factorisation, analysis/sparse_shifted_lu.h)
// has eigenvalues mu = 1 / (sigma - lambda): the eigenvalues of A nearest
// sigma become the largest of Op, which Arnoldi finds first. Each shift runs
// `krylov_dimension` Arnoldi steps (modified Gram-Schmidt with one
// reorthogonalisation) from a random start; the Ritz pairs (lambda =
// sigma - 1/theta, x = V y) whose true residual ||A x - lambda x|| is below
// `tolerance` * ||A||_1 ||x|| are accepted. The next shift is placed at the
// edge of what the current one resolved (the nearest unconverged Ritz value
// along the axis), so shifts march from fmin to fmax; accepted eigenvalues
// are merged (duplicates within 1e-8 relative dropped).
//
// Dense LAPACK (EigenSolver) remains the reference (analysis/eigen_table.h);
// this is for models of thousands of states, where only the modes in a
// band (e.g. the bending modes below 30 Hz) are wanted.
//
// Returns the oscillatory modes: eigenvalues lambda with Im lambda > 0,
// fmin_hz <= |lambda| / (2 pi) <= fmax_hz and damping ratio
// -Re lambda / |lambda| <= max_damping, ascending in |lambda|. Real and
// heavily damped eigenvalues lie far from the shifts on the imaginary axis
// and are not searched for (the dense solve gives them).
// Throws std::invalid_argument "SparseEigenvaluesInBand: <Validate()>" for
// bad options, and unless 0 <= fmin_hz < fmax_hz and A is square;
// std::runtime_error if a shift lands on an eigenvalue (exactly singular).

#include <complex>
#include <string>
#include <vector>

#include <Eigen/SparseCore>

namespace lvlin {

struct BandEigenOptions {
  int krylov_dimension = 60;  ///< Arnoldi steps per shift, >= 2
  double tolerance = 1e-10;   ///< accepted residual relative to ||A||_1 + |lambda|, in (0, 1)
  int max_shifts = 200;       ///< factorisations at most, >= 1
  double max_damping = 0.3;   ///< largest damping ratio returned, in [0, 1]
  unsigned seed = 1;          ///< of the random Arnoldi starts
  /// "" or the first bad field (lib/option_check.h), ranges as above.
  std::string Validate() const;
};

struct BandEigenResult {
  std::vector<std::complex<double>> eigenvalues;
  int shifts = 0;          ///< factorisations used
  int operator_applies = 0;
};

BandEigenResult SparseEigenvaluesInBand(const Eigen::SparseMatrix<double>& a, double fmin_hz,
                                        double fmax_hz, const BandEigenOptions& options = {});

}  // namespace lvlin
