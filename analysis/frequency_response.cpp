#include "analysis/frequency_response.h"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <map>
#include <optional>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <system_error>
#include <utility>

#include "analysis/bordered_shifted_solve.h"
#include "analysis/mixed_precision_refinement.h"
#include "analysis/sparse_shifted_lu.h"
#include "lib/errors.h"
#include "lib/format_number.h"
#include "lib/parse_number.h"
#include "lib/option_check.h"
#include "lib/balance.h"
#include "lib/parallel_for.h"

namespace lvlin {

namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();

// Gaussian elimination with partial pivoting for the upper Hessenberg matrix
// M = s I - H, by column operations from the last column to the first so that
// every update runs down a contiguous column (Eigen stores column-major):
//   U = M P_{n-1} E_{n-1} ... P_1 E_1,  E_k = I - l_k e_k e_{k-1}^T,
// P_k swaps columns k-1 and k. Hence M^{-1} = P_{n-1} E_{n-1} ... P_1 E_1 U^{-1}.
struct HessenbergLu {
  Eigen::MatrixXcd m;  // becomes U in its upper triangle
  std::vector<std::complex<double>> l;
  std::vector<std::complex<double>> inverse_pivot;  // 1 / U_jj, for every solve with these factors
  std::vector<char> swapped;

  // |re| + |im|: the pivot size LAPACK's complex LU compares (zgetf2's
  // izamax), with no square root.
  static double Size(std::complex<double> z) { return std::abs(z.real()) + std::abs(z.imag()); }

  // Returns the smallest |pivot|.
  double Factor(const Eigen::MatrixXd& h, std::complex<double> s) {
    const Eigen::Index n = h.rows();
    m.resize(n, n);
    l.assign(n, 0.0);
    swapped.assign(n, 0);
    for (Eigen::Index j = 0; j < n; ++j) {
      const Eigen::Index len = std::min<Eigen::Index>(j + 2, n);
      m.col(j).head(len) = -h.col(j).head(len).cast<std::complex<double>>();
      m(j, j) += s;
    }
    for (Eigen::Index k = n - 1; k >= 1; --k) {
      if (Size(m(k, k - 1)) > Size(m(k, k))) {
        m.col(k).head(k + 1).swap(m.col(k - 1).head(k + 1));
        swapped[k] = 1;
      }
      const std::complex<double> pivot = m(k, k);
      if (pivot == 0.0) continue;  // whole row k zero: singular, caught below
      const std::complex<double> lk = m(k, k - 1) / pivot;
      l[k] = lk;
      m.col(k - 1).head(k) -= lk * m.col(k).head(k);
      m(k, k - 1) = 0.0;
    }
    double min_pivot = std::numeric_limits<double>::infinity();
    inverse_pivot.resize(static_cast<size_t>(n));
    for (Eigen::Index k = 0; k < n; ++k) {
      min_pivot = std::min(min_pivot, std::abs(m(k, k)));
      inverse_pivot[static_cast<size_t>(k)] = 1.0 / m(k, k);
    }
    return min_pivot;
  }

  // Overwrites y (n x r) with M^{-1} y.
  void Solve(Eigen::MatrixXcd& y) const {
    const Eigen::Index n = m.rows();
    for (Eigen::Index j = n - 1; j >= 0; --j) {
      y.row(j) *= inverse_pivot[static_cast<size_t>(j)];
      if (j > 0) y.topRows(j).noalias() -= m.col(j).head(j) * y.row(j);
    }
    for (Eigen::Index k = 1; k < n; ++k) {
      if (l[k] != 0.0) y.row(k) -= l[k] * y.row(k - 1);
      if (swapped[k]) y.row(k).swap(y.row(k - 1));
    }
  }
};

HessenbergLu& ThreadWorkspace() {
  thread_local HessenbergLu lu;
  return lu;
}



}  // namespace

