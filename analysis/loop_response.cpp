#include "analysis/loop_response.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include <Eigen/Eigenvalues>

#include "analysis/eigen_decomposition.h"
#include "lib/balance.h"
#include "lib/errors.h"
#include "lib/option_check.h"
#include "lib/parallel_for.h"

namespace lvlin {

namespace {

using cd = std::complex<double>;

// The eigenvalues of the quasi-triangular T: its 1x1 blocks, and the pair of
// each 2x2 block.
Eigen::VectorXcd QuasiTriangularEigenvalues(const Eigen::MatrixXd& t) {
  const Eigen::Index n = t.rows();
  Eigen::VectorXcd v(n);
  for (Eigen::Index i = 0; i < n;) {
    if (i + 1 < n && t(i + 1, i) != 0.0) {
      const double a = t(i, i), b = t(i, i + 1), c = t(i + 1, i), d = t(i + 1, i + 1);
      const cd mean = 0.5 * (a + d), root = std::sqrt(cd(0.25 * (a - d) * (a - d) + b * c));
      v(i) = mean + root;
      v(i + 1) = mean - root;
      i += 2;
    } else {
      v(i) = t(i, i);
      i += 1;
    }
  }
  return v;
}

// The check frequencies of eigenvalues `values` (rad/s, ascending; header).
std::vector<double> LoopScanCheckFrequencies(const Eigen::VectorXcd& values) {
  double lo = std::numeric_limits<double>::infinity(), hi = 0.0;
  std::vector<double> check_w;
  for (const cd& l : values) {
    if (std::abs(l) > 0) {
      lo = std::min(lo, std::abs(l));
      hi = std::max(hi, std::abs(l));
    }
    if (l.imag() > 0 && -l.real() < 0.05 * std::abs(l) && check_w.size() < 40) {
      check_w.push_back(l.imag() * (1 + 1e-7));
    }
  }
  if (std::isfinite(lo) && hi > 0) {
    const int count = std::max(24, static_cast<int>(std::ceil(4.0 * std::log10(1000.0 * hi / lo))) + 1);
    for (int i = 0; i < count; ++i) check_w.push_back(0.1 * lo * std::pow(1000.0 * hi / lo, i / (count - 1.0)));
  }
  std::sort(check_w.begin(), check_w.end());
  return check_w;
}

}  // namespace

LinearModel LoopModel(const LinearModel& model, int input, int output) {
  if (input < 0 || input >= model.num_inputs() || output < 0 || output >= model.num_outputs()) {
    throw std::out_of_range("LoopModel: pair (input " + std::to_string(input) + ", output " +
                            std::to_string(output) + ") out of range");
  }
  LinearModel siso;
  siso.A = model.A;
  siso.B = model.B.col(input);
  siso.C = model.C.row(output);
  siso.D = model.D.block(output, input, 1, 1);
  siso.input_names = {model.InputName(input)};
  siso.output_names = {model.OutputName(output)};
  return siso;
}

LoopResponse::LoopResponse(const LinearModel& model, int input, int output, double sign,
                           FrequencyResponseOptions response)
    : siso_(LoopModel(model, input, output)), sign_(sign), exact_(siso_, response) {}

std::optional<cd> LoopResponse::TryLAt(cd s) const {
  exact_count_.fetch_add(1, std::memory_order_relaxed);
  const std::optional<Eigen::MatrixXcd> g = exact_.TryEvaluateInputsAt({0}, s);
  if (!g) return std::nullopt;
  return sign_ * (*g)(0, 0);
}

std::optional<cd> LoopResponse::TryScanAt(cd s) const {
  const double r = std::abs(s);
  if (r < band_lo_ || r > band_hi_) return TryLAt(s);
  switch (form_) {
    case LoopScanForm::kModal: return ModalAt(s);
    case LoopScanForm::kTriangular: return TriangularAt(s);
    case LoopScanForm::kExact: break;
  }
  return TryLAt(s);
}

cd LoopResponse::LAt(cd s) const {
  const std::optional<cd> l = TryLAt(s);
  if (!l) ThrowPoleAt(s);
  return *l;
}

cd LoopResponse::ScanAt(cd s) const {
  const std::optional<cd> l = TryScanAt(s);
  if (!l) ThrowPoleAt(s);
  return *l;
}

std::optional<cd> LoopResponse::ModalAt(cd s) const {
  scan_count_.fetch_add(1, std::memory_order_relaxed);
  cd g = siso_.D(0, 0);
  for (Eigen::Index k = 0; k < lambda_.size(); ++k) {
    // r / (s - lambda) as r conj(den) / |den|^2: no library division (its
    // overflow guards cost more than the sum; |den| stays far inside range).
    const cd den = s - lambda_[k];
    const double norm = den.real() * den.real() + den.imag() * den.imag();
    if (norm == 0.0) return std::nullopt;
    g += residues_[k] * std::conj(den) * (1.0 / norm);
  }
  if (!std::isfinite(g.real()) || !std::isfinite(g.imag())) return std::nullopt;
  return sign_ * g;
}

// z = (s I - T)^-1 b_t from the last row up, column by column: once z_j (or
// the pair of a 2x2 block) is known, T's column above it is added into the
// right-hand sides of the rows above, real and imaginary parts apart.
std::optional<cd> LoopResponse::TriangularAt(cd s) const {
  scan_count_.fetch_add(1, std::memory_order_relaxed);
  const Eigen::Index n = t_.rows();
  thread_local Eigen::VectorXd re, im;
  re = bt_;
  im.setZero(n);
  cd y = siso_.D(0, 0);
  for (Eigen::Index j = n - 1; j >= 0;) {
    if (j > 0 && t_(j, j - 1) != 0.0) {
      // Rows j-1, j: [s - a, -b; -c, s - d] [z0; z1] = [r0; r1].
      const Eigen::Index i = j - 1;
      const cd a = s - t_(i, i), b = -t_(i, j), c = -t_(j, i), d = s - t_(j, j);
      const cd r0(re(i), im(i)), r1(re(j), im(j));
      const cd det = a * d - b * c;
      if (det == 0.0) return std::nullopt;
      const cd z0 = (r0 * d - b * r1) / det, z1 = (a * r1 - c * r0) / det;
      y += ct_(i) * z0 + ct_(j) * z1;
      re.head(i) += t_.col(i).head(i) * z0.real() + t_.col(j).head(i) * z1.real();
      im.head(i) += t_.col(i).head(i) * z0.imag() + t_.col(j).head(i) * z1.imag();
      j -= 2;
    } else {
      const cd pivot = s - t_(j, j);
      if (pivot == 0.0) return std::nullopt;
      const cd z = cd(re(j), im(j)) / pivot;
      y += ct_(j) * z;
      re.head(j) += t_.col(j).head(j) * z.real();
      im.head(j) += t_.col(j).head(j) * z.imag();
      j -= 1;
    }
  }
  if (!std::isfinite(y.real()) || !std::isfinite(y.imag())) return std::nullopt;
  return sign_ * y;
}

bool LoopResponse::Trust(const std::vector<double>& check_w, const LoopScanOptions& options) {
  // Relative error at each check frequency; a pole of the exact L there is
  // no test point, a pole of the form alone fails it.
  std::vector<double> error(check_w.size(), 0.0);
  std::vector<char> tested(check_w.size(), 0);
  band_lo_ = 0.0;
  band_hi_ = std::numeric_limits<double>::infinity();
  ParallelFor(check_w.size(), options.threads, [&](size_t k) {
    const std::optional<cd> e = TryLAt({0.0, check_w[k]});
    if (!e) return;
    tested[k] = 1;
    const std::optional<cd> m = TryScanAt({0.0, check_w[k]});
    error[k] = m ? std::abs(*e - *m) / std::max(std::abs(*e), 1e-300) : std::numeric_limits<double>::infinity();
  });
  // The longest run of consecutive passing check frequencies is the band;
  // all of them passing: every frequency.
  size_t best_first = 0, best_last = 0, best_count = 0, first = 0, count = 0, passed = 0, total = 0;
  double worst = 0.0, run_worst = 0.0, best_worst = 0.0;
  for (size_t k = 0; k < check_w.size(); ++k) {
    if (!tested[k]) continue;
    ++total;
    worst = std::max(worst, error[k]);
    if (error[k] < options.max_relative_error) {
      ++passed;
      if (count == 0) {
        first = k;
        run_worst = 0.0;
      }
      ++count;
      run_worst = std::max(run_worst, error[k]);
      if (count > best_count) {
        best_first = first;
        best_last = k;
        best_count = count;
        best_worst = run_worst;
      }
    } else {
      count = 0;
    }
  }
  if (total == 0 || passed == total) {
    scan_error_ = worst;
    return true;
  }
  if (best_count < 2) return false;
  band_lo_ = check_w[best_first];
  band_hi_ = check_w[best_last];
  scan_error_ = best_worst;
  return true;
}

std::string LoopScanOptions::Validate() const {
  return OptionCheck()
      .AtLeast("modal_min_states", modal_min_states, 0)
      .InClosed("max_relative_error", max_relative_error, 0, 1)
      .AtLeast("threads", threads, 0)
      .message();
}

void LoopResponse::ChooseScanForm(const EigenDecomposition* eig, const LoopScanOptions& options) {
  if (const std::string problem = options.Validate(); !problem.empty())
    throw std::invalid_argument("LoopResponse::ChooseScanForm: " + problem);
  form_ = LoopScanForm::kExact;
  scan_error_ = 0.0;
  band_lo_ = 0.0;
  band_hi_ = std::numeric_limits<double>::infinity();
  const Eigen::Index n = siso_.A.rows();
  if (n == 0) return;
  const bool large = options.modal_min_states > 0 && n >= options.modal_min_states;
  if (large && eig) {
    if (eig->size() != n) throw std::invalid_argument("LoopResponse: the eigendecomposition is not of the loop's A");
    const Eigen::MatrixXcd& v = eig->right;
    const Eigen::VectorXcd b = siso_.B.col(0).cast<cd>();
    // V^{-1} b from the left eigenvectors (rows of V^{-1}); by a pivoted LU
    // of V for a defective A (the check then rejects the modal form).
    const Eigen::VectorXcd vb = eig->defective() ? Eigen::VectorXcd(Eigen::PartialPivLU<Eigen::MatrixXcd>(v).solve(b))
                                                 : Eigen::VectorXcd(eig->left * b);
    const Eigen::VectorXcd cv = (siso_.C.row(0).cast<cd>() * v).transpose();
    lambda_ = eig->values;
    residues_ = cv.cwiseProduct(vb);
    form_ = LoopScanForm::kModal;
    if (Trust(LoopScanCheckFrequencies(eig->values), options)) return;
    form_ = LoopScanForm::kExact;
    lambda_.resize(0);
    residues_.resize(0);
  }
  if (large || !options.triangular) return;
  Eigen::MatrixXd ab = siso_.A;
  const Eigen::VectorXd scale = BalanceInPlace(ab);
  Eigen::RealSchur<Eigen::MatrixXd> schur(ab, /*computeU=*/true);
  if (schur.info() != Eigen::Success) return;
  t_ = schur.matrixT();
  // Below the subdiagonal of the blocks, exact zeros (Eigen leaves them so).
  for (Eigen::Index j = 0; j < n; ++j)
    for (Eigen::Index i = j + 2; i < n; ++i) t_(i, j) = 0.0;
  const Eigen::MatrixXd& u = schur.matrixU();
  bt_ = u.transpose() * scale.cwiseInverse().asDiagonal() * siso_.B.col(0);
  ct_ = (siso_.C.row(0) * scale.asDiagonal() * u).transpose();
  form_ = LoopScanForm::kTriangular;
  if (Trust(LoopScanCheckFrequencies(QuasiTriangularEigenvalues(t_)), options)) return;
  form_ = LoopScanForm::kExact;
  t_.resize(0, 0);
  bt_.resize(0);
  ct_.resize(0);
}

}  // namespace lvlin
