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
//   4. Iterative refinement with the residual in extended precision
//      (analysis/mixed_precision_refinement.h): r = B_b - (s I - A_b) x on the
//      balanced original system in long double, x += (s I - A_b)^{-1} r by
//      the factors of step 3, x held in long double, and G = C_b x + D in
//      long double, until no output moves by more than 1e-13 of its value
//      (usually one step, at most four).
//
// Accuracy: every entry of G to about 1e-9 of max(|G|, 1e-9 T) or better,
// where T = |C M^{-1}| (|M| |X| + |B|) + |D| (M = s I - A, X = M^{-1} B,
// elementwise absolute values) is the size of the terms that cancel in the
// entry (T / |G| is its componentwise condition number). Refinement in
// working precision alone leaves an output that is a small difference of
// large state contributions (a piston's force from the other piston's
// command) with the cancellation's loss: 2e-2 on the heavy-lift case's
// plotted cross-coupling pair before, 1.2e-11 now, against a 50-digit
// reference (tests/app/test_frequency_response_accuracy.cpp, every path on
// every shipped case). Near a lightly damped mode (damping ratio zeta) the
// error stays at this level; the tests check 1e-9 against closed forms right
// at resonance.
//
// Large sparse models, two paths, both with A held sparse (no n x n array):
//  - kSparse (analysis/sparse_shifted_lu.h): (s I - A) factorised at each
//    frequency by KLU (complex) with the symbolic analysis and fill-reducing
//    ordering done once; memory O(nnz(A) + nnz(L + U)). General sparse A.
//  - kBordered (analysis/bordered_shifted_solve.h): the Schur complement of a
//    bordered block-diagonal A. A flexible launcher's A is many small blocks
//    (the lightly damped 2 x 2 modal blocks) bordered by m dense rigid-body /
//    nozzle / actuator / controller rows and columns; the border is found
//    once from the pattern of A (greedy, highest degree first). Per
//    frequency: tiny pivoted LUs of the blocks, W = (sI - A_dd)^{-1} A_db,
//    S = (sI - A_bb) - A_bd W by one matrix product (O(n m^2), BLAS-like
//    speed), a pivoted LU of S. Memory O(nnz(A) + n m). A block singular to
//    working precision at s (an undamped mode exactly at its frequency) makes
//    that one frequency use the KLU path instead.
// Both apply B and C sparsely and refine in extended precision with the
// sparse residual r = B - (s I - A) x, as on the dense path, so all three
// paths agree to ~1e-13 on a well-posed model (1e-9 checked in
// tests/analysis/test_sparse_frequency_response.cpp right at the resonances
// of the lightest-damped modes, zeta = 0.001).
//
// Which path (`FrequencyResponseMethod::kAuto`, ChooseFrequencyResponseMethod):
// for n >= sparse_min_states, kBordered when the bordered structure exists
// with blocks of at most bordered_max_block states and a border of at most
// DefaultMaxBorder(n, bordered_border_factor) = min(n/4, 4 sqrt(n)) states
// (there its O(n m^2) per frequency beats the O(n^2) Hessenberg solve and
// KLU's sparse elimination of the same border); otherwise kSparse when
// nnz(A) <= sparse_max_density * n^2; otherwise kHessenberg. Small models
// (n < sparse_min_states) use kHessenberg. Every method can be forced.
//
// A pole (numerically) on the imaginary axis at an evaluated frequency makes
// sI - A singular: evaluation throws PoleError (lib/errors.h) naming the
// frequency ("integrator" at 0 Hz), it never returns Inf or NaN; the Try
// form returns no value there.

#include <complex>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Dense>
#include <Eigen/SparseCore>
#include <memory>
#include <optional>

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

/// Most points of a frequency grid the user may ask for: every Bode pair and
/// loop is evaluated, stored and reported at each one.
inline constexpr int kMaxFrequencyPoints = 100000;

