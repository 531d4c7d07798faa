#include "analysis/modal_bode.h"

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <map>
#include <numbers>
#include <optional>
#include <stdexcept>
#include <utility>

#include <Eigen/Dense>

#include "lib/option_check.h"
#include "lib/parallel_for.h"

namespace lvlin {

namespace {

using cd = std::complex<double>;

// Every pair, input-major, when none is asked for; a bad index throws as in
// ComputeBodes.
std::vector<IoPair> ResolvePairs(const LinearModel& model, const std::vector<IoPair>& pairs) {
  std::vector<IoPair> out = pairs;
  if (out.empty())
    for (int j = 0; j < model.num_inputs(); ++j)
      for (int i = 0; i < model.num_outputs(); ++i) out.push_back({j, i});
  for (const IoPair& pr : out)
    if (pr.input < 0 || pr.input >= model.num_inputs() || pr.output < 0 || pr.output >= model.num_outputs())
      throw std::out_of_range("ComputeModalBodes: pair (input " + std::to_string(pr.input) + ", output " +
                              std::to_string(pr.output) + ") out of range");
  return out;
}

// Step 1: indices of the check frequencies on the (ascending) grid.
std::vector<size_t> CheckIndices(const std::vector<double>& freq_hz, const Eigen::VectorXcd& values,
                                 int checks_per_decade) {
  std::vector<size_t> checks = {0, freq_hz.size() - 1};
  const auto nearest = [&freq_hz](double f) {
    const auto it = std::lower_bound(freq_hz.begin(), freq_hz.end(), f);
    if (it == freq_hz.begin()) return size_t{0};
    if (it == freq_hz.end()) return freq_hz.size() - 1;
    const size_t i = static_cast<size_t>(it - freq_hz.begin());
    return f - freq_hz[i - 1] <= freq_hz[i] - f ? i - 1 : i;
  };
  const double f_lo = freq_hz.front(), f_hi = freq_hz.back();
  for (const cd& l : values) {
    const double f = l.imag() / (2.0 * std::numbers::pi);
    if (l.imag() > 0 && f >= f_lo && f <= f_hi) checks.push_back(nearest(f));
  }
  if (f_lo > 0 && f_hi > f_lo) {
    const int count = std::max(2, static_cast<int>(std::ceil(checks_per_decade * std::log10(f_hi / f_lo))) + 1);
    for (int i = 0; i < count; ++i) checks.push_back(nearest(f_lo * std::pow(f_hi / f_lo, i / (count - 1.0))));
  }
  std::sort(checks.begin(), checks.end());
  checks.erase(std::unique(checks.begin(), checks.end()), checks.end());
  return checks;
}

}  // namespace

std::string ModalBodeOptions::Validate() const {
  return OptionCheck()
      .AtLeast("min_states", min_states, 0)
      .InClosed("max_relative_error", max_relative_error, 0, 1e-3)
      .AtLeast("checks_per_decade", checks_per_decade, 1)
      .message();
}

std::vector<BodeCurve> ComputeModalBodes(const LinearModel& model, const std::vector<IoPair>& pairs_in,
                                         const std::vector<double>& freq_hz, const EigenDecomposition& eig,
                                         const FrequencyResponseOptions& exact, const ModalBodeOptions& options,
                                         ModalBodeSummary* summary) {
  if (const std::string problem = options.Validate(); !problem.empty())
    throw std::invalid_argument("ComputeModalBodes: " + problem);
  CheckEigenDecompositionOf(model.A, eig, "ComputeModalBodes");
  const std::vector<IoPair> pairs = ResolvePairs(model, pairs_in);
  ModalBodeSummary local;
  ModalBodeSummary& sum = summary ? *summary : local;
  sum = {};
  const int n = model.num_states();
  const bool modal = options.min_states > 0 && n >= options.min_states && !eig.defective() &&
                     options.max_relative_error > 0 && freq_hz.size() >= 2 &&
                     std::is_sorted(freq_hz.begin(), freq_hz.end());
  if (!modal) {
    sum.exact_points = static_cast<long>(freq_hz.size());
    return ComputeBodes(model, pairs, freq_hz, exact);
  }
  sum.modal = true;

  // The inputs the pairs use (one solve each at an exact point) and the
  // residues of every pair, r(k, pair) = (C v_k)_output (w_k^T B)_input.
  std::map<int, Eigen::Index> column_of;
  for (const IoPair& pr : pairs) column_of.emplace(pr.input, 0);
  std::vector<int> inputs;
  for (auto& [input, col] : column_of) {
    col = static_cast<Eigen::Index>(inputs.size());
    inputs.push_back(input);
  }
  const Eigen::MatrixXcd cv = model.C.cast<cd>() * eig.right;  // p x n
  Eigen::MatrixXcd wb(n, static_cast<Eigen::Index>(inputs.size()));
  for (size_t j = 0; j < inputs.size(); ++j)
    wb.col(static_cast<Eigen::Index>(j)) = eig.left * model.B.col(inputs[j]).cast<cd>();
  const Eigen::Index np = static_cast<Eigen::Index>(pairs.size());
  Eigen::MatrixXcd residues(n, np);
  Eigen::VectorXcd d(np);
  for (Eigen::Index k = 0; k < np; ++k) {
    const IoPair& pr = pairs[static_cast<size_t>(k)];
    residues.col(k) = cv.row(pr.output).transpose().cwiseProduct(wb.col(column_of.at(pr.input)));
    d(k) = model.D(pr.output, pr.input);
  }
  const Eigen::MatrixXcd residues_t = residues.transpose();

  // The modal value of every pair at every grid point (column i), NaN where
  // s is an eigenvalue.
  const size_t nf = freq_hz.size();
  Eigen::MatrixXcd g(np, static_cast<Eigen::Index>(nf));
  ParallelFor(nf, exact.threads, [&](size_t i) {
    const cd s(0.0, 2.0 * std::numbers::pi * freq_hz[i]);
    // 1 / (s - lambda_k) as conj / |.|^2, without the library division's
    // overflow guards; s at an eigenvalue gives a non-finite value.
    const Eigen::ArrayXcd den = s - eig.values.array();
    const Eigen::VectorXcd inv = (den.conjugate() * den.abs2().inverse()).matrix();
    g.col(static_cast<Eigen::Index>(i)) = d + residues_t * inv;
  });

  // Steps 1 and 2: the checks, exact at each.
  const FrequencyResponseEvaluator eval(model, exact);
  auto solve = [&](size_t i) {
    const Eigen::MatrixXcd e = eval.EvaluateInputsAt(inputs, {0.0, 2.0 * std::numbers::pi * freq_hz[i]});
    Eigen::VectorXcd col(np);
    for (Eigen::Index k = 0; k < np; ++k) {
      const IoPair& pr = pairs[static_cast<size_t>(k)];
      col(k) = e(pr.output, column_of.at(pr.input));
    }
    return col;
  };
  const std::vector<size_t> checks = CheckIndices(freq_hz, eig.values, options.checks_per_decade);
  std::vector<double> error(checks.size(), 0.0);
  std::vector<char> is_exact(nf, 0);
  ParallelFor(checks.size(), exact.threads, [&](size_t c) {
    const Eigen::Index i = static_cast<Eigen::Index>(checks[c]);
    const Eigen::VectorXcd e = solve(checks[c]);
    double worst = 0.0;
    for (Eigen::Index k = 0; k < np; ++k) {
      const double diff = std::abs(g(k, i) - e(k));
      worst = std::max(worst, std::isfinite(diff) ? diff / std::max(std::abs(e(k)), 1e-300)
                                                  : std::numeric_limits<double>::infinity());
    }
    error[c] = worst;
    g.col(i) = e;
  });
  for (size_t c = 0; c < checks.size(); ++c) {
    is_exact[checks[c]] = 1;
    if (error[c] <= options.max_relative_error) {
      sum.max_checked_error = std::max(sum.max_checked_error, error[c]);
    } else {
      ++sum.failed_checks;
    }
  }
  sum.checks = static_cast<int>(checks.size());

  // Step 3: points not between two passing checks, or not finite, exactly.
  std::vector<size_t> redo;
  for (size_t c = 0; c + 1 < checks.size(); ++c) {
    const bool trusted = error[c] <= options.max_relative_error && error[c + 1] <= options.max_relative_error;
    for (size_t i = checks[c] + 1; i < checks[c + 1]; ++i)
      if (!trusted || !g.col(static_cast<Eigen::Index>(i)).allFinite()) redo.push_back(i);
  }
  ParallelFor(redo.size(), exact.threads, [&](size_t r) { g.col(static_cast<Eigen::Index>(redo[r])) = solve(redo[r]); });
  for (size_t i : redo) is_exact[i] = 1;
  sum.exact_points = std::count(is_exact.begin(), is_exact.end(), 1);
  sum.modal_points = static_cast<long>(nf) - sum.exact_points;

  std::vector<BodeCurve> curves;
  curves.reserve(pairs.size());
  for (Eigen::Index k = 0; k < np; ++k) {
    const IoPair& pr = pairs[static_cast<size_t>(k)];
    std::vector<cd> response(nf);
    for (size_t i = 0; i < nf; ++i) response[i] = g(k, static_cast<Eigen::Index>(i));
    curves.push_back(MakeBodeCurve(model.InputName(pr.input), model.OutputName(pr.output), freq_hz, std::move(response)));
  }
  return curves;
}

}  // namespace lvlin
