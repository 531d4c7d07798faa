#pragma once
// Frequency response of a LinearModel
//
//     G(s) = C (s I - A)^{-1} B + D,      s = j omega,  omega = 2 pi f
//
// | matrix | rows x cols | meaning                               |
// |--------|-------------|---------------------------------------|
// | A      | n x n       | state matrix                          |
// | B      | n x m       | input matrix                          |
// | C      | p x n       | output matrix                         |
// | D      | p x m       | feedthrough                           |
// | G(s)   | p x m       | G(s)(i, j): output i over input j     |
//
// Method (Laub, "Efficient multivariable frequency response computations",
// IEEE TAC 26(2), 1981):
//   1. Balance A by an exact diagonal similarity with powers of two
//      (Parlett-Reinsch, as LAPACK dgebal 'S'): A_b = T^{-1} A T, B_b = T^{-1} B,
//      C_b = C T. No rounding: G is unchanged bit for bit, and the badly
//      scaled states of a launcher model (piston motor angle next to attitude)
//      no longer dominate the backward error of step 2.
//   2. Reduce A_b once to upper Hessenberg form, A_b = Q H Q^T (Householder,
//      Eigen::HessenbergDecomposition), O(n^3) once.
//   3. Per frequency solve (s I - H) z = Q^T B_b by Gaussian elimination with
//      partial pivoting specialised to Hessenberg matrices, O(n^2) per
//      frequency instead of O(n^3) for a dense LU, then G = (C_b Q) z + D.
//   4. Optionally one step of fixed-precision iterative refinement on the
//      balanced original system: r = B_b - (s I - A_b) Q z, z += (sI-H)^{-1} Q^T r.
//      It removes the Hessenberg reduction's backward error from the result
//      (tests/analysis/test_frequency_response.cpp shows when it matters) at
//      about twice the cost per frequency.
//
// Accuracy: near a lightly damped mode (damping ratio zeta) the relative error
// is about eps * ||A|| / (zeta * omega_n), i.e. 1e-12 for zeta = 0.001; the
// tests check 1e-9 against closed forms right at resonance.
//
// Large sparse models (analysis/sparse_shifted_lu.h): A held as a sparse
// matrix, (s I - A) factorised at each frequency by KLU (complex) with the
// symbolic analysis and fill-reducing ordering done once; B and C applied
// sparsely; one step of iterative refinement with the sparse residual, as on
// the dense path. Memory O(nnz(A) + nnz(L + U)), no n x n array. For a
// flexible launcher model (lightly damped 2 x 2 modal blocks bordered by dense
// rigid-body/actuator rows and columns) the LU fill stays in the border.
// `FrequencyResponseMethod::kAuto` chooses it for n >= sparse_min_states and
// nnz(A) <= sparse_max_density * n^2 (see ChooseFrequencyResponseMethod).
//
// A pole (numerically) on the imaginary axis at an evaluated frequency makes
// sI - A singular: evaluation throws InputError naming the frequency
// ("integrator" at 0 Hz), it never returns Inf or NaN.

#include <complex>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Dense>
#include <Eigen/SparseCore>
#include <memory>

#include "lib/linear_model.h"