/// Parses "MIN:MAX:N" (e.g. "0.01:100:500"). Throws InputError naming `--hz`
/// for malformed text, non-numeric or non-finite fields, MIN <= 0, MAX <= MIN,
/// N < 2, N > kMaxFrequencyPoints (or N not an integer).
FrequencyGridSpec ParseHzSpec(std::string_view text);

/// The grid of a spec: LogGridHz(spec.fmin_hz, spec.fmax_hz, spec.n).
std::vector<double> LogGridHz(const FrequencyGridSpec& spec);

/// How G(s) is evaluated: dense balanced Hessenberg (O(n^3) once, O(n^2) per
/// frequency, memory O(n^2)), sparse KLU (O(nnz) work and memory per
/// frequency for bordered block-diagonal A), the Schur complement of a
/// bordered block-diagonal A (O(n m^2) per frequency for a border of m
/// states, memory O(nnz + n m)), or chosen automatically.
enum class FrequencyResponseMethod { kAuto, kHessenberg, kSparse, kBordered };

/// "auto", "dense" (Hessenberg), "sparse" or "bordered".
std::string_view ToString(FrequencyResponseMethod method);
/// Parses "auto", "dense", "sparse" or "bordered"; InputError naming
/// `--method` otherwise.
FrequencyResponseMethod ParseFrequencyResponseMethod(std::string_view text);

/// An input/output pair, 0-based: lvlin passes a transfer path input first,
/// as it reads ("from input to output"), and names the fields where the
/// order could be misread: Evaluate({.input = 1, .output = 0}, w).
struct IoPair {
  int input = 0;
  int output = 0;
};

struct FrequencyResponseOptions {
  /// Exact power-of-two diagonal balancing of A before the Hessenberg
  /// reduction and of the sparse LU's A (KLU row-scales its LU, but its
  /// pivot test reads a row of 1e9 beside rows of 1 as a singular
  /// matrix). Off only to demonstrate why it is on. The bordered path takes
  /// A as it is: it pivots within each block and row-equilibrates S.
  bool balance = true;
  /// Iterative refinement with extended-precision residuals on the
  /// (balanced) original system (step 4). On by default on every path:
  /// without it the Hessenberg path's error at the resonance of a lightly
  /// damped mode of a badly scaled model is ~1e-6
  /// (tests/analysis/test_frequency_response.cpp), and a cancelling output
  /// loses what the cancellation takes (2e-2 on the heavy-lift case).
  bool iterative_refinement = true;
  FrequencyResponseMethod method = FrequencyResponseMethod::kAuto;
  /// kAuto picks kBordered or kSparse only when n >= sparse_min_states;
  /// kSparse when nnz(A) <= sparse_max_density * n^2.
  int sparse_min_states = 150;
  double sparse_max_density = 0.15;
  /// kBordered: the largest diagonal block left once the border is removed
  /// (2 x 2 modal blocks, a few coupled modes or a small filter fit).
  int bordered_max_block = 8;
  /// kBordered: the largest border is DefaultMaxBorder(n, factor) =
  /// min(n / 4, ceil(factor sqrt(n))) states (127 for n = 1000).
  double bordered_border_factor = 4.0;
  /// Threads for the frequency sweep of ComputeBodes (lib/parallel_for.h):
  /// 0 every core, 1 serial. The frequencies are independent, so the
  /// results are bit-identical whatever the count. A caller that already
  /// runs on every core (a campaign's samples) passes 1.
  int threads = 0;

  /// "" when usable, else the first bad field ("sparse_max_density must be
  /// in [0, 1], got 2"). The evaluators and ComputeBodes throw
  /// std::invalid_argument with it.
  std::string Validate() const;
};

/// The method kAuto resolves to for a model with n states, nnz nonzeros in
/// A and, if FindBorderedStructure found one within the limits of
/// `options`, a border of `border_states` states (-1: no bordered
/// structure, or not searched). Rule: an explicit method is returned
/// unchanged; n < sparse_min_states: kHessenberg; border_states >= 0:
/// kBordered; nnz <= sparse_max_density n^2: kSparse; else kHessenberg.
FrequencyResponseMethod ChooseFrequencyResponseMethod(int n, long nnz,
                                                      const FrequencyResponseOptions& options,
                                                      int border_states = -1);