void ThrowPoleAt(std::complex<double> s) {
  if (s.real() == 0.0) {
    const double f_hz = std::abs(s.imag()) / (2.0 * std::numbers::pi);
    const char* kind = s.imag() == 0.0 ? "integrator" : "undamped mode";
    throw PoleError(s, "the model has a pole on the imaginary axis at " + FormatNumber(f_hz, 6) +
                           " Hz (" + kind + "); the frequency response is infinite there");
  }
  throw PoleError(s, "the model has a pole at s = " + FormatNumber(s.real(), 6) +
                         (s.imag() < 0 ? " - " : " + ") + FormatNumber(std::abs(s.imag()), 6) +
                         "j; the transfer function is infinite there");
}

std::vector<double> LogGridHz(double fmin_hz, double fmax_hz, int n) {
  if (!(fmin_hz > 0.0) || !(fmax_hz > fmin_hz) || n < 2 || !std::isfinite(fmax_hz)) {
    throw std::invalid_argument("LogGridHz: need 0 < fmin_hz < fmax_hz and n >= 2, got " +
                                FormatNumber(fmin_hz, 6) + ", " + FormatNumber(fmax_hz, 6) + ", " +
                                std::to_string(n));
  }
  std::vector<double> f(n);
  const double a = std::log10(fmin_hz), b = std::log10(fmax_hz);
  for (int i = 0; i < n; ++i) f[i] = std::pow(10.0, a + (b - a) * i / (n - 1));
  f.front() = fmin_hz;
  f.back() = fmax_hz;
  return f;
}

std::vector<double> LogGridHz(const FrequencyGridSpec& spec) {
  return LogGridHz(spec.fmin_hz, spec.fmax_hz, spec.n);
}

FrequencyGridSpec ParseHzSpec(std::string_view text) {
  const InputLocation where{"", std::nullopt, "--hz"};
  const std::string quoted = "'" + std::string(text) + "'";
  std::vector<std::string_view> parts;
  size_t start = 0;
  while (true) {
    const size_t colon = text.find(':', start);
    parts.push_back(text.substr(start, colon == std::string_view::npos ? colon : colon - start));
    if (colon == std::string_view::npos) break;
    start = colon + 1;
  }
  if (parts.size() != 3) {
    throw InputError(where, "expected MIN:MAX:N in Hz (e.g. 0.01:100:500), got " + quoted);
  }
  FrequencyGridSpec spec;
  if (!ParseDouble(parts[0], spec.fmin_hz)) {
    throw InputError(where, "MIN is not a finite number in " + quoted);
  }
  if (!ParseDouble(parts[1], spec.fmax_hz)) {
    throw InputError(where, "MAX is not a finite number in " + quoted);
  }
  double n = 0;
  if (!ParseDouble(parts[2], n) || n != std::floor(n)) {
    throw InputError(where, "N is not an integer in " + quoted);
  }
  spec.n = static_cast<int>(std::clamp(n, 0.0, static_cast<double>(kMaxFrequencyPoints) + 1));
  if (!(spec.fmin_hz > 0.0)) {
    throw InputError(where, "MIN must be positive (a logarithmic grid), got " + quoted);
  }
  if (!(spec.fmax_hz > spec.fmin_hz)) {
    throw InputError(where, "MAX must be greater than MIN, got " + quoted);
  }
  if (spec.n < 2) throw InputError(where, "N must be at least 2, got " + quoted);
  if (spec.n > kMaxFrequencyPoints) {
    throw InputError(where, "N must be at most " + std::to_string(kMaxFrequencyPoints) +
                                " (frequency points per response), got " + quoted);
  }
  return spec;
}

std::string_view ToString(FrequencyResponseMethod method) {
  switch (method) {
    case FrequencyResponseMethod::kAuto: return "auto";
    case FrequencyResponseMethod::kHessenberg: return "dense";
    case FrequencyResponseMethod::kSparse: return "sparse";
    case FrequencyResponseMethod::kBordered: return "bordered";
  }
  return "auto";
}

FrequencyResponseMethod ParseFrequencyResponseMethod(std::string_view text) {
  if (text == "auto") return FrequencyResponseMethod::kAuto;
  if (text == "dense") return FrequencyResponseMethod::kHessenberg;
  if (text == "sparse") return FrequencyResponseMethod::kSparse;
  if (text == "bordered") return FrequencyResponseMethod::kBordered;
  throw InputError(InputLocation{"", std::nullopt, "--method"},
                   "expected auto, dense, sparse or bordered, got '" + std::string(text) + "'");
}

