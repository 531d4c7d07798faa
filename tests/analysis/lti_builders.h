#pragma once
// Small state-space builders for the analysis tests. Each builds a model
// whose transfer function is known in closed form, so the tests can compare
// lvlin's numerics against formulas rather than against themselves.

#include <complex>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "lib/linear_model.h"

namespace lvlin::testing {

using cd = std::complex<double>;

/// Fills default names x1.., u1.., y1.. and units "1".
inline LinearModel Named(LinearModel m) {
  auto fill = [](std::vector<std::string>& names, std::vector<std::string>& units, int k,
                 const char* prefix) {
    if (static_cast<int>(names.size()) != k) {
      names.clear();
      for (int i = 0; i < k; ++i) names.push_back(prefix + std::to_string(i + 1));
    }
    units.assign(k, "1");
  };
  fill(m.state_names, m.state_units, m.num_states(), "x");
  fill(m.input_names, m.input_units, m.num_inputs(), "u");
  fill(m.output_names, m.output_units, m.num_outputs(), "y");
  return m;
}

/// Observable-canonical realisation of num(s)/den(s) (descending powers,
/// proper, den monic after normalisation).
inline LinearModel FromPolynomials(std::vector<double> num, std::vector<double> den) {
  const double lead = den.front();
  for (double& c : den) c /= lead;
  for (double& c : num) c /= lead;
  const int n = static_cast<int>(den.size()) - 1;
  while (static_cast<int>(num.size()) < n + 1) num.insert(num.begin(), 0.0);
  LinearModel m;
  m.A = Eigen::MatrixXd::Zero(n, n);
  m.B = Eigen::MatrixXd::Zero(n, 1);
  m.C = Eigen::MatrixXd::Zero(1, n);
  m.D = Eigen::MatrixXd::Constant(1, 1, num[0]);
  // x_i' = -a_i x_1 + x_{i+1} + (b_i - a_i b_0) u,  y = x_1 + b_0 u
  for (int i = 0; i < n; ++i) {
    m.A(i, 0) = -den[i + 1];
    if (i + 1 < n) m.A(i, i + 1) = 1.0;
    m.B(i, 0) = num[i + 1] - den[i + 1] * num[0];
  }
  if (n > 0) m.C(0, 0) = 1.0;
  return Named(m);
}

/// Evaluates a polynomial (descending powers) at s.
inline cd Polyval(const std::vector<double>& p, cd s) {
  cd v = 0.0;
  for (double c : p) v = v * s + c;
  return v;
}

/// Product of two polynomials.
inline std::vector<double> Polymul(const std::vector<double>& a, const std::vector<double>& b) {
  std::vector<double> c(a.size() + b.size() - 1, 0.0);
  for (size_t i = 0; i < a.size(); ++i) {
    for (size_t j = 0; j < b.size(); ++j) c[i + j] += a[i] * b[j];
  }
  return c;
}

/// Sum of two polynomials (aligned at the constant term).
inline std::vector<double> Polyadd(std::vector<double> a, std::vector<double> b) {
  if (a.size() < b.size()) std::swap(a, b);
  const size_t off = a.size() - b.size();
  for (size_t i = 0; i < b.size(); ++i) a[off + i] += b[i];
  return a;
}

/// wn^2 / (s^2 + 2 zeta wn s + wn^2), phase-variable form.
inline LinearModel SecondOrder(double wn, double zeta) {
  LinearModel m;
  m.A.resize(2, 2);
  m.A << 0.0, 1.0, -wn * wn, -2.0 * zeta * wn;
  m.B.resize(2, 1);
  m.B << 0.0, wn * wn;
  m.C.resize(1, 2);
  m.C << 1.0, 0.0;
  m.D = Eigen::MatrixXd::Zero(1, 1);
  return Named(m);
}

/// The same wn^2 / (s^2 + 2 zeta wn s + wn^2) in real modal form:
/// A = [-sigma wd; -wd -sigma], B = [0; 1], C = [wn^2/wd 0], where
/// sigma = zeta wn and wd = wn sqrt(1 - zeta^2) (0 < zeta < 1). Entries scale
/// with wn rather than wn^2, as a structural model's do.
inline LinearModel ModalSecondOrder(double wn, double zeta) {
  const double sigma = zeta * wn, wd = wn * std::sqrt(1.0 - zeta * zeta);
  LinearModel m;
  m.A.resize(2, 2);
  m.A << -sigma, wd, -wd, -sigma;
  m.B.resize(2, 1);
  m.B << 0.0, 1.0;
  m.C.resize(1, 2);
  m.C << wn * wn / wd, 0.0;
  m.D = Eigen::MatrixXd::Zero(1, 1);
  return Named(m);
}

inline cd SecondOrderResponse(double wn, double zeta, cd s) {
  return wn * wn / (s * s + 2.0 * zeta * wn * s + wn * wn);
}

/// SISO series connection: y = second(first(u)). States of `first` first.
inline LinearModel SeriesSiso(const LinearModel& first, const LinearModel& second) {
  const int n1 = first.num_states(), n2 = second.num_states();
  LinearModel m;
  m.A = Eigen::MatrixXd::Zero(n1 + n2, n1 + n2);
  m.A.topLeftCorner(n1, n1) = first.A;
  m.A.bottomRightCorner(n2, n2) = second.A;
  m.A.bottomLeftCorner(n2, n1) = second.B * first.C;
  m.B.resize(n1 + n2, 1);
  m.B << first.B, second.B * first.D;
  m.C.resize(1, n1 + n2);
  m.C << second.D * first.C, second.C;
  m.D = second.D * first.D;
  return Named(m);
}

/// x -> T x: A' = T A T^{-1}, B' = T B, C' = C T^{-1}. Same transfer function.
inline LinearModel Transformed(const LinearModel& m, const Eigen::MatrixXd& t) {
  LinearModel r = m;
  const Eigen::MatrixXd ti = t.inverse();
  r.A = t * m.A * ti;
  r.B = t * m.B;
  r.C = m.C * ti;
  return r;
}

/// A well-conditioned pseudo-random similarity: I + 0.4 * (uniform in [-1, 1]) / sqrt(n).
inline Eigen::MatrixXd RandomSimilarity(int n, unsigned seed) {
  std::srand(seed);
  return Eigen::MatrixXd::Identity(n, n) +
         0.4 / std::sqrt(static_cast<double>(n)) * Eigen::MatrixXd::Random(n, n);
}

/// Scales the model by the exact diagonal similarity 2^{e_i}: the transfer
/// function is unchanged bit for bit while A becomes badly scaled.
inline LinearModel PowerOfTwoScaled(const LinearModel& m, const std::vector<int>& exponents) {
  LinearModel r = m;
  for (int i = 0; i < m.num_states(); ++i) {
    const double t = std::ldexp(1.0, exponents[i]);
    r.A.row(i) *= t;
    r.A.col(i) /= t;
    r.B.row(i) *= t;
    r.C.col(i) /= t;
  }
  return r;
}

/// Relative error |a - b| / |b|.
inline double RelErr(cd a, cd b) { return std::abs(a - b) / std::abs(b); }

}  // namespace lvlin::testing