/// A state-space model held sparse (no n x n array anywhere), for models too
/// large to store densely. Sizes as for LinearModel.
struct SparseStateSpace {
  Eigen::SparseMatrix<double> A, B, C;
  Eigen::MatrixXd D;
};

/// The sparse form of a model's A, B, C (exact zeros dropped) and its D.
SparseStateSpace ToSparseStateSpace(const LinearModel& model);

class ShiftedSparseLu;
class ShiftedBorderedSchur;

/// Evaluates G(s) repeatedly for one model. Hessenberg path: the O(n^3)
/// reductions are done once in the constructor, each evaluation costs
/// O(n^2 (m + p)). Sparse path: the KLU symbolic analysis is done once, each
/// evaluation costs one sparse numeric factorisation and two solves.
/// Bordered path: the structure is found once, each evaluation costs one
/// Schur complement (O(n m^2)) and two solves.
///
/// Const and thread-safe: each thread uses its own scratch space.
class FrequencyResponseEvaluator {
 public:
  /// Throws std::invalid_argument if A, B, C, D have inconsistent sizes, and
  /// InputError naming `--method` if options.method is kBordered and A has
  /// no bordered block-diagonal structure within the options' limits.
  explicit FrequencyResponseEvaluator(const LinearModel& model,
                                      FrequencyResponseOptions options = {});
  /// From a sparse model: kAuto gives kBordered as for a LinearModel, else
  /// kSparse (never kHessenberg, which only an explicit request gives: it
  /// densifies A). Throws as the other constructor.
  explicit FrequencyResponseEvaluator(const SparseStateSpace& model,
                                      FrequencyResponseOptions options = {});

  /// The method in use (never kAuto).
  FrequencyResponseMethod method() const { return method_; }
  /// Bytes of the evaluator's own matrices and factorisation data (excluding
  /// per-evaluation scratch): O(n^2) dense, O(nnz) sparse, O(nnz + n m)
  /// bordered.
  size_t memory_bytes() const;
  /// Sparse and bordered paths: the analysed pattern (the bordered path
  /// uses it for residuals and at frequencies where a block is singular);
  /// nullptr on the Hessenberg path.
  const ShiftedSparseLu* sparse_lu() const { return sparse_lu_.get(); }
  /// Bordered path: the structure and its solver (nullptr otherwise).
  const ShiftedBorderedSchur* bordered_schur() const { return bordered_.get(); }

  int num_states() const { return n_; }
  int num_inputs() const { return m_; }
  int num_outputs() const { return p_; }

  /// G(j omega) from io.input to io.output (entry (output, input) of the
  /// p x m matrix below), omega in rad/s (any sign). Throws PoleError
  /// (lib/errors.h) if j omega is numerically a pole, std::out_of_range for
  /// a bad index.
  std::complex<double> Evaluate(IoPair io, double omega_rad_s) const;

  /// Column `input` of G(j omega): all p outputs for one input.
  Eigen::VectorXcd EvaluateInput(int input, double omega_rad_s) const;

  /// All pairs: G(j omega), p x m.
  Eigen::MatrixXcd Evaluate(double omega_rad_s) const;

  /// G(s) at any complex s (used for Nyquist contours that indent around
  /// poles on the imaginary axis). Throws PoleError if s is numerically a pole.
  Eigen::MatrixXcd EvaluateAt(std::complex<double> s) const;
  /// Column `input` of G(s) at any complex s.
  Eigen::VectorXcd EvaluateInputAt(int input, std::complex<double> s) const;
  /// Columns `inputs` of G(s) (p x inputs.size()) from one factorisation of
  /// s I - A. Throws std::out_of_range for a bad index.
  Eigen::MatrixXcd EvaluateInputsAt(const std::vector<int>& inputs, std::complex<double> s) const;
  /// The same, with no value where s is numerically a pole: the form for
  /// searches that may meet one and go on (margins, contours).
  std::optional<Eigen::MatrixXcd> TryEvaluateInputsAt(const std::vector<int>& inputs,
                                                      std::complex<double> s) const;