namespace lvlin {

/// n frequencies from fmin_hz to fmax_hz (both included), equally spaced in
/// log10(f). Throws std::invalid_argument unless 0 < fmin_hz < fmax_hz and n >= 2.
std::vector<double> LogGridHz(double fmin_hz, double fmax_hz, int n);

/// A logarithmic frequency grid as the user writes it: "MIN:MAX:N" in Hz.
struct FrequencyGridSpec {
  double fmin_hz = 0.01;
  double fmax_hz = 100.0;
  int n = 500;
};

/// Parses "MIN:MAX:N" (e.g. "0.01:100:500"). Throws InputError naming `--hz`
/// for malformed text, non-numeric or non-finite fields, MIN <= 0, MAX <= MIN
/// or N < 2 (or N not an integer).
FrequencyGridSpec ParseHzSpec(std::string_view text);

/// The grid of a spec: LogGridHz(spec.fmin_hz, spec.fmax_hz, spec.n).
std::vector<double> LogGridHz(const FrequencyGridSpec& spec);

/// How G(s) is evaluated: dense balanced Hessenberg (O(n^3) once, O(n^2) per
/// frequency, memory O(n^2)) or sparse KLU (O(nnz) work and memory per
/// frequency for bordered block-diagonal A), or chosen automatically.
enum class FrequencyResponseMethod { kAuto, kHessenberg, kSparse };

/// "auto", "dense" (Hessenberg) or "sparse".
std::string_view ToString(FrequencyResponseMethod method);
/// Parses "auto", "dense" or "sparse"; InputError naming `--method` otherwise.
FrequencyResponseMethod ParseFrequencyResponseMethod(std::string_view text);

struct FrequencyResponseOptions {
  /// Exact power-of-two diagonal balancing of A before the Hessenberg
  /// reduction. Off only to demonstrate why it is on. (Hessenberg path only:
  /// the sparse path's LU is row-scaled by KLU and needs no similarity.)
  bool balance = true;
  /// One step of iterative refinement on the (balanced) original system.
  /// On by default on both paths: without it the Hessenberg path's error at
  /// the resonance of a lightly damped mode of a badly scaled model is ~1e-6
  /// (tests/analysis/test_frequency_response.cpp), with it ~1e-10.
  bool iterative_refinement = true;
  FrequencyResponseMethod method = FrequencyResponseMethod::kAuto;
  /// kAuto picks kSparse when n >= sparse_min_states and
  /// nnz(A) <= sparse_max_density * n^2.
  int sparse_min_states = 150;
  double sparse_max_density = 0.15;
};

/// The method kAuto resolves to for a model with n states and nnz nonzeros in
/// A (an explicit kHessenberg or kSparse is returned unchanged).
FrequencyResponseMethod ChooseFrequencyResponseMethod(int n, long nnz,
                                                      const FrequencyResponseOptions& options);

/// A state-space model held sparse (no n x n array anywhere), for models too
/// large to store densely. Sizes as for LinearModel.
struct SparseStateSpace {
  Eigen::SparseMatrix<double> A, B, C;
  Eigen::MatrixXd D;
};

/// The sparse form of a model's A, B, C (exact zeros dropped) and its D.
SparseStateSpace ToSparseStateSpace(const LinearModel& model);

class ShiftedSparseLu;

/// Evaluates G(s) repeatedly for one model. Hessenberg path: the O(n^3)
/// reductions are done once in the constructor, each evaluation costs
/// O(n^2 (m + p)). Sparse path: the KLU symbolic analysis is done once, each
/// evaluation costs one sparse numeric factorisation and two solves.
///
/// Const and thread-safe: each thread uses its own scratch space.
class FrequencyResponseEvaluator {
 public:
  /// Throws std::invalid_argument if A, B, C, D have inconsistent sizes.
  explicit FrequencyResponseEvaluator(const LinearModel& model,
                                      FrequencyResponseOptions options = {});
  /// From a sparse model: the sparse path unless options.method is
  /// kHessenberg (which densifies A).
  explicit FrequencyResponseEvaluator(const SparseStateSpace& model,
                                      FrequencyResponseOptions options = {});

  /// The method in use (never kAuto).
  FrequencyResponseMethod method() const { return method_; }
  /// Bytes of the evaluator's own matrices and factorisation data (excluding
  /// per-evaluation scratch): O(n^2) dense, O(nnz) sparse.
  size_t memory_bytes() const;
  /// Sparse path: the analysed pattern (nullptr on the Hessenberg path).
  const ShiftedSparseLu* sparse_lu() const { return sparse_lu_.get(); }

  int num_states() const { return n_; }
  int num_inputs() const { return m_; }
  int num_outputs() const { return p_; }

  /// G(j omega)(output, input), 0-based indices, omega in rad/s (any sign).
  /// Throws InputError if j omega is numerically a pole, std::out_of_range
  /// for a bad index.
  std::complex<double> Evaluate(int output, int input, double omega_rad_s) const;

