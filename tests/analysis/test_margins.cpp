#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <numbers>

#include "analysis/frequency_response.h"
#include "tests/analysis/lti_builders.h"
#include "analysis/margins.h"
#include "analysis/polynomial_crossings.h"
#include "analysis/test_math.h"
#include "lib/errors.h"

namespace lvlin {
namespace {

using testing::cd;
using testing::kPi;
constexpr double kRelFreq = 1e-9;  // Brent refines to 1e-10; the reference to ~1e-15

using testing::Bisect;
using testing::Db;
using testing::Hz;

void ExpectCrossingsMatchPolynomials(const LoopMargins& m, const std::vector<double>& num,
                                     const std::vector<double>& den) {
  const testing::ReferenceCrossings ref = testing::PolynomialCrossings(num, den);
  ASSERT_EQ(m.gain_crossovers.size(), ref.gain_w.size()) << m.note;
  for (size_t i = 0; i < ref.gain_w.size(); ++i) {
    const double w = ref.gain_w[i];
    EXPECT_NEAR(m.gain_crossovers[i].freq_hz, Hz(w), kRelFreq * Hz(w));
    // Margins at lvlin's crossing frequency (near a lightly damped mode the
    // phase moves ~1/zeta rad per unit of ln w, so a 1e-10 frequency error is
    // worth 1e-7 deg there).
    const double wm = 2 * kPi * m.gain_crossovers[i].freq_hz;
    const cd l = testing::RationalAt(num, den, wm);
    double pm = std::remainder(180 + std::arg(l) * 180 / kPi, 360.0);
    if (pm <= -180) pm += 360;
    EXPECT_NEAR(m.gain_crossovers[i].phase_margin_deg, pm, 1e-7);
    const double pm360 = pm < 0 ? pm + 360 : pm;
    EXPECT_NEAR(m.gain_crossovers[i].delay_margin_s, pm360 * kPi / 180 / wm, 1e-8 / wm);
  }
  std::vector<PhaseCrossover> finite;
  for (const PhaseCrossover& p : m.phase_crossovers) {
    if (p.freq_hz > 0) finite.push_back(p);
  }
  ASSERT_EQ(finite.size(), ref.phase_w.size()) << m.note;
  for (size_t i = 0; i < ref.phase_w.size(); ++i) {
    const double w = ref.phase_w[i];
    EXPECT_NEAR(finite[i].freq_hz, Hz(w), kRelFreq * Hz(w));
    EXPECT_NEAR(finite[i].gain_margin_db,
                -Db(std::abs(testing::RationalAt(num, den, 2 * kPi * finite[i].freq_hz))), 1e-7);
  }
}

// K / (s (s+1) (s+2)): phase -180 at w = sqrt(2) where |L| = K/6, so
// GM = 20 log10(6/K); stable for K < 6.
TEST(Margins, TypeOneThirdOrderLoop) {
  for (double k : {1.0, 2.0, 5.0, 9.0}) {
    const std::vector<double> num = {k}, den = {1, 3, 2, 0};
    const LoopMargins m = ComputeLoopMargins(testing::FromPolynomials(num, den), 0, 0);
    ASSERT_EQ(m.phase_crossovers.size(), 1u) << m.note;
    EXPECT_NEAR(m.phase_crossovers[0].freq_hz, Hz(std::sqrt(2.0)), 1e-10 * Hz(std::sqrt(2.0)));
    EXPECT_NEAR(m.phase_crossovers[0].gain_margin_db, Db(6.0 / k), 1e-9);
    // |L| = 1: W^3 + 5 W^2 + 4 W - K^2 = 0 in W = w^2.
    const double wc = std::sqrt(Bisect([&](double w2) { return w2 * w2 * w2 + 5 * w2 * w2 + 4 * w2 - k * k; }, 0, 100));
    ASSERT_EQ(m.gain_crossovers.size(), 1u);
    EXPECT_NEAR(m.gain_crossovers[0].freq_hz, Hz(wc), 1e-10 * Hz(wc));
    const double pm = 90 - (std::atan(wc) + std::atan(wc / 2)) * 180 / kPi;
    EXPECT_NEAR(m.gain_crossovers[0].phase_margin_deg, pm, 1e-8);
    EXPECT_EQ(m.closed_loop_stable, k < 6) << k;
    EXPECT_EQ(m.open_loop_unstable_poles, 0);
    EXPECT_EQ(m.open_loop_imaginary_axis_poles, 1);
    EXPECT_EQ(m.closed_loop_unstable_poles, k < 6 ? 0 : 2);
    EXPECT_TRUE(m.nyquist_consistent) << m.note;
    EXPECT_EQ(m.nyquist_encirclements, k < 6 ? 0 : 2);
    if (k > 6) {
      EXPECT_LT(m.gain_crossovers[0].phase_margin_deg, 0.0);
    }
    ExpectCrossingsMatchPolynomials(m, num, den);
  }
}

// K / s: |L| = 1 at w = K with phase -90 deg: PM 90 deg, delay margin
// (pi/2)/K; the phase never reaches -180: infinite gain margin.
TEST(Margins, PureIntegrator) {
  const double k = 3.0;
  const LoopMargins m = ComputeLoopMargins(testing::FromPolynomials({k}, {1, 0}), 0, 0);
  ASSERT_EQ(m.gain_crossovers.size(), 1u);
  EXPECT_NEAR(m.gain_crossovers[0].freq_hz, Hz(k), 1e-10 * Hz(k));
  EXPECT_NEAR(m.gain_crossovers[0].phase_margin_deg, 90.0, 1e-9);
  EXPECT_NEAR(m.gain_crossovers[0].delay_margin_s, kPi / 2 / k, 1e-12);
  EXPECT_TRUE(m.phase_crossovers.empty());
  EXPECT_NE(m.note.find("No phase crossover"), std::string::npos) << m.note;
  EXPECT_NE(m.note.find("gain margin is infinite"), std::string::npos) << m.note;
  EXPECT_TRUE(m.closed_loop_stable);
  EXPECT_TRUE(m.nyquist_consistent) << m.note;
  const BodeCurve b = ComputeBode(testing::FromPolynomials({k}, {1, 0}), 0, 0, {0.01, 1.0, 100.0});
  for (size_t i = 0; i < 3; ++i) {
    EXPECT_NEAR(b.mag_db[i], Db(k / (2 * kPi * b.freq_hz[i])), 1e-12);
    EXPECT_NEAR(b.phase_deg[i], -90.0, 1e-12);
  }
}

// The allmargin example of reference/docs/references.md section 5.
TEST(Margins, AllmarginExample) {
  const std::vector<double> num = {25}, den = {1, 10, 10, 10};
  const LoopMargins m = ComputeLoopMargins(testing::FromPolynomials(num, den), 0, 0);
  ASSERT_EQ(m.phase_crossovers.size(), 1u) << m.note;
  // At w^2 = 10 the denominator is 10 - 10 w^2 = -90: GM factor 90/25 = 3.6.
  EXPECT_NEAR(m.phase_crossovers[0].freq_hz, Hz(std::sqrt(10.0)), 1e-10 * Hz(std::sqrt(10.0)));
  EXPECT_NEAR(m.phase_crossovers[0].gain_margin_db, Db(3.6), 1e-9);
  EXPECT_NEAR(m.phase_crossovers[0].gain_margin_db, 11.13, 0.005);
  ASSERT_EQ(m.gain_crossovers.size(), 1u);
  EXPECT_NEAR(2 * kPi * m.gain_crossovers[0].freq_hz, 1.7844, 5e-5);
  EXPECT_NEAR(m.gain_crossovers[0].phase_margin_deg, 29.11, 0.005);
  EXPECT_NEAR(m.gain_crossovers[0].delay_margin_s, 0.2847, 5e-5);
  EXPECT_TRUE(m.closed_loop_stable);
  EXPECT_TRUE(m.nyquist_consistent) << m.note;
  ExpectCrossingsMatchPolynomials(m, num, den);
}

// 1 / (s+1)^3: phase -180 at w = sqrt(3) where |L| = 1/8; |L| < 1 for all
// w > 0, so no gain crossover (infinite phase margin).
TEST(Margins, TripleLag) {
  const LoopMargins m = ComputeLoopMargins(testing::FromPolynomials({1}, {1, 3, 3, 1}), 0, 0);
  ASSERT_EQ(m.phase_crossovers.size(), 1u);
  EXPECT_NEAR(m.phase_crossovers[0].freq_hz, Hz(std::sqrt(3.0)), 1e-10 * Hz(std::sqrt(3.0)));
  EXPECT_NEAR(m.phase_crossovers[0].gain_margin_db, Db(8.0), 1e-9);
  EXPECT_TRUE(m.gain_crossovers.empty());
  EXPECT_NE(m.note.find("No gain crossover: |L| stays below 1"), std::string::npos) << m.note;
  EXPECT_TRUE(m.closed_loop_stable);
}

// Rigid launcher pitch loop, G7 Table 1 at max q (docs/references.md §1,
// docs/references.md §6 "Simple autopilot conditions"): airframe theta/delta =
// mu_c / (s^2 - mu_alpha), actuator delta/delta_c = K_c / (s + K_c), PD
// attitude/rate feedback delta_c = -K_A (theta + K_R q) through a first-order
// rate-gyro/derivative roll-off 1/(1 + tau s).
//   L(s) = K_A K_c mu_c (1 + K_R s) / ((1 + tau s)(s + K_c)(s^2 - mu_alpha))
// Open loop unstable (pole at +sqrt(mu_alpha)).
//   w = 0: L(0) = -K_A mu_c / mu_alpha < -1, a static phase crossover with the
//          NEGATIVE gain margin -20 log10(K_A mu_c / mu_alpha) (gain reduction
//          below mu_alpha / (K_A mu_c) diverges: G7's static condition).
//   w_p:   the phase is -180 + atan(K_R w) - atan(w/K_c) - atan(tau w); it is
//          -180 again where tan(atan a - atan b) = tan(atan c), i.e.
//          w_p^2 = K_c (K_R - 1/K_c - tau) / (K_R tau), with the positive
//          high-frequency gain margin -20 log10 |L(j w_p)|.
// The state space is built block by block (states theta, q, delta, filter), not
// from the polynomial.
LinearModel LauncherPitchLoop(double mu_alpha, double mu_c, double k_a, double k_r, double k_c,
                              double tau) {
  const bool filter = tau > 0;
  const int n = filter ? 4 : 3;
  LinearModel m;
  m.A = Eigen::MatrixXd::Zero(n, n);
  m.A(0, 1) = 1;         // theta' = q
  m.A(1, 0) = mu_alpha;  // q' = mu_alpha theta + mu_c delta
  m.A(1, 2) = mu_c;
  m.A(2, 2) = -k_c;      // delta' = K_c (delta_c - delta)
  m.B = Eigen::MatrixXd::Zero(n, 1);
  m.B(2, 0) = k_c;
  m.C = Eigen::MatrixXd::Zero(1, n);
  m.D = Eigen::MatrixXd::Zero(1, 1);
  if (filter) {  // x_f' = (K_A (theta + K_R q) - x_f) / tau, y = x_f
    m.A(3, 0) = k_a / tau;
    m.A(3, 1) = k_a * k_r / tau;
    m.A(3, 3) = -1 / tau;
    m.C(0, 3) = 1;
  } else {
    m.C(0, 0) = k_a;
    m.C(0, 1) = k_a * k_r;
  }
  m.state_names = {"body.pitch", "body.rate.q", "nozzle.pitch", "gnc.rate_filter"};
  m.state_names.resize(n);
  m.input_names = {"nozzle.cmd"};
  m.output_names = {"gnc.nozzle_cmd"};
  return testing::Named(m);
}

TEST(Margins, RigidLauncherPitchLoopHasNegativeStaticAndPositiveHighFrequencyMargins) {
  const double mu_alpha = 3.75, mu_c = 4.54, k_a = 2.0, k_r = 0.4, tau = 0.05;
  for (double k_c : {15.0, 30.0}) {
    const LoopMargins m =
        ComputeLoopMargins(LauncherPitchLoop(mu_alpha, mu_c, k_a, k_r, k_c, tau), 0, 0);
    auto mag = [&](double w) {
      return k_a * k_c * mu_c * std::hypot(1.0, k_r * w) /
             (std::hypot(1.0, tau * w) * std::hypot(w, k_c) * (w * w + mu_alpha));
    };
    ASSERT_EQ(m.phase_crossovers.size(), 2u) << m.note;
    EXPECT_EQ(m.phase_crossovers[0].freq_hz, 0.0);
    EXPECT_NEAR(m.phase_crossovers[0].gain_margin_db, -Db(k_a * mu_c / mu_alpha), 1e-10);
    EXPECT_NEAR(m.phase_crossovers[0].gain_margin_db, -7.681, 1e-3);
    const double wp = std::sqrt(k_c * (k_r - 1 / k_c - tau) / (k_r * tau));
    EXPECT_NEAR(m.phase_crossovers[1].freq_hz, Hz(wp), 1e-10 * Hz(wp));
    EXPECT_NEAR(m.phase_crossovers[1].gain_margin_db, -Db(mag(wp)), 1e-9);
    EXPECT_GT(m.phase_crossovers[1].gain_margin_db, 0.0);
    // One gain crossover, |L| = 1 solved on the closed-form magnitude.
    ASSERT_EQ(m.gain_crossovers.size(), 1u) << m.note;
    const double wc = Bisect([&](double w) { return std::log(mag(w)); }, 1.0, wp);
    EXPECT_NEAR(m.gain_crossovers[0].freq_hz, Hz(wc), 1e-10 * Hz(wc));
    const double pm = (std::atan(k_r * wc) - std::atan(wc / k_c) - std::atan(tau * wc)) * 180 / kPi;
    EXPECT_NEAR(m.gain_crossovers[0].phase_margin_deg, pm, 1e-8);
    EXPECT_NEAR(m.gain_crossovers[0].delay_margin_s, pm * kPi / 180 / wc, 1e-10);
    // Open loop unstable, closed loop stable, Nyquist: one counter-clockwise
    // encirclement of -1 (N = Z - P = -1).
    EXPECT_EQ(m.open_loop_unstable_poles, 1);
    EXPECT_EQ(m.closed_loop_unstable_poles, 0);
    EXPECT_TRUE(m.closed_loop_stable);
    EXPECT_EQ(m.nyquist_encirclements, -1);
    EXPECT_TRUE(m.nyquist_consistent) << m.note;
    EXPECT_NE(m.note.find("1 unstable pole"), std::string::npos) << m.note;
    EXPECT_EQ(m.input, "nozzle.cmd");
    EXPECT_EQ(m.output, "gnc.nozzle_cmd");
  }
}

// A launcher's frozen model keeps slow trajectory states: lateral drift
// z' = g theta (an integrator the attitude loop does not govern) and the
// altitude pair h'' = (2 g / R) h of the gravity gradient, poles at 0 and
// +-sqrt(2 g / R) = +-1.755e-3 rad/s. Taken as they are, they make the
// closed loop "unstable"; with the slow-pole limit (1 mHz) they are set
// apart, the verdict and the Nyquist count are those of the attitude loop,
// and the margins do not move.
TEST(Margins, SlowTrajectoryPolesAreSetApartFromTheVerdict) {
  const double mu_alpha = 3.75, mu_c = 4.54, k_a = 2.0, k_r = 0.4, tau = 0.05, k_c = 30.0;
  const LinearModel base = LauncherPitchLoop(mu_alpha, mu_c, k_a, k_r, k_c, tau);
  const double g = 9.81, r_earth = 6.371e6, w_h = std::sqrt(2 * g / r_earth);
  LinearModel m = base;
  const int n = 7;
  m.A = Eigen::MatrixXd::Zero(n, n);
  m.A.topLeftCorner(4, 4) = base.A;
  m.A(4, 0) = g;          // drift velocity from the attitude
  m.A(5, 6) = 1;          // h' = v
  m.A(6, 5) = w_h * w_h;  // v' = (2 g / R) h
  m.B = Eigen::MatrixXd::Zero(n, 1);
  m.B.topRows(4) = base.B;
  m.C = Eigen::MatrixXd::Zero(1, n);
  m.C.leftCols(4) = base.C;
  m.state_names = {"body.pitch", "body.rate.q", "nozzle.pitch", "gnc.rate_filter",
                   "body.vel.z", "body.pos.x", "body.vel.x"};
  m = testing::Named(m);

  const LoopMargins ref = ComputeLoopMargins(base, 0, 0);
  const LoopMargins raw = ComputeLoopMargins(m, 0, 0);
  EXPECT_FALSE(raw.closed_loop_stable);
  EXPECT_EQ(raw.closed_loop_unstable_poles, 1);  // the altitude pole
  EXPECT_EQ(raw.open_loop_slow_poles, 0);

  MarginOptions opt;
  opt.slow_pole_limit_rad_s = 2 * kPi * 1e-3;
  const LoopMargins set_apart = ComputeLoopMargins(m, 0, 0, +1.0, opt);
  EXPECT_TRUE(set_apart.closed_loop_stable) << set_apart.note;
  EXPECT_EQ(set_apart.open_loop_slow_poles, 3);
  EXPECT_EQ(set_apart.closed_loop_slow_poles, 3);
  EXPECT_EQ(set_apart.open_loop_unstable_poles, 1);  // the aerodynamic divergence only
  EXPECT_EQ(set_apart.closed_loop_unstable_poles, 0);
  EXPECT_EQ(set_apart.nyquist_encirclements, -1);
  EXPECT_TRUE(set_apart.nyquist_consistent) << set_apart.note;
  EXPECT_NE(set_apart.note.find("3 closed-loop and 3 open-loop pole(s) slower than 0.001 Hz"),
            std::string::npos)
      << set_apart.note;
  // The crossings are those of the attitude loop (the drift integrator,
  // unobservable here, only hides the static crossover at 0 Hz, as in the
  // raw model) and do not depend on the limit.
  ASSERT_EQ(set_apart.gain_crossovers.size(), 1u);
  EXPECT_NEAR(set_apart.gain_crossovers[0].phase_margin_deg, ref.gain_crossovers[0].phase_margin_deg,
              1e-8);
  ASSERT_EQ(set_apart.phase_crossovers.size(), raw.phase_crossovers.size());
  ASSERT_FALSE(set_apart.phase_crossovers.empty());
  EXPECT_NEAR(set_apart.phase_crossovers.back().gain_margin_db,
              ref.phase_crossovers.back().gain_margin_db, 1e-8);
  for (const PhaseCrossover& p : set_apart.phase_crossovers) EXPECT_GT(p.freq_hz, 0.0);
  EXPECT_NE(set_apart.note.find("No static (f = 0) margin: L(0) lies inside the slow-pole cluster."),
            std::string::npos)
      << set_apart.note;

  // Without the drift integrator L(0) is finite: the raw model reports the
  // static (f = 0) margin of the aerodynamically unstable attitude loop, the
  // model with the slow altitude pair set apart does not (L(0) lies inside
  // the slow cluster), and every other crossing is the same.
  LinearModel alt = base;
  alt.A = Eigen::MatrixXd::Zero(6, 6);
  alt.A.topLeftCorner(4, 4) = base.A;
  alt.A(4, 5) = 1;
  alt.A(5, 4) = w_h * w_h;
  alt.B = Eigen::MatrixXd::Zero(6, 1);
  alt.B.topRows(4) = base.B;
  alt.C = Eigen::MatrixXd::Zero(1, 6);
  alt.C.leftCols(4) = base.C;
  alt.state_names = {"body.pitch", "body.rate.q", "nozzle.pitch", "gnc.rate_filter", "body.pos.x", "body.vel.x"};
  alt = testing::Named(alt);
  const LoopMargins alt_raw = ComputeLoopMargins(alt, 0, 0);
  const LoopMargins alt_apart = ComputeLoopMargins(alt, 0, 0, +1.0, opt);
  ASSERT_FALSE(ref.phase_crossovers.empty());
  ASSERT_EQ(ref.phase_crossovers.front().freq_hz, 0.0);
  ASSERT_EQ(alt_raw.phase_crossovers.size(), ref.phase_crossovers.size());
  EXPECT_EQ(alt_raw.phase_crossovers.front().freq_hz, 0.0);
  EXPECT_NEAR(alt_raw.phase_crossovers.front().gain_margin_db, ref.phase_crossovers.front().gain_margin_db, 1e-8);
  ASSERT_EQ(alt_apart.phase_crossovers.size(), ref.phase_crossovers.size() - 1);
  for (std::size_t i = 0; i < alt_apart.phase_crossovers.size(); ++i)
    EXPECT_NEAR(alt_apart.phase_crossovers[i].gain_margin_db, ref.phase_crossovers[i + 1].gain_margin_db, 1e-8);
  EXPECT_EQ(alt_apart.open_loop_slow_poles, 2);
}

// Without the roll-off (pure PD, first-order actuator) the phase is
// -180 + atan(K_R w) - atan(w/K_c) > -180 for all w > 0 when K_R K_c > 1:
// Routh on s^3 + K_c s^2 + (k K_A K_c mu_c K_R - mu_alpha) s + K_c (k K_A mu_c
// - mu_alpha) gives stability for every gain factor k > mu_alpha/(K_A mu_c):
// the static margin is the only one, the upper gain margin is infinite.
TEST(Margins, RigidLauncherWithPurePdHasOnlyTheStaticMargin) {
  const double mu_alpha = 3.75, mu_c = 4.54, k_a = 2.0, k_r = 0.4, k_c = 15.0;
  const LoopMargins m = ComputeLoopMargins(LauncherPitchLoop(mu_alpha, mu_c, k_a, k_r, k_c, 0), 0, 0);
  ASSERT_EQ(m.phase_crossovers.size(), 1u) << m.note;
  EXPECT_EQ(m.phase_crossovers[0].freq_hz, 0.0);
  EXPECT_NEAR(m.phase_crossovers[0].gain_margin_db, -Db(k_a * mu_c / mu_alpha), 1e-10);
  EXPECT_TRUE(m.closed_loop_stable);
  EXPECT_TRUE(m.nyquist_consistent) << m.note;
  // G7: stable iff K_A mu_c > mu_alpha and 1/K_R < K_c; breaking the static
  // condition makes the closed loop unstable (one real divergent root).
  const LoopMargins weak = ComputeLoopMargins(LauncherPitchLoop(mu_alpha, mu_c, 0.8, k_r, k_c, 0), 0, 0);
  EXPECT_FALSE(weak.closed_loop_stable);
  EXPECT_EQ(weak.closed_loop_unstable_poles, 1);
  EXPECT_GT(weak.phase_crossovers[0].gain_margin_db, 0.0);  // gain must RISE by this much
  EXPECT_TRUE(weak.nyquist_consistent) << weak.note;
}

// A rigid loop with a lightly damped bending mode:
//   L = K wb^2 / (s (s + 1) (s^2 + 2 zeta wb s + wb^2))
// K = 2, wb = 20.3 rad/s, zeta = 0.002: the peak (|L| ~ 1.2) crosses |L| = 1
// twice around wb besides the rigid crossover, and the mode's 180 deg phase
// swing crosses -180 near wb. The base grid is made coarse (10 points per
// decade) and wb sits between two of its points, half a decade of damping
// bandwidths away from either: the crossings are found only because the grid
// is densified around the eigenvalues; with densification and bisection
// switched off they are missed, which is what this test guards against.
TEST(Margins, LightlyDampedBendingModeBetweenGridPointsGivesSeveralCrossings) {
  const double k = 2, wb = 20.3, zeta = 0.002;
  const std::vector<double> num = {k * wb * wb};
  const std::vector<double> den = testing::Polymul({1, 1, 0}, {1, 2 * zeta * wb, wb * wb});
  const LinearModel model = testing::SeriesSiso(testing::FromPolynomials({k}, {1, 1, 0}),
                                                testing::ModalSecondOrder(wb, zeta));
  MarginOptions coarse;
  coarse.points_per_decade = 10;
  coarse.min_freq_rad_s = 0.01;
  coarse.max_freq_rad_s = 1e4;
  // Base grid: 10^(-2 + i/10); wb = 20.3 lies between 19.95 and 25.1, about 0.35
  // rad/s (4 half-power half-widths, zeta wb = 0.04) above the lower point.
  const LoopMargins m = ComputeLoopMargins(model, 0, 0, 1.0, coarse);
  EXPECT_EQ(m.gain_crossovers.size(), 3u) << m.note;
  EXPECT_GE(m.phase_crossovers.size(), 1u) << m.note;
  ExpectCrossingsMatchPolynomials(m, num, den);
  EXPECT_TRUE(m.nyquist_consistent) << m.note;
  EXPECT_EQ(m.closed_loop_stable, m.closed_loop_unstable_poles == 0);

  const LoopMargins dflt = ComputeLoopMargins(model, 0, 0);
  ExpectCrossingsMatchPolynomials(dflt, num, den);

  MarginOptions blind = coarse;
  blind.points_per_mode = 0;
  blind.max_bisection_depth = 0;
  const LoopMargins missed = ComputeLoopMargins(model, 0, 0, 1.0, blind);
  EXPECT_LT(missed.gain_crossovers.size(), 3u);
}

// The sign convention: a plant whose own closure is u = +y (sign = -1) has
// L = -G.
TEST(Margins, NegativeSignFlipsTheLoop) {
  const LinearModel g = testing::FromPolynomials({-25}, {1, 10, 10, 10});
  const LoopMargins m = ComputeLoopMargins(g, 0, 0, -1.0);
  ASSERT_EQ(m.phase_crossovers.size(), 1u);
  EXPECT_NEAR(m.phase_crossovers[0].gain_margin_db, Db(3.6), 1e-9);
  EXPECT_TRUE(m.closed_loop_stable);
  EXPECT_THROW(ComputeLoopMargins(g, 0, 0, 0.5), InputError);
}

// D = -1 with sign +1: 1 + L(inf) = 0, the closed loop is not well posed.
TEST(Margins, IllPosedFeedthroughIsAnInputError) {
  LinearModel g = testing::FromPolynomials({-1, 0}, {1, 1});
  g.input_names = {"piston1.cmd"};
  g.output_names = {"piston1.pos"};
  try {
    ComputeLoopMargins(g, 0, 0);
    FAIL() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(),
                 "loop piston1.cmd:piston1.pos: the closed loop is not well posed, 1 + "
                 "L(infinity) = 0 (D = -1)");
  }
}

// 2x2 loop-at-a-time. G(s) = M / p(s), p = (s+1)^3, M = [4 1; 2 3]. With loop 2
// closed (u2 = -y2): L1 = g11 - g12 g21 / (1 + g22) = (m11 p + det M) / (p (p + m22)),
// and symmetrically L2 = (m22 p + det M) / (p (p + m11)). All loops closed:
// det(I + G) = 0 <=> p^2 + (m11 + m22) p + det M = 0 <=> p in {-2, -5}, so the
// closed-loop poles are s = -1 + cube roots of -2 and -5: stable.
TEST(Margins, TwoByTwoLoopAtATime) {
  Eigen::Matrix2d mm;
  mm << 4, 1, 2, 3;
  const LinearModel chain = testing::FromPolynomials({1}, {1, 3, 3, 1});
  LinearModel g;
  g.A = Eigen::MatrixXd::Zero(6, 6);
  g.A.topLeftCorner(3, 3) = chain.A;
  g.A.bottomRightCorner(3, 3) = chain.A;
  g.B = Eigen::MatrixXd::Zero(6, 2);
  g.B.block(0, 0, 3, 1) = chain.B;
  g.B.block(3, 1, 3, 1) = chain.B;
  Eigen::MatrixXd c2 = Eigen::MatrixXd::Zero(2, 6);
  c2.block(0, 0, 1, 3) = chain.C;
  c2.block(1, 3, 1, 3) = chain.C;
  g.C = mm * c2;
  g.D = Eigen::MatrixXd::Zero(2, 2);
  g.input_names = {"piston1.cmd", "piston2.cmd"};
  g.output_names = {"gnc.cmd1", "gnc.cmd2"};
  g = testing::Named(g);

  const std::vector<LoopMargins> r = ComputeLoopAtATimeMargins(g, {0, 1}, {0, 1});
  ASSERT_EQ(r.size(), 2u);
  const std::vector<double> p = {1, 3, 3, 1};
  const double det = mm.determinant();
  for (int i = 0; i < 2; ++i) {
    const double mii = mm(i, i), mjj = mm(1 - i, 1 - i);
    const std::vector<double> num = testing::Polyadd(
        testing::Polymul({mii}, p), {det});
    const std::vector<double> den = testing::Polymul(p, testing::Polyadd(p, {mjj}));
    ExpectCrossingsMatchPolynomials(r[i], num, den);
    EXPECT_FALSE(r[i].phase_crossovers.empty());
    EXPECT_TRUE(r[i].closed_loop_stable);
    EXPECT_TRUE(r[i].nyquist_consistent) << r[i].note;
    EXPECT_EQ(r[i].input, g.input_names[i]);
  }
  // The closed-loop poles against the cube roots.
  std::vector<cd> expected;
  for (double pr : {-2.0, -5.0}) {
    for (int k = 0; k < 3; ++k) expected.push_back(-1.0 + std::polar(std::cbrt(-pr), kPi / 3 + 2 * kPi * k / 3));
  }
  ASSERT_EQ(r[0].closed_loop_poles.size(), 6u);
  for (const cd& e : expected) {
    double best = 1e9;
    for (const cd& l : r[0].closed_loop_poles) best = std::min(best, std::abs(l - e));
    EXPECT_LT(best, 1e-10) << e;
  }
  EXPECT_THROW(ComputeLoopAtATimeMargins(g, {0, 0}, {0, 1}), std::invalid_argument);
  EXPECT_THROW(ComputeLoopAtATimeMargins(g, {0}, {0, 1}), std::invalid_argument);
}

TEST(CloseLoops, MatchesTheFeedbackFormulaWithFeedthrough) {
  // y = g u with g = (s + 3)/(s + 1) = 1 + 2/(s + 1) (D = 1); u = r - y:
  // y/r = g / (1 + g) = (s + 3) / (2 s + 4).
  const LinearModel g = testing::FromPolynomials({1, 3}, {1, 1});
  const LinearModel cl = CloseLoops(g, {0}, {0});
  const FrequencyResponseEvaluator e(cl);
  for (double w : {0.0, 0.7, 5.0}) {
    const cd s(0, w);
    EXPECT_LT(testing::RelErr(e.Evaluate({.input = 0, .output = 0}, w), (s + 3.0) / (2.0 * s + 4.0)), 1e-14);
  }
}

}  // namespace
// L = 20 / (s (s + 1) (s + 10)) plus a pair of identical lags whose
// contributions cancel exactly (k/(s+1) - k/(s+1)) and an unobservable fast
// state, all under an orthogonal similarity transform. Analytically the pair
// adds nothing; numerically it leaves round-off of about eps k / w, which
// beyond ~10^5 rad/s exceeds the true |L| (falling as w^-3), so there the
// computed phase is noise -- the situation of a GNC loop through a TVC loop
// and filters (relative degree 8 and more). The fast state puts the automatic
// range up to 10^9 rad/s. Depth-first bisection wherever the phase jumps then
// cost 2^20 evaluations per grid interval (lvlin run hung on the lift-off
// case); the margins must stay those of the closed form, found with a bounded
// number of evaluations.
TEST(Margins, RoundOffNoiseAtHighFrequencyIsNotRefined) {
  const int n = 6;
  const double k = 1e3, fast = 1e6;
  LinearModel m;
  m.A = Eigen::MatrixXd::Zero(n, n);
  m.B = Eigen::MatrixXd::Zero(n, 1);
  m.C = Eigen::MatrixXd::Zero(1, n);
  m.D = Eigen::MatrixXd::Zero(1, 1);
  m.A(0, 1) = 1.0;  // 20 / (s (s + 1) (s + 10)) as a chain
  m.A(1, 1) = -1.0;
  m.A(1, 2) = 1.0;
  m.A(2, 2) = -10.0;
  m.B(2, 0) = 20.0;
  m.C(0, 0) = 1.0;
  m.A(3, 3) = m.A(4, 4) = -1.0;  // the cancelling pair
  m.B(3, 0) = m.B(4, 0) = 1.0;
  m.C(0, 3) = k;
  m.C(0, 4) = -k;
  m.A(5, 5) = -fast;  // unobservable
  m.B(5, 0) = 1.0;
  Eigen::MatrixXd r(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) r(i, j) = std::sin(1.0 + 3 * i + 7 * j * j);
  const Eigen::MatrixXd q = Eigen::HouseholderQR<Eigen::MatrixXd>(r).householderQ();
  m.A = q * m.A * q.transpose();
  m.B = q * m.B;
  m.C = m.C * q.transpose();

  const LoopMargins res = ComputeLoopMargins(m, 0, 0, +1.0);
  // Bounded work: grid + at most the refinement budget + Brent + Nyquist.
  EXPECT_LT(res.evaluations, 30000);
  // Closed forms: phase crossover where atan(w) + atan(w/10) = 90 deg, w = sqrt(10),
  // |L| = 20/110; gain crossover where w^2 (w^2 + 1) (w^2 + 100) = 400.
  ASSERT_EQ(res.phase_crossovers.size(), 1u);
  EXPECT_NEAR(res.phase_crossovers[0].freq_hz, Hz(std::sqrt(10.0)), 1e-6);
  EXPECT_NEAR(res.phase_crossovers[0].gain_margin_db, Db(5.5), 1e-5);
  const double wc = Bisect([](double w) { return w * w * (w * w + 1) * (w * w + 100) - 400; }, 0.1, 10);
  ASSERT_EQ(res.gain_crossovers.size(), 1u);
  EXPECT_NEAR(res.gain_crossovers[0].freq_hz, Hz(wc), 1e-6);
  EXPECT_NEAR(res.gain_crossovers[0].phase_margin_deg,
              180 - 90 - (std::atan(wc) + std::atan(wc / 10)) * 180 / kPi, 1e-5);
  EXPECT_TRUE(res.closed_loop_stable);
  EXPECT_NE(res.note.find("round-off level"), std::string::npos) << res.note;
}

}  // namespace lvlin
