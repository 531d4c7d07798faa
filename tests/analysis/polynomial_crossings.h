#pragma once
// Independent reference for loop crossings of a rational L(s) = N(s)/D(s):
// polynomial algebra in w instead of state space plus root bracketing.
//   gain crossings:  |N(jw)|^2 - |D(jw)|^2 = 0
//   phase crossings: Im(N(jw) conj D(jw)) = 0 with Re(N conj D) < 0
// Real positive roots come from the companion-matrix eigenvalues and are
// polished by Newton's method in long double.

#include <algorithm>
#include <complex>
#include <vector>

#include <Eigen/Eigenvalues>

namespace lvlin::testing {

using ld = long double;
using cld = std::complex<long double>;

/// Coefficients (ascending powers of w) of P(jw) for P given in descending powers of s.
inline std::vector<cld> InJw(const std::vector<double>& desc) {
  const int deg = static_cast<int>(desc.size()) - 1;
  std::vector<cld> c(deg + 1);
  const cld j(0, 1);
  cld jk = 1;
  for (int k = 0; k <= deg; ++k) {
    c[k] = static_cast<ld>(desc[deg - k]) * jk;
    jk *= j;
  }
  return c;
}

inline std::vector<cld> Mul(const std::vector<cld>& a, const std::vector<cld>& b) {
  std::vector<cld> c(a.size() + b.size() - 1, 0);
  for (size_t i = 0; i < a.size(); ++i)
    for (size_t k = 0; k < b.size(); ++k) c[i + k] += a[i] * b[k];
  return c;
}

inline std::vector<cld> Conj(std::vector<cld> a) {
  for (auto& x : a) x = std::conj(x);
  return a;
}

inline ld Horner(const std::vector<ld>& asc, ld x, ld* deriv = nullptr) {
  ld v = 0, d = 0;
  for (int k = static_cast<int>(asc.size()) - 1; k >= 0; --k) {
    d = d * x + v;
    v = v * x + asc[k];
  }
  if (deriv) *deriv = d;
  return v;
}

/// Positive real roots of a real polynomial (ascending coefficients).
inline std::vector<double> PositiveRoots(std::vector<ld> asc) {
  while (asc.size() > 1 && std::abs(asc.back()) < 1e-300L) asc.pop_back();
  // Strip roots at w = 0.
  while (asc.size() > 1 && asc.front() == 0) asc.erase(asc.begin());
  const int deg = static_cast<int>(asc.size()) - 1;
  std::vector<double> roots;
  if (deg < 1) return roots;
  Eigen::MatrixXd comp = Eigen::MatrixXd::Zero(deg, deg);
  for (int i = 0; i < deg; ++i) comp(0, i) = -static_cast<double>(asc[deg - 1 - i] / asc[deg]);
  for (int i = 1; i < deg; ++i) comp(i, i - 1) = 1.0;
  const Eigen::VectorXcd ev = Eigen::EigenSolver<Eigen::MatrixXd>(comp, false).eigenvalues();
  for (const auto& r : ev) {
    if (r.real() <= 0 || std::abs(r.imag()) > 1e-6 * std::abs(r)) continue;
    ld x = r.real();
    for (int it = 0; it < 50; ++it) {
      ld d;
      const ld v = Horner(asc, x, &d);
      if (d == 0) break;
      const ld step = v / d;
      x -= step;
      if (std::abs(step) < 1e-19L * std::abs(x)) break;
    }
    roots.push_back(static_cast<double>(x));
  }
  std::sort(roots.begin(), roots.end());
  roots.erase(std::unique(roots.begin(), roots.end(),
                          [](double a, double b) { return std::abs(a - b) < 1e-12 * b; }),
              roots.end());
  return roots;
}

struct ReferenceCrossings {
  std::vector<double> gain_w;   ///< rad/s
  std::vector<double> phase_w;  ///< rad/s, Re L < 0 only, w > 0
};

inline ReferenceCrossings PolynomialCrossings(const std::vector<double>& num,
                                              const std::vector<double>& den) {
  const std::vector<cld> n = InJw(num), d = InJw(den);
  const std::vector<cld> nn = Mul(n, Conj(n)), dd = Mul(d, Conj(d)), nd = Mul(n, Conj(d));
  std::vector<ld> gain(std::max(nn.size(), dd.size()), 0), im(nd.size()), re(nd.size());
  for (size_t k = 0; k < nn.size(); ++k) gain[k] += nn[k].real();
  for (size_t k = 0; k < dd.size(); ++k) gain[k] -= dd[k].real();
  for (size_t k = 0; k < nd.size(); ++k) {
    im[k] = nd[k].imag();
    re[k] = nd[k].real();
  }
  ReferenceCrossings r;
  r.gain_w = PositiveRoots(gain);
  for (double w : PositiveRoots(im)) {
    if (Horner(re, w) < 0) r.phase_w.push_back(w);
  }
  return r;
}

/// L(jw) = N(jw) / D(jw) in long double.
inline std::complex<double> RationalAt(const std::vector<double>& num,
                                       const std::vector<double>& den, double w) {
  auto eval = [&](const std::vector<double>& p) {
    cld v = 0;
    for (double c : p) v = v * cld(0, w) + static_cast<ld>(c);
    return v;
  };
  const cld l = eval(num) / eval(den);
  return {static_cast<double>(l.real()), static_cast<double>(l.imag())};
}

}  // namespace lvlin::testing
