#pragma once
// Flexible-launcher-like large models for the sparse tests and benches.
//
// States: num_modes lightly damped bending modes in generalised coordinates
// (eta_k, eta_dot_k), then num_border "rigid body, nozzle, actuator and
// controller" states r:
//   eta_k'     = eta_dot_k
//   eta_dot_k' = -w_k^2 eta_k - 2 zeta_k w_k eta_dot_k + sum_i phi_ki r_i
//   r_i'       = -a_i r_i + eps sum_j c_ij r_j
//                + sum_k psi_ik (w_k eta_k + eta_dot_k)
// so the border rows are dense (the rigid body and the sensors feeding the
// controller see every mode) and the eta_dot rows have dense border columns
// (the nozzle and actuator forces excite every mode): A is a 2 x 2-block
// diagonal bordered by dense rows and columns. Inputs drive the border
// (actuator commands), outputs see every state (sensors on the flexible
// structure). Frequencies log-spaced from f_min_hz to f_max_hz, damping
// ratios log-spaced from zeta_min to zeta_max in a shuffled order (the
// lowest modes include the lightest damping).

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include <Eigen/SparseCore>

#include "analysis/frequency_response.h"

namespace lvlin::testing {

struct BorderedModalSpec {
  int num_modes = 140;
  int num_border = 20;
  int num_inputs = 2;
  int num_outputs = 3;
  double f_min_hz = 0.5;
  double f_max_hz = 200.0;
  double zeta_min = 0.001;
  double zeta_max = 0.02;
  /// Modal sensitivity to the border states (psi), relative.
  double feedback = 1e-3;
  unsigned seed = 7;
};

struct BorderedModal {
  SparseStateSpace model;
  std::vector<double> freq_hz, zeta;  ///< uncoupled modal data, per mode
};

inline BorderedModal MakeBorderedModal(const BorderedModalSpec& spec) {
  std::mt19937 rng(spec.seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const int nm = spec.num_modes, nb = spec.num_border, n = 2 * nm + nb;
  BorderedModal out;
  out.freq_hz.resize(nm);
  out.zeta.resize(nm);
  std::vector<int> order(nm);
  for (int k = 0; k < nm; ++k) order[k] = k;
  std::shuffle(order.begin() + 1, order.end(), rng);  // mode 0 keeps zeta_min
  for (int k = 0; k < nm; ++k) {
    const double t = nm > 1 ? static_cast<double>(k) / (nm - 1) : 0.0;
    out.freq_hz[k] = spec.f_min_hz * std::pow(spec.f_max_hz / spec.f_min_hz, t);
    const double tz = nm > 1 ? static_cast<double>(order[k]) / (nm - 1) : 0.0;
    out.zeta[k] = spec.zeta_min * std::pow(spec.zeta_max / spec.zeta_min, tz);
  }
  std::vector<Eigen::Triplet<double>> a, b, c;
  const int r0 = 2 * nm;
  for (int k = 0; k < nm; ++k) {
    const double w = 2.0 * std::numbers::pi * out.freq_hz[k];
    const int e = 2 * k, ed = 2 * k + 1;
    a.emplace_back(e, ed, 1.0);
    a.emplace_back(ed, e, -w * w);
    a.emplace_back(ed, ed, -2.0 * out.zeta[k] * w);
    for (int i = 0; i < nb; ++i) {
      a.emplace_back(ed, r0 + i, u(rng));
      const double psi = spec.feedback * u(rng);
      a.emplace_back(r0 + i, e, psi * w);
      a.emplace_back(r0 + i, ed, psi);
    }
  }
  for (int i = 0; i < nb; ++i) {
    a.emplace_back(r0 + i, r0 + i, -(1.0 + 49.0 * i / std::max(1, nb - 1)));
    for (int j = 0; j < nb; ++j) {
      if (j != i) a.emplace_back(r0 + i, r0 + j, 0.05 * u(rng));
    }
    for (int q = 0; q < spec.num_inputs; ++q) b.emplace_back(r0 + i, q, u(rng));
  }
  for (int o = 0; o < spec.num_outputs; ++o) {
    for (int j = 0; j < n; ++j) {
      // modal displacement seen with its frequency scale, so every mode shows
      const int k = j / 2;
      const double w = j < r0 ? 2.0 * std::numbers::pi * out.freq_hz[k] : 1.0;
      c.emplace_back(o, j, (j < r0 && j % 2 == 0 ? w : 1.0) * u(rng));
    }
  }
  out.model.A.resize(n, n);
  out.model.A.setFromTriplets(a.begin(), a.end());
  out.model.B.resize(n, spec.num_inputs);
  out.model.B.setFromTriplets(b.begin(), b.end());
  out.model.C.resize(spec.num_outputs, n);
  out.model.C.setFromTriplets(c.begin(), c.end());
  out.model.D = Eigen::MatrixXd::Zero(spec.num_outputs, spec.num_inputs);
  return out;
}

inline LinearModel ToDense(const SparseStateSpace& s) {
  LinearModel m;
  m.A = Eigen::MatrixXd(s.A);
  m.B = Eigen::MatrixXd(s.B);
  m.C = Eigen::MatrixXd(s.C);
  m.D = s.D;
  return m;
}

/// Reference G(s) by a dense complex LU of (s I - A), optionally with one
/// step of iterative refinement (the same working precision).
inline Eigen::MatrixXcd DenseLuResponse(const LinearModel& m, std::complex<double> s,
                                        bool refine = true) {
  using cd = std::complex<double>;
  Eigen::MatrixXcd a = -m.A.cast<cd>();
  a.diagonal().array() += s;
  const Eigen::PartialPivLU<Eigen::MatrixXcd> lu(a);
  const Eigen::MatrixXcd b = m.B.cast<cd>();
  Eigen::MatrixXcd x = lu.solve(b);
  if (refine) x += lu.solve(Eigen::MatrixXcd(b - a * x));
  return m.C.cast<cd>() * x + m.D.cast<cd>();
}

}  // namespace lvlin::testing
