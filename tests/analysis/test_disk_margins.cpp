// Disk margins (analysis/disk_margins.h) against the published examples
// (Seiler, Packard and Gahinet 2020; python-control's disk_margins tests,
// docs/references.md), closed forms, test-side brute-force scans written
// from the definitions, and the classical margins the theory bounds them by.
#include "analysis/disk_margins.h"

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <numbers>
#include <limits>
#include <memory>
#include <random>

#include "analysis/eigen_decomposition.h"
#include "analysis/margins.h"
#include "analysis/lti_builders.h"
#include "analysis/pitch_loop_example.h"
#include "analysis/test_math.h"
#include "tests/utilities/input_error.h"

namespace lvlin {
namespace {

using testing::cd;
using testing::Db;
using testing::FromPolynomials;
using testing::Hz;
using testing::Polyval;
using testing::kPi;

// The loop of the tutorial's first example and of python-control's
// test_siso_disk_margin: L = 25 / (s^3 + 10 s^2 + 10 s + 10).
const std::vector<double> kNum{25.0}, kDen{1.0, 10.0, 10.0, 10.0};
DiskMarginOptions WithSkew(double skew) {
  DiskMarginOptions o;
  o.skew = skew;
  return o;
}

cd ThirdOrderL(double w) { return Polyval(kNum, cd(0, w)) / Polyval(kDen, cd(0, w)); }

// max over a dense log grid (2e5 points per decade-span, then a zoom around
// the best point) of f(w): the test's own search, no shared code.
template <class F>
std::pair<double, double> DenseMax(F f, double w_lo, double w_hi) {
  double best_w = w_lo, best = -1;
  const int n = 200000;
  for (int i = 0; i <= n; ++i) {
    const double w = w_lo * std::pow(w_hi / w_lo, static_cast<double>(i) / n);
    const double v = f(w);
    if (v > best) {
      best = v;
      best_w = w;
    }
  }
  double lo = best_w * std::pow(w_hi / w_lo, -2.0 / n), hi = best_w * std::pow(w_hi / w_lo, 2.0 / n);
  for (int zoom = 0; zoom < 6; ++zoom) {
    for (int i = 0; i <= 1000; ++i) {
      const double w = lo * std::pow(hi / lo, i / 1000.0);
      const double v = f(w);
      if (v > best) {
        best = v;
        best_w = w;
      }
    }
    const double span = std::pow(hi / lo, 1.0 / 500.0);
    lo = best_w / span;
    hi = best_w * span;
  }
  return {best_w, best};
}

TEST(DiskMarginFromAlpha, BalancedClosedForms) {
  for (double a : {0.1, 0.46, 1.0, 1.9}) {
    const DiskMargin m = DiskMarginFromAlpha(a, 0.0);
    EXPECT_NEAR(m.gain_margin_lower_db, Db((1 - a / 2) / (1 + a / 2)), 1e-12) << a;
    EXPECT_NEAR(m.gain_margin_upper_db, Db((1 + a / 2) / (1 - a / 2)), 1e-12) << a;
    EXPECT_NEAR(m.gain_margin_upper_db, -m.gain_margin_lower_db, 1e-12) << "balanced: symmetric in dB";
    EXPECT_NEAR(m.phase_margin_deg, 2 * std::atan(a / 2) * 180 / kPi, 1e-12) << a;
  }
  const DiskMargin two = DiskMarginFromAlpha(2.0, 0.0);  // the disk is the half plane Re > 0
  EXPECT_EQ(two.gain_margin_lower_db, -std::numeric_limits<double>::infinity());
  EXPECT_EQ(two.gain_margin_upper_db, std::numeric_limits<double>::infinity());
  EXPECT_NEAR(two.phase_margin_deg, 90.0, 1e-12);
}

TEST(DiskMarginFromAlpha, SkewedDisksMatchTheSensitivityAndComplementaryForms) {
  // sigma = +1: the disk |f - 1| < alpha |f| ... intercepts 1/(1 + a), 1/(1 - a);
  // sigma = -1: intercepts 1 - a, 1 + a (the disk |f - 1| < a).
  const double a = 0.4;
  const DiskMargin s = DiskMarginFromAlpha(a, 1.0), t = DiskMarginFromAlpha(a, -1.0);
  EXPECT_NEAR(s.gain_margin_lower_db, Db(1 / (1 + a)), 1e-12);
  EXPECT_NEAR(s.gain_margin_upper_db, Db(1 / (1 - a)), 1e-12);
  EXPECT_NEAR(t.gain_margin_lower_db, Db(1 - a), 1e-12);
  EXPECT_NEAR(t.gain_margin_upper_db, Db(1 + a), 1e-12);
  // Both: the unit circle meets the disk where |e^{j phi} - 1| = 2 sin(phi/2) = a.
  EXPECT_NEAR(s.phase_margin_deg, 2 * std::asin(a / 2) * 180 / kPi, 1e-12);
  EXPECT_NEAR(t.phase_margin_deg, 2 * std::asin(a / 2) * 180 / kPi, 1e-12);
  // The phase margin of any skew: the largest phi with e^{j phi} inside the disk,
  // i.e. |delta(e^{j phi})| = a for the inverse map delta(f) = (f - 1)/((1 - sigma)/2 + f (1 + sigma)/2).
  for (double sigma : {-0.7, 0.3, 0.9}) {
    const double phi = DiskMarginFromAlpha(a, sigma).phase_margin_deg * kPi / 180;
    const cd f = std::polar(1.0, phi);
    EXPECT_NEAR(std::abs((f - 1.0) / ((1 - sigma) / 2 + f * ((1 + sigma) / 2))), a, 1e-12) << sigma;
  }
  EXPECT_THROW(DiskMarginFromAlpha(0.1, 1.5), std::invalid_argument);
  EXPECT_THROW(DiskMarginFromAlpha(-0.1, 0.0), std::invalid_argument);
}

// python-control control/tests/margin_test.py test_siso_disk_margin and
// test_siso_disk_margin_return_all (the tutorial's first example): DM 0.46,
// DGM 4.05 dB, DPM 25.8 deg, the sensitivity peak at 1.94 rad/s.
TEST(LoopDiskMargin, TutorialThirdOrderLoopMatchesPythonControlAndADenseScan) {
  const LinearModel l = FromPolynomials(kNum, kDen);
  const LoopDiskMargin dm = ComputeLoopDiskMargin(l, 0, 0, +1.0);
  ASSERT_EQ(dm.status, DiskMarginStatus::kComputed);
  const auto [w_ref, peak_ref] =
      DenseMax([](double w) { return std::abs(1.0 / (1.0 + ThirdOrderL(w)) - 0.5); }, 0.01, 1000.0);
  EXPECT_NEAR(dm.margin.peak, peak_ref, 1e-10 * peak_ref);
  EXPECT_NEAR(dm.margin.alpha, 1 / peak_ref, 1e-10);
  EXPECT_NEAR(dm.margin.freq_hz, Hz(w_ref), 1e-5 * Hz(w_ref));
  // The published numbers, to the digits they are given with. The peak
  // frequency, 1.955 rad/s by the dense scan, is 1.94 there: the argmin of
  // python-control's 1001-point grid (1.9498 rad/s), asserted to 0.01.
  EXPECT_NEAR(dm.margin.alpha, 0.46, 0.005);
  EXPECT_NEAR(dm.margin.gain_margin_upper_db, 4.05, 0.01);
  EXPECT_NEAR(dm.margin.gain_margin_lower_db, -4.05, 0.01);
  EXPECT_NEAR(dm.margin.phase_margin_deg, 25.8, 0.05);
  EXPECT_NEAR(2 * kPi * dm.margin.freq_hz, 1.94, 0.02);
  EXPECT_FALSE(dm.peak_at_band_end);
  EXPECT_TRUE(dm.note.empty()) << dm.note;
}

// python-control: "for SISO systems, the S-based (skew = 1) disk margin
// matches the minimum distance from the Nyquist plot to -1".
TEST(LoopDiskMargin, SensitivitySkewIsTheDistanceToMinusOne) {
  const LinearModel l = FromPolynomials(kNum, kDen);
  const LoopDiskMargin dm = ComputeLoopDiskMargin(l, 0, 0, +1.0, WithSkew(1.0));
  const auto [w_ref, inv_dist] = DenseMax([](double w) { return 1.0 / std::abs(1.0 + ThirdOrderL(w)); }, 0.01, 1000.0);
  EXPECT_NEAR(dm.margin.alpha, 1.0 / inv_dist, 1e-10);
  EXPECT_NEAR(dm.margin.freq_hz, Hz(w_ref), 1e-5 * Hz(w_ref));
  // skew = -1: alpha = 1 / max |T|.
  const LoopDiskMargin dt = ComputeLoopDiskMargin(l, 0, 0, +1.0, WithSkew(-1.0));
  const auto [wt, t_peak] = DenseMax(
      [](double w) { return std::abs(ThirdOrderL(w) / (1.0 + ThirdOrderL(w))); }, 0.01, 1000.0);
  EXPECT_NEAR(dt.margin.alpha, 1.0 / t_peak, 1e-10);
}

// First-order loop with an unstable pole, L = k/(s - p), k > p > 0:
// S - 1/2 = (s - p - k)/(2 (s - p + k)) peaks at w = 0, so alpha =
// 2 (k - p)/(k + p) and the disk's lower gain margin is p/k: exactly the
// classical gain-reduction margin L(0) = -k/p, a static phase crossover
// (the disk touches the critical point on the real axis).
TEST(LoopDiskMargin, FirstOrderUnstableLoopClosedForm) {
  const double k = 5.0, p = 2.0;
  const LinearModel l = FromPolynomials({k}, {1.0, -p});
  const LoopDiskMargin dm = ComputeLoopDiskMargin(l, 0, 0, +1.0);
  ASSERT_EQ(dm.status, DiskMarginStatus::kComputed);
  EXPECT_NEAR(dm.margin.alpha, 2 * (k - p) / (k + p), 1e-12);
  EXPECT_EQ(dm.margin.freq_hz, 0.0);
  EXPECT_NEAR(dm.margin.gain_margin_lower_db, Db(p / k), 1e-10);
  EXPECT_NEAR(dm.margin.gain_margin_upper_db, Db(k / p), 1e-10);
  const LoopMargins classical = ComputeLoopMargins(l, 0, 0, +1.0);
  ASSERT_EQ(classical.phase_crossovers.size(), 1u);
  EXPECT_EQ(classical.phase_crossovers[0].freq_hz, 0.0);
  EXPECT_NEAR(dm.margin.gain_margin_lower_db, classical.phase_crossovers[0].gain_margin_db, 1e-10);
}

// The disk margins never exceed the classical ones (a disk margin covers
// simultaneous gain and phase change).
void ExpectWithinClassical(const LinearModel& model, int output, const std::string& what) {
  const LoopDiskMargin dm = ComputeLoopDiskMargin(model, 0, output, +1.0);
  const LoopMargins cm = ComputeLoopMargins(model, 0, output, +1.0);
  ASSERT_EQ(dm.status, DiskMarginStatus::kComputed) << what;
  for (const PhaseCrossover& pc : cm.phase_crossovers) {
    if (pc.gain_margin_db < 0) EXPECT_GE(dm.margin.gain_margin_lower_db, pc.gain_margin_db - 1e-9) << what;
    else EXPECT_LE(dm.margin.gain_margin_upper_db, pc.gain_margin_db + 1e-9) << what;
  }
  for (const GainCrossover& gc : cm.gain_crossovers)
    EXPECT_LE(dm.margin.phase_margin_deg, std::abs(gc.phase_margin_deg) + 1e-9) << what;
}

TEST(LoopDiskMargin, NeverExceedsTheClassicalMargins) {
  ExpectWithinClassical(FromPolynomials(kNum, kDen), 0, "third order");
  ExpectWithinClassical(example::PitchLoopModel(), 4, "pitch loop (unstable airframe)");
  // A lightly damped mode (zeta 0.005 at 20 rad/s) behind a type-1 loop.
  const std::vector<double> num = testing::Polymul({2.0}, {1.0, 0.2, 400.0});
  const std::vector<double> den = testing::Polymul({1.0, 1.0, 0.0}, {1.0, 0.2, 400.0 * 1.1});
  ExpectWithinClassical(FromPolynomials(num, den), 0, "notched mode");
}

// A lightly damped closed-loop resonance: the peak is found inside the
// half-power band of the mode and matches a dense scan of the closed form.
TEST(LoopDiskMargin, FindsTheNarrowPeakOfALightlyDampedMode) {
  // L = 0.5 * 100^2 / (s^2 + 2 0.002 100 s + 100^2): |1 + L| dips near 100 rad/s.
  const double wn = 100.0, z = 0.002;
  const LinearModel l = FromPolynomials({0.5 * wn * wn}, {1.0, 2 * z * wn, wn * wn});
  const auto lf = [&](double w) { return 0.5 * wn * wn / (cd(-w * w + wn * wn, 2 * z * wn * w)); };
  for (double skew : {0.0, 1.0}) {
    const LoopDiskMargin dm = ComputeLoopDiskMargin(l, 0, 0, +1.0, WithSkew(skew));
    const auto [w_ref, peak] =
        DenseMax([&](double w) { return std::abs(1.0 / (1.0 + lf(w)) + 0.5 * (skew - 1)); }, 50.0, 200.0);
    EXPECT_NEAR(dm.margin.peak, peak, 1e-9 * peak) << skew;
    EXPECT_NEAR(2 * kPi * dm.margin.freq_hz, w_ref, 1e-6 * w_ref) << skew;
  }
}

TEST(LoopDiskMargin, UnstableClosedLoopHasNoMargin) {
  const LinearModel l = FromPolynomials({100.0}, {1.0, 10.0, 10.0, 10.0});  // gain beyond the margin
  const LoopDiskMargin dm = ComputeLoopDiskMargin(l, 0, 0, +1.0);
  EXPECT_EQ(dm.status, DiskMarginStatus::kClosedLoopUnstable);
  EXPECT_EQ(dm.margin.alpha, 0.0);
  EXPECT_EQ(dm.closed_loop_unstable_poles, 2);
  EXPECT_EQ(dm.note, "The closed loop has 2 unstable pole(s): no disk margin.");
  EXPECT_EQ(ToString(dm.status), "closed loop unstable");
}

// The margins' classified closed-loop poles (LoopMargins::
// closed_loop_classification) and the open loop's decomposition give the
// disk margin computed without them; poles of another loop are refused.
TEST(LoopDiskMargin, TheMarginsClosedLoopPolesServeTheSameLoop) {
  const LinearModel g = example::PitchLoopModel();
  const int in = 0, out = 4;
  MarginOptions search;
  search.open_loop_eigen = std::make_shared<const EigenDecomposition>(ComputeEigenDecomposition(g.A));
  const LoopMargins margins = ComputeLoopMargins(g, in, out, +1.0, search);
  ASSERT_TRUE(margins.closed_loop_classification);
  DiskMarginOptions shared;
  shared.search = search;
  shared.closed_loop = margins.closed_loop_classification;
  const LoopDiskMargin a = ComputeLoopDiskMargin(g, in, out, +1.0, shared);
  const LoopDiskMargin b = ComputeLoopDiskMargin(g, in, out, +1.0);
  EXPECT_EQ(a.status, DiskMarginStatus::kComputed);
  EXPECT_NEAR(a.margin.alpha, b.margin.alpha, 1e-12 * b.margin.alpha);
  EXPECT_NEAR(a.margin.freq_hz, b.margin.freq_hz, 1e-9 * b.margin.freq_hz);
  EXPECT_EQ(a.closed_loop_unstable_poles, b.closed_loop_unstable_poles);
  // The closed loop of the opposite sign has other poles: on a loop of
  // relative degree 2 (c b = 0, c A b != 0) trace(A_cl^2) tells them apart.
  const double wn = 100.0, z = 0.002;
  const LinearModel mode = FromPolynomials({0.5 * wn * wn}, {1.0, 2 * z * wn, wn * wn});
  DiskMarginOptions other;
  other.closed_loop = ComputeLoopMargins(mode, 0, 0, +1.0).closed_loop_classification;
  EXPECT_NO_THROW(ComputeLoopDiskMargin(mode, 0, 0, +1.0, other));
  EXPECT_EQ(testing::InvalidArgumentOf([&] { ComputeLoopDiskMargin(mode, 0, 0, -1.0, other); }),
            "ComputeLoopDiskMargin: the closed-loop poles given are not those of the loop's A_cl");
}

TEST(LoopDiskMargin, SignMinusOneIsTheLoopOfTheNegatedModel) {
  LinearModel g = FromPolynomials(kNum, kDen);
  g.C = -g.C;
  const LoopDiskMargin a = ComputeLoopDiskMargin(g, 0, 0, -1.0);
  const LoopDiskMargin b = ComputeLoopDiskMargin(FromPolynomials(kNum, kDen), 0, 0, +1.0);
  EXPECT_NEAR(a.margin.alpha, b.margin.alpha, 1e-12);
}

TEST(DiskMarginOptions, ValidateNamesTheField) {
  EXPECT_EQ(DiskMarginOptions{}.Validate(), "");
  EXPECT_EQ(WithSkew(std::nan("")).Validate(), "skew must be finite, got nan");
  EXPECT_EQ(WithSkew(1.5).Validate(), "skew must be in [-1, 1], got 1.5");
  DiskMarginOptions o;
  o.refine_fraction = 0.0;
  EXPECT_EQ(o.Validate(), "refine_fraction must be in (0, 1], got 0");
  o = {};
  o.rel_tol_freq = -1;
  EXPECT_EQ(o.Validate(), "rel_tol_freq must be in (0, 0.1], got -1");
  o = {};
  o.dscaling_max_restarts = 0;
  EXPECT_EQ(o.Validate(), "dscaling_max_restarts must be >= 1, got 0");
  EXPECT_EQ(testing::InvalidArgumentOf(
                [] { ComputeLoopDiskMargin(FromPolynomials(kNum, kDen), 0, 0, 1.0, WithSkew(2.0)); }),
            "ComputeLoopDiskMargin: skew must be in [-1, 1], got 2");
}

// ---- mu upper bound -------------------------------------------------------

Eigen::MatrixXcd RandomComplex(int k, unsigned seed) {
  std::mt19937 gen(seed);
  std::normal_distribution<double> n;
  Eigen::MatrixXcd m(k, k);
  for (int i = 0; i < k; ++i)
    for (int j = 0; j < k; ++j) m(i, j) = cd(n(gen), n(gen));
  return m;
}

// mu of a 2 x 2 M for diagonal complex perturbations, from its lower-bound
// characterisation (Doyle 1982): mu(M) = max over diagonal unitary Q of the
// spectral radius rho(M Q), Q = diag(1, e^{j theta}); a scan of theta with
// zooming, no D-scaling involved.
double ExactMu2(const Eigen::Matrix2cd& m) {
  auto rho = [&](double th) {
    Eigen::Matrix2cd q = Eigen::Matrix2cd::Zero();
    q(0, 0) = 1.0;
    q(1, 1) = std::polar(1.0, th);
    return Eigen::ComplexEigenSolver<Eigen::Matrix2cd>(m * q).eigenvalues().cwiseAbs().maxCoeff();
  };
  double best = -1, bt = 0, lo = 0, hi = 2 * kPi;
  for (int zoom = 0; zoom < 10; ++zoom) {
    for (int i = 0; i <= 2000; ++i) {
      const double th = lo + (hi - lo) * i / 2000.0, v = rho(th);
      if (v > best) {
        best = v;
        bt = th;
      }
    }
    const double half = (hi - lo) / 200.0;
    lo = bt - half;
    hi = bt + half;
  }
  return best;
}

TEST(DiagonalMuUpperBound, EqualsMuForTwoLoops) {
  for (unsigned seed : {1u, 2u, 3u, 4u}) {
    const Eigen::MatrixXcd m = RandomComplex(2, seed);
    const MuBound b = DiagonalMuUpperBound(m);
    const double mu = ExactMu2(m);
    EXPECT_NEAR(b.upper, mu, 1e-6 * mu) << seed;
    EXPECT_GE(b.upper, b.lower);
  }
}

TEST(DiagonalMuUpperBound, RankOneAndDiagonalAreExact) {
  // mu(u v^H) = sum |u_i v_i|, attained by the D-scaling as well.
  for (int k : {3, 5}) {
    const Eigen::MatrixXcd u = RandomComplex(k, 10 + k).col(0), v = RandomComplex(k, 20 + k).col(0);
    const Eigen::MatrixXcd m = u * v.adjoint();
    double mu = 0.0;
    for (int i = 0; i < k; ++i) mu += std::abs(u(i)) * std::abs(v(i));
    EXPECT_NEAR(DiagonalMuUpperBound(m).upper, mu, 1e-8 * mu) << k;
  }
  Eigen::MatrixXcd d = Eigen::MatrixXcd::Zero(3, 3);
  d.diagonal() << cd(0.5, 0.1), cd(-2.0, 0.0), cd(0.0, 1.0);
  EXPECT_NEAR(DiagonalMuUpperBound(d).upper, 2.0, 1e-12);
  // Upper triangular: reducible, mu = max |m_ii| reached as D -> 0 / infinity.
  Eigen::MatrixXcd t = d;
  t(0, 1) = 3.0;
  t(0, 2) = cd(1.0, 1.0);
  t(1, 2) = -4.0;
  EXPECT_NEAR(DiagonalMuUpperBound(t).upper, 2.0, 1e-9);
}

TEST(DiagonalMuUpperBound, ThreeLoopsMatchADenseScanOfTheScaling) {
  for (unsigned seed : {7u, 8u}) {
    const Eigen::MatrixXcd m = RandomComplex(3, seed);
    // Test-side minimisation of sigma_max(D M D^-1) over a zooming grid in ln d2, ln d3.
    auto s = [&](double x2, double x3) {
      const Eigen::Vector3d x(0, x2, x3);
      Eigen::MatrixXcd n = m;
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) n(i, j) *= std::exp(x(i) - x(j));
      return Eigen::JacobiSVD<Eigen::MatrixXcd>(n).singularValues()(0);
    };
    double best = s(0, 0), b2 = 0, b3 = 0, half = 6.0;
    for (int zoom = 0; zoom < 14; ++zoom) {
      const double c2 = b2, c3 = b3;
      for (int i = -50; i <= 50; ++i)
        for (int j = -50; j <= 50; ++j) {
          const double x2 = c2 + half * i / 50.0, x3 = c3 + half * j / 50.0, v = s(x2, x3);
          if (v < best) {
            best = v;
            b2 = x2;
            b3 = x3;
          }
        }
      half /= 5.0;
    }
    const MuBound b = DiagonalMuUpperBound(m);
    EXPECT_NEAR(b.upper, best, 1e-8 * best) << seed;
    EXPECT_LE(b.upper, Eigen::JacobiSVD<Eigen::MatrixXcd>(m).singularValues()(0) + 1e-12);
    EXPECT_GE(b.upper, b.lower);
    // Scaling invariance: mu(D0 M D0^-1) = mu(M).
    Eigen::MatrixXcd scaled = m;
    const Eigen::Vector3d d0(1.0, 30.0, 0.01);
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) scaled(i, j) *= d0(i) / d0(j);
    EXPECT_NEAR(DiagonalMuUpperBound(scaled).upper, b.upper, 1e-8 * b.upper) << seed;
  }
}