FrequencyResponseMethod ChooseFrequencyResponseMethod(int n, long nnz,
                                                      const FrequencyResponseOptions& options,
                                                      int border_states) {
  if (options.method != FrequencyResponseMethod::kAuto) return options.method;
  if (n < options.sparse_min_states) return FrequencyResponseMethod::kHessenberg;
  if (border_states >= 0) return FrequencyResponseMethod::kBordered;
  const double density = n > 0 ? static_cast<double>(nnz) / (static_cast<double>(n) * n) : 1.0;
  return density <= options.sparse_max_density ? FrequencyResponseMethod::kSparse
                                               : FrequencyResponseMethod::kHessenberg;
}

SparseStateSpace ToSparseStateSpace(const LinearModel& model) {
  SparseStateSpace s;
  s.A = model.A.sparseView(0.0, 0.0);
  s.B = model.B.sparseView(0.0, 0.0);
  s.C = model.C.sparseView(0.0, 0.0);
  s.A.makeCompressed();
  s.B.makeCompressed();
  s.C.makeCompressed();
  s.D = model.D;
  return s;
}

namespace {

void CheckSizes(Eigen::Index an, Eigen::Index ac, Eigen::Index br, Eigen::Index bc, Eigen::Index cr,
                Eigen::Index cc, Eigen::Index dr, Eigen::Index dc) {
  if (ac != an || br != an || cc != an || dr != cr || dc != bc) {
    throw std::invalid_argument(
        "FrequencyResponseEvaluator: inconsistent sizes A " + std::to_string(an) + "x" +
        std::to_string(ac) + ", B " + std::to_string(br) + "x" + std::to_string(bc) + ", C " +
        std::to_string(cr) + "x" + std::to_string(cc) + ", D " + std::to_string(dr) + "x" +
        std::to_string(dc));
  }
}

}  // namespace

FrequencyResponseEvaluator::FrequencyResponseEvaluator(const LinearModel& model,
                                                       FrequencyResponseOptions options)
    : options_(options) {
  Init(nullptr, &model);
}

FrequencyResponseEvaluator::FrequencyResponseEvaluator(const SparseStateSpace& model,
                                                       FrequencyResponseOptions options)
    : options_(options) {
  Init(&model, nullptr);
}

std::string FrequencyResponseOptions::Validate() const {
  return OptionCheck()
      .AtLeast("sparse_min_states", sparse_min_states, 0)
      .InClosed("sparse_max_density", sparse_max_density, 0, 1)
      .AtLeast("bordered_max_block", bordered_max_block, 1)
      .Positive("bordered_border_factor", bordered_border_factor)
      .AtLeast("threads", threads, 0)
      .message();
}

