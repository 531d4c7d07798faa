#include "analysis/eigen_table.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <numeric>
#include <stdexcept>


namespace lvlin {

namespace {

std::string StateName(const LinearModel& m, int k) {
  if (k < static_cast<int>(m.state_names.size()) && !m.state_names[k].empty()) {
    return m.state_names[k];
  }
  return "x" + std::to_string(k + 1);
}

}  // namespace

std::vector<EigenEntry> ComputeEigenTable(const LinearModel& model, int num_dominant) {
  const Eigen::Index n = model.A.rows();
  if (model.A.cols() != n) {
    throw std::invalid_argument("ComputeEigenTable: A is " + std::to_string(n) + "x" +
                                std::to_string(model.A.cols()) + ", not square");
  }
  if (!model.A.allFinite()) throw std::invalid_argument("ComputeEigenTable: A holds NaN or Inf");
  if (n == 0) return {};
  return ComputeEigenTable(model, ComputeEigenDecomposition(model.A), num_dominant);
}

std::vector<EigenEntry> ComputeEigenTable(const LinearModel& model, const EigenDecomposition& eig,
                                          int num_dominant) {
  CheckEigenDecompositionOf(model.A, eig, "ComputeEigenTable");
  const Eigen::Index n = model.A.rows();
  if (n == 0) return {};
  const Eigen::VectorXcd& lambda = eig.values;
  const Eigen::MatrixXcd& v = eig.right;  // columns of unit 2-norm
  const bool defective = eig.defective();
  const Eigen::MatrixXcd& w = eig.left;  // w.row(i) is the left eigenvector of lambda(i), w V = I

  const PoleClassification poles = ClassifyPoles(eig);
  std::vector<EigenEntry> table(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    EigenEntry& e = table[i];
    const std::complex<double> l = lambda(i);
    e.value = l;
    const double mag = std::abs(l);
    e.freq_hz = mag / (2.0 * std::numbers::pi);
    e.damping = mag > 0.0 ? -l.real() / mag : 0.0;
    e.time_constant_s = l.real() != 0.0 ? 1.0 / std::abs(l.real())
                                        : std::numeric_limits<double>::infinity();
    e.side = poles.poles[i].side;
    e.stable = e.side == PoleSide::kStable;
    e.roundoff_radius = poles.poles[i].roundoff_radius;
    if (e.damping == -0.0) e.damping = 0.0;

    Eigen::VectorXd p(n);
    for (Eigen::Index k = 0; k < n; ++k) {
      p(k) = defective ? std::norm(v(k, i)) : std::abs(v(k, i) * w(i, k));
    }
    const double total = p.sum();
    if (total > 0.0) p /= total;
    e.participation_from_right_only = defective;
    std::vector<int> order(n);
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return p(a) > p(b); });
    const int keep = std::min<int>(std::max(num_dominant, 1), static_cast<int>(n));
    for (int r = 0; r < keep; ++r) {
      if (r > 0 && p(order[r]) < 0.01) break;
      e.dominant.push_back(StateName(model, order[r]));
      e.dominant_participation.push_back(p(order[r]));
    }
  }

  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    const EigenEntry &x = table[a], &y = table[b];
    if (x.freq_hz != y.freq_hz) return x.freq_hz < y.freq_hz;
    if (x.value.imag() != y.value.imag()) return x.value.imag() > y.value.imag();
    return x.value.real() < y.value.real();
  });
  std::vector<EigenEntry> sorted(n);
  for (Eigen::Index r = 0; r < n; ++r) sorted[r] = std::move(table[order[r]]);

  // Pair conjugates: dgeev returns exact conjugates (same real part,
  // opposite imaginary part) from each 2x2 block of the real Schur form, and
  // |conj(l)| == |l| exactly, so a partner sits among the following entries
  // of equal frequency.
  for (Eigen::Index r = 0; r < n; ++r) {
    if (!(sorted[r].value.imag() > 0.0) || sorted[r].conjugate_index >= 0) continue;
    for (Eigen::Index q = r + 1; q < n && sorted[q].freq_hz == sorted[r].freq_hz; ++q) {
      if (sorted[q].conjugate_index < 0 && sorted[q].value == std::conj(sorted[r].value)) {
        sorted[r].conjugate_index = static_cast<int>(q);
        sorted[q].conjugate_index = static_cast<int>(r);
        break;
      }
    }
  }
  return sorted;
}

}  // namespace lvlin
