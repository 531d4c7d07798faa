#pragma once
// Mixed-precision iterative refinement of a shifted solve (s I - A) X = B and
// the output Y = D + C X that the frequency response needs.
//
// Why: an output that is a small difference of large state contributions (a
// piston's force from the other piston's command: k (stroke - nozzle
// rotation x arm), both terms a thousand times the difference) loses the
// digits the cancellation takes. A solve with a normwise backward error of
// eps leaves x with an error of eps ||x|| in every component, and the output
// inherits kappa_y eps with kappa_y = (|C| |x|) / |C x|; on the heavy-lift
// case kappa_y reaches 1e8 and the Hessenberg path was off by 2e-2.
//
// Method (Wilkinson's refinement with the residual in higher precision;
// Higham, "Accuracy and Stability of Numerical Algorithms", 2nd ed., ch. 12):
//   1. X0 from the method's own factorisation, in double.
//   2. Repeat: R = B - (s I - A) X with every product exact and the sums in
//      double-double arithmetic (about 106 bits, at double speed: Dekker's
//      product and Knuth's two-sum), rounded to double; dX = (s I - A)^{-1} R
//      by the same factorisation; X += dX, X held in extended precision
//      (long double, a 64-bit significand on x86-64).
//   3. Y = D + C X the same way, after every step. Stop when the
//      step changed no output by more than `tolerance` of its value, when the
//      relative change stops halving (the outputs whose exact value is below
//      the extended precision's reach: physically zero couplings at 1e-27), or
//      after max_steps.
// Each step costs one residual (O(nnz(A)) sparse, O(n^2) dense, per column)
// and one solve with the existing factors; a well-conditioned output stops
// after one step, as the plain fixed-precision refinement did.

#include <complex>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Dense>
#include <Eigen/SparseCore>

namespace lvlin {

using ExtendedComplex = std::complex<long double>;

/// An n x k block of complex vectors in extended precision, column-major.
class ExtendedBlock {
 public:
  ExtendedBlock() = default;
  ExtendedBlock(Eigen::Index rows, Eigen::Index cols)
      : rows_(rows), cols_(cols), v_(static_cast<size_t>(rows * cols)) {}
  /// The block of a double-precision one, exactly.
  explicit ExtendedBlock(const Eigen::MatrixXcd& x);

  Eigen::Index rows() const { return rows_; }
  Eigen::Index cols() const { return cols_; }
  ExtendedComplex& operator()(Eigen::Index i, Eigen::Index j) { return v_[Index(i, j)]; }
  const ExtendedComplex& operator()(Eigen::Index i, Eigen::Index j) const { return v_[Index(i, j)]; }

  /// this += dx (dx exact in double).
  void Add(const Eigen::MatrixXcd& dx);
  /// Rounded to double.
  Eigen::MatrixXcd Rounded() const;

 private:
  size_t Index(Eigen::Index i, Eigen::Index j) const { return static_cast<size_t>(j * rows_ + i); }
  Eigen::Index rows_ = 0, cols_ = 0;
  std::vector<ExtendedComplex> v_;
};

/// R = B - (s I - A) X in extended precision, rounded to double (n x k).
Eigen::MatrixXcd ExtendedResidual(const Eigen::MatrixXd& a, std::complex<double> s,
                                  const Eigen::MatrixXcd& b, const ExtendedBlock& x);
Eigen::MatrixXcd ExtendedResidual(const Eigen::SparseMatrix<double>& a, std::complex<double> s,
                                  const Eigen::MatrixXcd& b, const ExtendedBlock& x);

/// Y = D + C X in extended precision (p x k); d holds the k columns of D.
ExtendedBlock ExtendedOutput(const Eigen::MatrixXd& c, const Eigen::MatrixXd& d,
                             const ExtendedBlock& x);
ExtendedBlock ExtendedOutput(const Eigen::SparseMatrix<double>& c, const Eigen::MatrixXd& d,
                             const ExtendedBlock& x);

struct MixedPrecisionRefinementOptions {
  /// Refinement steps after the first solve, at most.
  int max_steps = 4;
  /// Stop once no output moved by more than this fraction of its value.
  double tolerance = 1e-13;
  /// "" or the first bad field (lib/option_check.h): max_steps >= 0,
  /// tolerance in (0, 1].
  std::string Validate() const;
};

/// |Y_new - Y_old| / |Y_new| per entry, column-major (0 where both are
/// exactly zero, +inf where only the new one is).
std::vector<double> RelativeChanges(const ExtendedBlock& y_old, const ExtendedBlock& y_new);

/// Steps 2 and 3 of the header: refines X0 (= solve(B) already done by the
/// caller, who also judged whether s is a pole) and returns Y = D + C X,
/// rounded to double. `solve(R)` overwrites R (n x k, double) with
/// (s I - A)^{-1} R using the caller's factorisation. With refine false, Y of X0.
/// Throws std::invalid_argument "RefinedOutput: <Validate()>" for bad options.
template <class MatrixA, class MatrixC, class Solve>
Eigen::MatrixXcd RefinedOutput(const MatrixA& a, const MatrixC& c, const Eigen::MatrixXd& d,
                               std::complex<double> s, const Eigen::MatrixXcd& b,
                               const Eigen::MatrixXcd& x0, Solve&& solve, bool refine,
                               const MixedPrecisionRefinementOptions& options = {}) {
  if (const std::string problem = options.Validate(); !problem.empty())
    throw std::invalid_argument("RefinedOutput: " + problem);
  ExtendedBlock x(x0);
  ExtendedBlock y = ExtendedOutput(c, d, x);
  if (!refine) return y.Rounded();
  // An entry is settled once its change is below the tolerance or no longer
  // halves; refinement goes on while any entry is not settled.
  std::vector<double> previous;
  std::vector<char> settled;
  for (int step = 0; step < options.max_steps; ++step) {
    Eigen::MatrixXcd dx = ExtendedResidual(a, s, b, x);
    solve(dx);
    x.Add(dx);
    ExtendedBlock y_new = ExtendedOutput(c, d, x);
    const std::vector<double> change = RelativeChanges(y, y_new);
    y = std::move(y_new);
    if (settled.empty()) settled.assign(change.size(), 0);
    bool done = true;
    for (size_t i = 0; i < change.size(); ++i) {
      if (change[i] <= options.tolerance || (step > 0 && !(change[i] < 0.5 * previous[i]))) {
        settled[i] = 1;
      }
      done = done && settled[i];
    }
    if (done) break;
    previous = change;
  }
  return y.Rounded();
}

}  // namespace lvlin