void FrequencyResponseEvaluator::Init(const SparseStateSpace* sparse, const LinearModel* dense) {
  if (const std::string problem = options_.Validate(); !problem.empty())
    throw std::invalid_argument("FrequencyResponseEvaluator: " + problem);
  if (sparse != nullptr) {
    CheckSizes(sparse->A.rows(), sparse->A.cols(), sparse->B.rows(), sparse->B.cols(),
               sparse->C.rows(), sparse->C.cols(), sparse->D.rows(), sparse->D.cols());
    n_ = static_cast<int>(sparse->A.rows());
    m_ = static_cast<int>(sparse->B.cols());
    p_ = static_cast<int>(sparse->C.rows());
  } else {
    CheckSizes(dense->A.rows(), dense->A.cols(), dense->B.rows(), dense->B.cols(), dense->C.rows(),
               dense->C.cols(), dense->D.rows(), dense->D.cols());
    n_ = static_cast<int>(dense->A.rows());
    m_ = static_cast<int>(dense->B.cols());
    p_ = static_cast<int>(dense->C.rows());
  }
  const long nnz = sparse != nullptr ? static_cast<long>(sparse->A.nonZeros())
                                     : static_cast<long>((dense->A.array() != 0.0).count());
  // The sparse form, built from a dense model only if a sparse path needs it.
  SparseStateSpace converted;
  const auto sparse_form = [&]() -> const SparseStateSpace& {
    if (sparse != nullptr) return *sparse;
    if (converted.A.rows() != n_) converted = ToSparseStateSpace(*dense);
    return converted;
  };

  const FrequencyResponseMethod requested = options_.method;
  std::optional<BorderedStructure> structure;
  const BorderedStructureLimits limits{options_.bordered_max_block,
                                       DefaultMaxBorder(n_, options_.bordered_border_factor)};
  // Every nonzero of a bordered block-diagonal A lies in a block or in a
  // border row or column: a denser A is not searched (nor made sparse).
  const bool may_be_bordered =
      static_cast<double>(nnz) <=
      static_cast<double>(n_) * (limits.max_block + 2.0 * limits.max_border);
  if (may_be_bordered &&
      (requested == FrequencyResponseMethod::kBordered ||
       (requested == FrequencyResponseMethod::kAuto && n_ >= options_.sparse_min_states))) {
    structure = FindBorderedStructure(sparse_form().A, limits);
  }
  if (requested == FrequencyResponseMethod::kBordered && !structure) {
    throw InputError(InputLocation{"", std::nullopt, "--method"},
                     "bordered: the state matrix is not bordered block diagonal (blocks of at "
                     "most " + std::to_string(limits.max_block) + " states once at most " +
                     std::to_string(limits.max_border) + " of its " + std::to_string(n_) +
                     " states are set apart as the border); use auto, dense or sparse");
  }
  method_ = ChooseFrequencyResponseMethod(
      n_, nnz, options_, structure ? static_cast<int>(structure->border.size()) : -1);
  // A sparse model stays sparse unless the dense path is asked for.
  if (sparse != nullptr && method_ == FrequencyResponseMethod::kHessenberg &&
      requested != FrequencyResponseMethod::kHessenberg) {
    method_ = FrequencyResponseMethod::kSparse;
  }

  switch (method_) {
    case FrequencyResponseMethod::kHessenberg:
      if (dense != nullptr) {
        InitHessenberg(dense->A, dense->B, dense->C, dense->D);
      } else {
        InitHessenberg(Eigen::MatrixXd(sparse->A), Eigen::MatrixXd(sparse->B),
                       Eigen::MatrixXd(sparse->C), sparse->D);
      }
      break;
    case FrequencyResponseMethod::kBordered:
      InitSparse(sparse_form(), false);
      bordered_ = std::make_shared<const ShiftedBorderedSchur>(sparse_form().A, std::move(*structure));
      method_ = FrequencyResponseMethod::kBordered;
      break;
    default:
      InitSparse(sparse_form(), options_.balance);
      break;
  }
}

void FrequencyResponseEvaluator::InitHessenberg(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b,
                                                const Eigen::MatrixXd& c_in,
                                                const Eigen::MatrixXd& d) {
  method_ = FrequencyResponseMethod::kHessenberg;
  Eigen::MatrixXd a_b = a;
  B_ = b;
  Eigen::MatrixXd c = c_in;
  D_ = d;
  if (options_.balance && n_ > 0) {
    const Eigen::VectorXd t = BalanceInPlace(a_b);
    B_ = t.cwiseInverse().asDiagonal() * B_;
    c = c * t.asDiagonal();
  }
  // The refinement's residual visits A_b's nonzeros only (a launcher's A is
  // mostly zeros); in the dense order, so the sums are the same bits.
  A_ = a_b.sparseView(0.0, 0.0);
  A_.makeCompressed();
  if (n_ > 0) {
    Eigen::HessenbergDecomposition<Eigen::MatrixXd> hess(a_b);
    H_ = hess.matrixH();
    Q_ = hess.matrixQ();
  }
  Bh_ = Q_.transpose() * B_;
  Cb_ = c;
  scale_ = n_ > 0 ? H_.cwiseAbs().colwise().sum().maxCoeff() : 0.0;
}