 private:
  // Columns `inputs` of G(s), p x inputs.size(): the method's solve of
  // (s I - A) X = B(:, inputs), refined in extended precision
  // (analysis/mixed_precision_refinement.h), then D + C X. No value at a
  // pole; std::out_of_range for a bad index.
  std::optional<Eigen::MatrixXcd> Respond(std::complex<double> s, const std::vector<int>& inputs) const;
  // Respond, throwing PoleError at a pole.
  Eigen::MatrixXcd RespondOrThrow(std::complex<double> s, const std::vector<int>& inputs) const;
  Eigen::MatrixXcd SparseRhs(const std::vector<int>& cols) const;
  // Both constructors: size check, method choice (structure detection), set-up.
  // Exactly one of `sparse`, `dense` is non-null.
  void Init(const SparseStateSpace* sparse, const LinearModel* dense);
  /// `balance`: take A balanced (lib/balance.h), B and C scaled to match;
  /// not for the bordered path, whose block structure is A's own.
  void InitSparse(const SparseStateSpace& model, bool balance);
  void InitHessenberg(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b, const Eigen::MatrixXd& c,
                      const Eigen::MatrixXd& d);

  int n_ = 0, m_ = 0, p_ = 0;
  FrequencyResponseOptions options_;
  FrequencyResponseMethod method_ = FrequencyResponseMethod::kHessenberg;
  std::shared_ptr<const ShiftedSparseLu> sparse_lu_;
  std::shared_ptr<const ShiftedBorderedSchur> bordered_;
  Eigen::SparseMatrix<double> Bs_, Cs_;  // sparse path: B (n x m), C (p x n)
  Eigen::SparseMatrix<double> A_;  // balanced A_b, n x n, its nonzeros (for refinement)
  Eigen::MatrixXd H_;   // upper Hessenberg, n x n
  Eigen::MatrixXd Q_;   // orthogonal, A_b = Q H Q^T, n x n
  Eigen::MatrixXd B_;   // balanced B_b, n x m
  Eigen::MatrixXd Bh_;  // Q^T B_b, n x m
  Eigen::MatrixXd Cb_;  // balanced C_b = C T, p x n
  Eigen::MatrixXd D_;   // p x m
  double scale_ = 1.0;  // ||H||_1, for the singularity test
};

/// Throws the PoleError (lib/errors.h) of a response asked for at s, a pole:
/// "the model has a pole on the imaginary axis at 2 Hz (undamped mode); ..."
/// on the axis, "the model has a pole at s = -1 + 3j; ..." off it. Every
/// throwing evaluation form says it in these words.
[[noreturn]] void ThrowPoleAt(std::complex<double> s);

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

/// The curve of one pair from its responses G(j 2 pi f) on freq_hz: magnitude
/// in dB and the unwrapped phase in degrees.
BodeCurve MakeBodeCurve(std::string input, std::string output, std::vector<double> freq_hz,
                        std::vector<std::complex<double>> response);

/// G(output, input) on freq_hz (0-based indices). Throws PoleError for a pole
/// on the imaginary axis at a grid frequency, std::out_of_range for an index.
BodeCurve ComputeBode(const LinearModel& model, int input, int output,
                      const std::vector<double>& freq_hz);

/// Several pairs sharing one reduction: at each frequency s I - A is
/// factorised once and solved for every input the pairs use. The
/// frequencies run on options.threads threads. An empty `pairs` means every
/// input/output pair, input-major.
std::vector<BodeCurve> ComputeBodes(const LinearModel& model, const std::vector<IoPair>& pairs,
                                    const std::vector<double>& freq_hz,
                                    FrequencyResponseOptions options = {});

}  // namespace lvlin