  /// Column `input` of G(j omega): all p outputs for one input.
  Eigen::VectorXcd EvaluateInput(int input, double omega_rad_s) const;

  /// All pairs: G(j omega), p x m.
  Eigen::MatrixXcd Evaluate(double omega_rad_s) const;

  /// G(s) at any complex s (used for Nyquist contours that indent around
  /// poles on the imaginary axis). Throws InputError if s is numerically a pole.
  Eigen::MatrixXcd EvaluateAt(std::complex<double> s) const;
  /// Column `input` of G(s) at any complex s.
  Eigen::VectorXcd EvaluateInputAt(int input, std::complex<double> s) const;

 private:
  // Solves (s I - A_b) X = B_b(:, cols) through H; returns X in Hessenberg
  // coordinates (Z with X = Q Z).
  Eigen::MatrixXcd SolveHessenberg(std::complex<double> s, const Eigen::MatrixXd& rhs_h,
                                   const Eigen::MatrixXd& rhs_original) const;

  // Sparse path: solves (s I - A) X = B(:, cols) by KLU with refinement.
  Eigen::MatrixXcd SolveSparse(std::complex<double> s, const Eigen::MatrixXcd& rhs) const;
  Eigen::MatrixXcd SparseRhs(int first_col, int num_cols) const;
  Eigen::MatrixXcd SparseOutput(const Eigen::MatrixXcd& x) const;
  void InitSparse(const SparseStateSpace& model);
  void InitHessenberg(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b, const Eigen::MatrixXd& c,
                      const Eigen::MatrixXd& d);

  int n_ = 0, m_ = 0, p_ = 0;
  FrequencyResponseOptions options_;
  FrequencyResponseMethod method_ = FrequencyResponseMethod::kHessenberg;
  std::shared_ptr<const ShiftedSparseLu> sparse_lu_;
  Eigen::SparseMatrix<double> Bs_, Cs_;  // sparse path: B (n x m), C (p x n)
  Eigen::MatrixXd A_;   // balanced A_b, n x n (for refinement)
  Eigen::MatrixXd H_;   // upper Hessenberg, n x n
  Eigen::MatrixXd Q_;   // orthogonal, A_b = Q H Q^T, n x n
  Eigen::MatrixXd B_;   // balanced B_b, n x m
  Eigen::MatrixXd Bh_;  // Q^T B_b, n x m
  Eigen::MatrixXcd Ch_; // C_b Q, p x n (complex copy for the products)
  Eigen::MatrixXd D_;   // p x m
  double scale_ = 1.0;  // ||H||_1, for the singularity test
};

/// One input/output pair's frequency response on a grid.
struct BodeCurve {
  std::string input, output;           ///< signal names
  std::vector<double> freq_hz;         ///< as given
  std::vector<double> mag_db;          ///< 20 log10 |G|; -inf where G == 0 exactly
  std::vector<double> phase_deg;       ///< unwrapped continuously along freq_hz
  std::vector<std::complex<double>> response;  ///< G(j 2 pi f)
};

/// Phase of each sample in degrees, unwrapped so that consecutive samples
/// differ by less than 180 deg; the first sample lies in (-180, 180].
std::vector<double> UnwrappedPhaseDeg(const std::vector<std::complex<double>>& response);

/// G(output, input) on freq_hz (0-based indices). Throws InputError for a pole
/// on the imaginary axis at a grid frequency, std::out_of_range for an index.
BodeCurve ComputeBode(const LinearModel& model, int input, int output,
                      const std::vector<double>& freq_hz);

/// An input/output pair, 0-based.
struct IoPair {
  int input = 0;
  int output = 0;
};

/// Several pairs sharing one reduction (each input column solved once per
/// frequency). An empty `pairs` means every input/output pair, input-major.
std::vector<BodeCurve> ComputeBodes(const LinearModel& model, const std::vector<IoPair>& pairs,
                                    const std::vector<double>& freq_hz,
                                    FrequencyResponseOptions options = {});

}  // namespace lvlin