void FrequencyResponseEvaluator::InitSparse(const SparseStateSpace& model, bool balance) {
  method_ = FrequencyResponseMethod::kSparse;
  Bs_ = model.B;
  Cs_ = model.C;
  if (balance && n_ > 0) {
    Eigen::SparseMatrix<double> a_b = model.A;
    const Eigen::VectorXd t = BalanceInPlace(a_b);
    Bs_ = t.cwiseInverse().asDiagonal() * Bs_;
    Cs_ = Cs_ * t.asDiagonal();
    sparse_lu_ = std::make_shared<const ShiftedSparseLu>(a_b);
  } else {
    sparse_lu_ = std::make_shared<const ShiftedSparseLu>(model.A);
  }
  Bs_.makeCompressed();
  Cs_.makeCompressed();
  D_ = model.D;
  scale_ = sparse_lu_->norm1();
}

size_t FrequencyResponseEvaluator::memory_bytes() const {
  const auto dense = [](const auto& m) { return static_cast<size_t>(m.size()) * sizeof(m(0, 0)); };
  const auto sparse = [](const Eigen::SparseMatrix<double>& m) {
    return static_cast<size_t>(m.nonZeros()) * (sizeof(double) + sizeof(int)) +
           static_cast<size_t>(m.outerSize() + 1) * sizeof(int);
  };
  size_t bytes = sparse(A_) + dense(H_) + dense(Q_) + dense(B_) + dense(Bh_) + dense(Cb_) + dense(D_) +
                 sparse(Bs_) + sparse(Cs_);
  if (sparse_lu_) bytes += sparse_lu_->memory_bytes();
  if (bordered_) bytes += bordered_->memory_bytes();
  return bytes;
}

Eigen::MatrixXcd FrequencyResponseEvaluator::SparseRhs(const std::vector<int>& cols) const {
  Eigen::MatrixXcd rhs = Eigen::MatrixXcd::Zero(n_, static_cast<Eigen::Index>(cols.size()));
  for (size_t k = 0; k < cols.size(); ++k) {
    for (Eigen::SparseMatrix<double>::InnerIterator it(Bs_, cols[k]); it; ++it) {
      rhs(it.row(), static_cast<Eigen::Index>(k)) = it.value();
    }
  }
  return rhs;
}

namespace {

// sigma_min(s I - A) <= ||b|| / ||x||: a (defective) pole, e.g. a double
// integrator whose eigenvalues rounding moved to +-1e-8, can leave every
// pivot above the singularity test while the solution still blows up.
template <class Rhs, class Solution>
bool SolutionBounded(const Rhs& rhs, const Solution& x, double tol) {
  const double x_norm = x.cwiseAbs().maxCoeff();
  const double b_norm = rhs.cwiseAbs().maxCoeff();
  return b_norm > tol * x_norm || !(b_norm > 0.0);
}

void CheckInputIndex(int input, int m) {
  if (input < 0 || input >= m) {
    throw std::out_of_range("FrequencyResponseEvaluator: input index " + std::to_string(input) +
                            " outside 0.." + std::to_string(m - 1));
  }
}

}  // namespace