// ---- multi-loop -------------------------------------------------------------

// The spinning satellite of python-control's test_mimo_disk_margin (also
// MathWorks' diskmargin documentation): P = ss([0 10; -10 0], I,
// [1 10; -10 1], 0), K = [1 -2; 0 1], L = P K at the plant output.
// python-control: DM 0.3754, DGM 3.3 dB, DPM 21.26 deg, the peak at the
// lowest frequency of its grid (0.1 rad/s): the mu peak is at w = 0.
LinearModel SpinningSatellite() {
  LinearModel l;
  l.A = (Eigen::Matrix2d() << 0, 10, -10, 0).finished();
  const Eigen::Matrix2d k = (Eigen::Matrix2d() << 1, -2, 0, 1).finished();
  l.B = k;  // B K with B = I
  l.C = (Eigen::Matrix2d() << 1, 10, -10, 1).finished();
  l.D = Eigen::Matrix2d::Zero();
  return testing::Named(l);
}

TEST(MultiLoopDiskMargin, SpinningSatelliteMatchesPythonControl) {
  const LinearModel l = SpinningSatellite();
  const MultiLoopDiskMargin dm = ComputeMultiLoopDiskMargin(l, {0, 1}, {0, 1}, +1.0);
  ASSERT_EQ(dm.status, DiskMarginStatus::kComputed);
  EXPECT_TRUE(dm.bound_is_exact);
  EXPECT_EQ(dm.simultaneous.freq_hz, 0.0);
  // At w = 0: M = (I + L(0))^-1 - I/2, L(0) = C (-A)^-1 K.
  const Eigen::Matrix2cd l0 = (l.C * (-l.A).inverse() * l.B).cast<cd>();
  const Eigen::Matrix2cd m0 = (Eigen::Matrix2cd::Identity() + l0).inverse() - 0.5 * Eigen::Matrix2cd::Identity();
  const double mu0 = ExactMu2(m0);
  EXPECT_NEAR(dm.simultaneous.alpha, 1.0 / mu0, 1e-6);
  // python-control's 0.3754 is SLICOT AB13MD's bound at 0.1 rad/s, where mu
  // itself gives 0.3770 (0.3762 at w = 0): its bound is 0.4 % conservative.
  // Its test asserts 0.1; these agree to 0.001.
  EXPECT_NEAR(dm.simultaneous.alpha, 0.3754, 1e-3);
  EXPECT_NEAR(dm.simultaneous.gain_margin_upper_db, 3.3, 0.05);
  EXPECT_NEAR(dm.simultaneous.phase_margin_deg, 21.26, 0.1);
  // Loop at a time: each loop's own sensitivity with the other closed, never
  // below the simultaneous margin; the same as the SISO margin of the loop
  // of CloseLoops(other).
  ASSERT_EQ(dm.loop_at_a_time.size(), 2u);
  for (int i = 0; i < 2; ++i) {
    EXPECT_GE(dm.loop_at_a_time[i].alpha, dm.simultaneous.alpha - 1e-12) << i;
    const LinearModel others = CloseLoops(l, {1 - i}, {1 - i}, +1.0);
    const LoopDiskMargin siso = ComputeLoopDiskMargin(others, i, i, +1.0);
    EXPECT_NEAR(dm.loop_at_a_time[i].alpha, siso.margin.alpha, 1e-6 * siso.margin.alpha) << i;
    // Each loop alone tolerates any gain (alpha = 2, the half plane): |S_ii - 1/2|
    // tends to its sup 1/2 at high frequency (loop 1) or is 1/2 at every
    // frequency (loop 2), so where it "binds" is not defined.
    EXPECT_NEAR(dm.loop_at_a_time[i].alpha, 2.0, 1e-6) << i;
    EXPECT_GT(dm.loop_at_a_time[i].gain_margin_upper_db, 60.0) << i;
  }
}

