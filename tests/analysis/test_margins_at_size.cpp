// Margins of a loop through a large flexible model: every gain and phase
// crossover found, counted against a brute-force scan of the closed-form
// response on a grid far denser than any damping bandwidth, with the modal
// scan on and off.

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include <Eigen/SparseCore>

#include "analysis/margins.h"
#include "tests/analysis/test_math.h"

namespace lvlin {
namespace {

using cd = std::complex<double>;
using testing::kPi;

// L(s) = k0 a / (s + a) + sum_k g_k w_k^2 / (s^2 + 2 zeta_k w_k s + w_k^2):
// a first-order "rigid" part below 1 and lightly damped modes whose peaks
// g_k / (2 zeta_k) rise above 1 (two gain crossovers each) with alternating
// signs (phase crossovers). States: the lag, then (eta, eta_dot) per mode.
struct ModalLoop {
  double k0 = 0.6, a = 2.0;
  std::vector<double> w, zeta, g;

  cd At(cd s) const {
    cd l = k0 * a / (s + a);
    for (size_t k = 0; k < w.size(); ++k) {
      l += g[k] * w[k] * w[k] / (s * s + 2.0 * zeta[k] * w[k] * s + w[k] * w[k]);
    }
    return l;
  }

  LinearModel Model() const {
    const int m = static_cast<int>(w.size()), n = 1 + 2 * m;
    LinearModel lm;
    lm.A = Eigen::MatrixXd::Zero(n, n);
    lm.B = Eigen::MatrixXd::Zero(n, 1);
    lm.C = Eigen::MatrixXd::Zero(1, n);
    lm.D = Eigen::MatrixXd::Zero(1, 1);
    lm.A(0, 0) = -a;
    lm.B(0, 0) = k0 * a;
    lm.C(0, 0) = 1.0;
    for (int k = 0; k < m; ++k) {
      const int e = 1 + 2 * k;
      lm.A(e, e + 1) = 1.0;
      lm.A(e + 1, e) = -w[k] * w[k];
      lm.A(e + 1, e + 1) = -2.0 * zeta[k] * w[k];
      lm.B(e + 1, 0) = g[k] * w[k] * w[k];
      lm.C(0, e) = 1.0;
    }
    return lm;
  }
};

ModalLoop MakeLoop(int modes, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  ModalLoop l;
  for (int k = 0; k < modes; ++k) {
    const double f = 1.0 * std::pow(200.0, static_cast<double>(k) / (modes - 1));
    l.w.push_back(2 * kPi * f);
    l.zeta.push_back(0.001 * std::pow(20.0, u(rng)));
    // Peak g / (2 zeta) between about 0.3 and 30: most modes cross, some not.
    l.g.push_back((k % 2 ? -1.0 : 1.0) * l.zeta.back() * std::pow(10.0, -0.2 + 2.0 * u(rng)));
  }
  return l;
}

struct Counts {
  std::vector<double> gain_hz, phase_hz;
};

// Sign changes of |L| - 1 and of Im L (with Re L < 0) on a grid with 100
// points per half-power bandwidth across +-30 bandwidths of every mode plus
// 20000 log-spaced points from 1e-3 to 1e4 Hz (plus the static crossover
// at 0 Hz when L(0) < 0).
Counts BruteForce(const ModalLoop& l) {
  std::vector<double> w;
  for (int i = 0; i < 20000; ++i) w.push_back(2 * kPi * 1e-3 * std::pow(1e7, i / 19999.0));
  for (size_t k = 0; k < l.w.size(); ++k) {
    const double sigma = l.zeta[k] * l.w[k];
    for (int i = -3000; i <= 3000; ++i) w.push_back(l.w[k] + sigma * i / 100.0);
  }
  std::sort(w.begin(), w.end());
  Counts c;
  if (l.At(0.0).real() < 0) c.phase_hz.push_back(0.0);
  cd prev = l.At(cd(0, w[0]));
  for (size_t i = 1; i < w.size(); ++i) {
    const cd cur = l.At(cd(0, w[i]));
    if ((std::abs(prev) < 1) != (std::abs(cur) < 1)) c.gain_hz.push_back(w[i] / (2 * kPi));
    if ((prev.imag() < 0) != (cur.imag() < 0) && (prev.real() < 0 || cur.real() < 0)) {
      c.phase_hz.push_back(w[i] / (2 * kPi));
    }
    prev = cur;
  }
  return c;
}

TEST(MarginsAtSize, EveryCrossingOfAFlexibleLoopAgainstBruteForce) {
  const ModalLoop l = MakeLoop(120, 3);  // 241 states
  const Counts ref = BruteForce(l);
  ASSERT_GT(ref.gain_hz.size(), 50u);  // "dozens of each"
  ASSERT_GT(ref.phase_hz.size(), 24u);
  const LinearModel m = l.Model();
  for (int modal_min : {200, 0}) {  // modal scan on, then off (exact everywhere)
    MarginOptions opt;
    opt.modal_scan_min_states = modal_min;
    const LoopMargins r = ComputeLoopMargins(m, 0, 0, +1.0, opt);
    ASSERT_EQ(r.gain_crossovers.size(), ref.gain_hz.size()) << "modal_min " << modal_min;
    ASSERT_EQ(r.phase_crossovers.size(), ref.phase_hz.size()) << "modal_min " << modal_min;
    for (size_t i = 0; i < ref.gain_hz.size(); ++i) {
      const double f = r.gain_crossovers[i].freq_hz;
      // Brute-force grid spacing bounds the reference; the crossing itself is exact.
      EXPECT_NEAR(f, ref.gain_hz[i], 2e-3 * f) << i;
      EXPECT_NEAR(std::abs(l.At(cd(0, 2 * kPi * f))), 1.0, 1e-8) << i;
    }
    for (size_t i = 0; i < ref.phase_hz.size(); ++i) {
      const double f = r.phase_crossovers[i].freq_hz;
      EXPECT_NEAR(f, ref.phase_hz[i], 2e-3 * f) << i;
      if (f == 0.0) continue;
      const cd v = l.At(cd(0, 2 * kPi * f));
      // Brent's 1e-10 in frequency times a phase slope up to ~1/zeta per
      // unit ln w near a lightly damped mode.
      EXPECT_LT(std::abs(v.imag()), 1e-6 * std::abs(v)) << i;
      EXPECT_LT(v.real(), 0.0);
    }
  }
}

}  // namespace
}  // namespace lvlin