std::optional<Eigen::MatrixXcd> FrequencyResponseEvaluator::Respond(std::complex<double> s,
                                                                    const std::vector<int>& inputs) const {
  const Eigen::Index k = static_cast<Eigen::Index>(inputs.size());
  Eigen::MatrixXd d(p_, k);
  for (Eigen::Index j = 0; j < k; ++j) {
    CheckInputIndex(inputs[static_cast<size_t>(j)], m_);
    d.col(j) = D_.col(inputs[static_cast<size_t>(j)]);
  }
  if (n_ == 0 || k == 0) return d.cast<std::complex<double>>();
  const double tol = 8.0 * n_ * kEps * (scale_ + std::abs(s));
  const bool refine = options_.iterative_refinement;
  std::optional<Eigen::MatrixXcd> y;

  if (method_ == FrequencyResponseMethod::kHessenberg) {
    // Step 3 of the header in Hessenberg coordinates, x = Q z; step 4 on
    // the balanced original system.
    HessenbergLu& lu = ThreadWorkspace();
    if (!(lu.Factor(H_, s) > tol)) return std::nullopt;
    Eigen::MatrixXd rhs_h(n_, k), rhs(n_, k);
    for (Eigen::Index j = 0; j < k; ++j) {
      rhs_h.col(j) = Bh_.col(inputs[static_cast<size_t>(j)]);
      rhs.col(j) = B_.col(inputs[static_cast<size_t>(j)]);
    }
    Eigen::MatrixXcd z = rhs_h.cast<std::complex<double>>();
    lu.Solve(z);
    if (!SolutionBounded(rhs_h, z, tol)) return std::nullopt;
    const auto solve = [&](Eigen::MatrixXcd& r) {
      Eigen::MatrixXcd w = Q_.transpose() * r;
      lu.Solve(w);
      r.noalias() = Q_ * w;
    };
    y = RefinedOutput(A_, Cb_, d, s, rhs.cast<std::complex<double>>(), Q_ * z, solve, refine);
  } else {
    Eigen::MatrixXcd rhs = SparseRhs(inputs);
    const auto finish = [&](const auto& factor) -> std::optional<Eigen::MatrixXcd> {
      Eigen::MatrixXcd x = rhs;
      factor.Solve(x);
      if (!SolutionBounded(rhs, x, tol)) return std::nullopt;
      const auto solve = [&](Eigen::MatrixXcd& r) { factor.Solve(r); };
      return RefinedOutput(sparse_lu_->matrix(), Cs_, d, s, rhs, x, solve, refine);
    };
    const auto sparse = [&]() -> std::optional<Eigen::MatrixXcd> {
      const ShiftedSparseLu::Factor f = sparse_lu_->FactorAt(s);
      // KLU's rcond is min |U_kk| / max |U_kk| of the row-scaled matrix:
      // near eps only when a pivot cancelled to rounding, i.e. s is an
      // eigenvalue.
      if (!f.ok() || !(f.rcond() > n_ * kEps)) return std::nullopt;
      return finish(f);
    };
    if (method_ == FrequencyResponseMethod::kSparse) {
      y = sparse();
    } else {
      const ShiftedBorderedSchur::Factor f = bordered_->FactorAt(s);
      if (f.status() == ShiftedBorderedSchur::Factor::Status::kSingularBlock) {
        // A block singular at s (an undamped mode at its own frequency): the
        // elimination order fails although s I - A may be regular; KLU decides.
        y = sparse();
      } else {
        // det(s I - A) = det(s I - A_dd) det(S): with regular blocks, a
        // singular (row-equilibrated) S means s is an eigenvalue.
        if (!f.ok() || !(f.border_rcond() > n_ * kEps)) return std::nullopt;
        y = finish(f);
      }
    }
  }
  if (y && !y->allFinite()) return std::nullopt;
  return y;
}

Eigen::MatrixXcd FrequencyResponseEvaluator::RespondOrThrow(std::complex<double> s,
                                                            const std::vector<int>& inputs) const {
  std::optional<Eigen::MatrixXcd> y = Respond(s, inputs);
  if (!y) ThrowPoleAt(s);
  return std::move(*y);
}

std::optional<Eigen::MatrixXcd> FrequencyResponseEvaluator::TryEvaluateInputsAt(
    const std::vector<int>& inputs, std::complex<double> s) const {
  return Respond(s, inputs);
}

Eigen::VectorXcd FrequencyResponseEvaluator::EvaluateInputAt(int input,
                                                             std::complex<double> s) const {
  return RespondOrThrow(s, {input}).col(0);
}

Eigen::MatrixXcd FrequencyResponseEvaluator::EvaluateInputsAt(const std::vector<int>& inputs,
                                                              std::complex<double> s) const {
  return RespondOrThrow(s, inputs);
}

Eigen::MatrixXcd FrequencyResponseEvaluator::EvaluateAt(std::complex<double> s) const {
  std::vector<int> all(static_cast<size_t>(m_));
  for (int j = 0; j < m_; ++j) all[static_cast<size_t>(j)] = j;
  return RespondOrThrow(s, all);
}

Eigen::VectorXcd FrequencyResponseEvaluator::EvaluateInput(int input, double omega_rad_s) const {
  return EvaluateInputAt(input, {0.0, omega_rad_s});
}

Eigen::MatrixXcd FrequencyResponseEvaluator::Evaluate(double omega_rad_s) const {
  return EvaluateAt({0.0, omega_rad_s});
}