TEST(MultiLoopDiskMargin, DecoupledLoopsGiveTheWorstSingleLoop) {
  // Two independent loops: mu of a diagonal M is its largest entry.
  LinearModel a = FromPolynomials(kNum, kDen), b = FromPolynomials({4.0}, {1.0, 3.0, 2.0});
  LinearModel l;
  l.A = Eigen::MatrixXd::Zero(5, 5);
  l.A.topLeftCorner(3, 3) = a.A;
  l.A.bottomRightCorner(2, 2) = b.A;
  l.B = Eigen::MatrixXd::Zero(5, 2);
  l.B.block(0, 0, 3, 1) = a.B;
  l.B.block(3, 1, 2, 1) = b.B;
  l.C = Eigen::MatrixXd::Zero(2, 5);
  l.C.block(0, 0, 1, 3) = a.C;
  l.C.block(1, 3, 1, 2) = b.C;
  l.D = Eigen::MatrixXd::Zero(2, 2);
  l = testing::Named(l);
  const MultiLoopDiskMargin dm = ComputeMultiLoopDiskMargin(l, {0, 1}, {0, 1}, +1.0);
  const double a_alpha = ComputeLoopDiskMargin(a, 0, 0).margin.alpha;
  const double b_alpha = ComputeLoopDiskMargin(b, 0, 0).margin.alpha;
  EXPECT_NEAR(dm.simultaneous.alpha, std::min(a_alpha, b_alpha), 1e-9);
  EXPECT_NEAR(dm.loop_at_a_time[0].alpha, a_alpha, 1e-9);
  EXPECT_NEAR(dm.loop_at_a_time[1].alpha, b_alpha, 1e-9);
}

TEST(MultiLoopDiskMargin, RefusesBadLists) {
  const LinearModel l = SpinningSatellite();
  EXPECT_THROW(ComputeMultiLoopDiskMargin(l, {0, 1}, {0}, 1.0), std::invalid_argument);
  EXPECT_THROW(ComputeMultiLoopDiskMargin(l, {0, 0}, {0, 1}, 1.0), std::invalid_argument);
  EXPECT_THROW(ComputeMultiLoopDiskMargin(l, {}, {}, 1.0), std::invalid_argument);
  EXPECT_THROW(ComputeMultiLoopDiskMargin(l, {0, 2}, {0, 1}, 1.0), std::out_of_range);
}

}  // namespace
}  // namespace lvlin
