#pragma once
// Scalar helpers of the analysis tests: pi (one definition, `using
// testing::kPi;` in each source), unit conversions at the edge and a
// test-side root finder, independent of the Brent search the margins use.
#include <cmath>
#include <numbers>

namespace lvlin::testing {

inline constexpr double kPi = std::numbers::pi;

inline double Hz(double omega_rad_s) { return omega_rad_s / (2 * std::numbers::pi); }
inline double Db(double magnitude) { return 20 * std::log10(magnitude); }

/// Root of f on [a, b] (f(a), f(b) of opposite signs) by bisection, until the
/// bracket is below 1e-14 relative (at most 200 halvings).
template <class F>
double Bisect(F f, double a, double b) {
  double fa = f(a);
  for (int i = 0; i < 200 && b - a > 1e-14 * std::abs(b); ++i) {
    const double m = 0.5 * (a + b), fm = f(m);
    if ((fm < 0) == (fa < 0)) {
      a = m;
      fa = fm;
    } else {
      b = m;
    }
  }
  return 0.5 * (a + b);
}

}  // namespace lvlin::testing