std::complex<double> FrequencyResponseEvaluator::Evaluate(IoPair io, double omega_rad_s) const {
  if (io.output < 0 || io.output >= p_) {
    throw std::out_of_range("FrequencyResponseEvaluator: output index " + std::to_string(io.output) + " outside 0.." +
                            std::to_string(p_ - 1));
  }
  CheckInputIndex(io.input, m_);
  return RespondOrThrow({0.0, omega_rad_s}, {io.input})(io.output, 0);
}

std::vector<double> UnwrappedPhaseDeg(const std::vector<std::complex<double>>& response) {
  std::vector<double> phase(response.size());
  constexpr double kDeg = 180.0 / std::numbers::pi;
  for (size_t i = 0; i < response.size(); ++i) {
    const double wrapped = std::arg(response[i]) * kDeg;  // (-180, 180]
    if (i == 0) {
      phase[i] = wrapped;
      continue;
    }
    double step = wrapped - std::remainder(phase[i - 1], 360.0);
    step = std::remainder(step, 360.0);  // in [-180, 180]
    phase[i] = phase[i - 1] + step;
  }
  return phase;
}

std::vector<BodeCurve> ComputeBodes(const LinearModel& model, const std::vector<IoPair>& pairs_in,
                                    const std::vector<double>& freq_hz,
                                    FrequencyResponseOptions options) {
  const FrequencyResponseEvaluator eval(model, options);
  std::vector<IoPair> pairs = pairs_in;
  if (pairs.empty()) {
    for (int j = 0; j < eval.num_inputs(); ++j) {
      for (int i = 0; i < eval.num_outputs(); ++i) pairs.push_back({j, i});
    }
  }
  std::map<int, std::vector<size_t>> by_input;
  std::vector<BodeCurve> curves(pairs.size());
  for (size_t k = 0; k < pairs.size(); ++k) {
    const IoPair& pr = pairs[k];
    if (pr.input < 0 || pr.input >= eval.num_inputs() || pr.output < 0 ||
        pr.output >= eval.num_outputs()) {
      throw std::out_of_range("ComputeBodes: pair (input " + std::to_string(pr.input) +
                              ", output " + std::to_string(pr.output) + ") out of range");
    }
    by_input[pr.input].push_back(k);
    curves[k].input = model.InputName(pr.input);
    curves[k].output = model.OutputName(pr.output);
    curves[k].freq_hz = freq_hz;
    curves[k].response.resize(freq_hz.size());
  }
  // One factorisation per frequency for every input used; the frequencies
  // on all threads, each writing only its own samples.
  std::vector<int> inputs;
  for (const auto& [input, ks] : by_input) inputs.push_back(input);
  ParallelFor(freq_hz.size(), options.threads, [&](size_t i) {
    const double omega = 2.0 * std::numbers::pi * freq_hz[i];
    const Eigen::MatrixXcd g = eval.EvaluateInputsAt(inputs, {0.0, omega});
    Eigen::Index col = 0;
    for (const auto& [input, ks] : by_input) {
      for (size_t k : ks) curves[k].response[i] = g(pairs[k].output, col);
      ++col;
    }
  });
  for (BodeCurve& c : curves)
    c = MakeBodeCurve(std::move(c.input), std::move(c.output), std::move(c.freq_hz), std::move(c.response));
  return curves;
}

BodeCurve MakeBodeCurve(std::string input, std::string output, std::vector<double> freq_hz,
                        std::vector<std::complex<double>> response) {
  BodeCurve c;
  c.input = std::move(input);
  c.output = std::move(output);
  c.freq_hz = std::move(freq_hz);
  c.response = std::move(response);
  c.mag_db.resize(c.response.size());
  for (size_t i = 0; i < c.response.size(); ++i) c.mag_db[i] = 20.0 * std::log10(std::abs(c.response[i]));
  c.phase_deg = UnwrappedPhaseDeg(c.response);
  return c;
}

BodeCurve ComputeBode(const LinearModel& model, int input, int output,
                      const std::vector<double>& freq_hz) {
  return ComputeBodes(model, {IoPair{input, output}}, freq_hz).front();
}

}  // namespace lvlin
