#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "analysis/frequency_response.h"
#include "tests/analysis/lti_builders.h"
#include "lib/errors.h"
#include "tests/utilities/input_error.h"
#include "tests/analysis/test_math.h"

namespace lvlin {
namespace {

using testing::cd;
using testing::RelErr;
using testing::kPi;

using testing::InputErrorOf;
using testing::PoleErrorOf;

TEST(LogGridHz, EndpointsExactAndEquallySpacedInLog) {
  const std::vector<double> f = LogGridHz(0.01, 100.0, 5);
  ASSERT_EQ(f.size(), 5u);
  EXPECT_EQ(f.front(), 0.01);
  EXPECT_EQ(f.back(), 100.0);
  for (int i = 0; i < 5; ++i) EXPECT_NEAR(f[i], std::pow(10.0, -2.0 + i), 1e-12 * f[i]);
  EXPECT_THROW(LogGridHz(0.0, 1.0, 10), std::invalid_argument);
  EXPECT_THROW(LogGridHz(1.0, 1.0, 10), std::invalid_argument);
  EXPECT_THROW(LogGridHz(1.0, 2.0, 1), std::invalid_argument);
}

TEST(ParseHzSpec, ReadsMinMaxN) {
  const FrequencyGridSpec s = ParseHzSpec("0.01:1e3:500");
  EXPECT_EQ(s.fmin_hz, 0.01);
  EXPECT_EQ(s.fmax_hz, 1000.0);
  EXPECT_EQ(s.n, 500);
}

TEST(ParseHzSpec, MalformedTextNamesTheOption) {
  EXPECT_EQ(InputErrorOf([] { ParseHzSpec("0.01:100"); }),
            "--hz: expected MIN:MAX:N in Hz (e.g. 0.01:100:500), got '0.01:100'");
  EXPECT_EQ(InputErrorOf([] { ParseHzSpec("a:100:50"); }),
            "--hz: MIN is not a finite number in 'a:100:50'");
  EXPECT_EQ(InputErrorOf([] { ParseHzSpec("1:1e5x:50"); }),
            "--hz: MAX is not a finite number in '1:1e5x:50'");
  EXPECT_EQ(InputErrorOf([] { ParseHzSpec("1:10:5.5"); }),
            "--hz: N is not an integer in '1:10:5.5'");
  EXPECT_EQ(InputErrorOf([] { ParseHzSpec("0:10:50"); }),
            "--hz: MIN must be positive (a logarithmic grid), got '0:10:50'");
  EXPECT_EQ(InputErrorOf([] { ParseHzSpec("-1:10:50"); }),
            "--hz: MIN must be positive (a logarithmic grid), got '-1:10:50'");
  EXPECT_EQ(InputErrorOf([] { ParseHzSpec("10:10:50"); }),
            "--hz: MAX must be greater than MIN, got '10:10:50'");
  EXPECT_EQ(InputErrorOf([] { ParseHzSpec("1:10:1"); }), "--hz: N must be at least 2, got '1:10:1'");
  EXPECT_EQ(InputErrorOf([] { ParseHzSpec("nan:10:5"); }),
            "--hz: MIN is not a finite number in 'nan:10:5'");
  EXPECT_EQ(InputErrorOf([] { ParseHzSpec(""); }),
            "--hz: expected MIN:MAX:N in Hz (e.g. 0.01:100:500), got ''");
  // At most kMaxFrequencyPoints points (a huge N took gigabytes).
  EXPECT_EQ(ParseHzSpec("0.01:1000:100000").n, 100000);
  EXPECT_EQ(InputErrorOf([] { ParseHzSpec("0.01:1000:100001"); }),
            "--hz: N must be at most 100000 (frequency points per response), got '0.01:1000:100001'");
  EXPECT_EQ(InputErrorOf([] { ParseHzSpec("0.01:1000:1e300"); }),
            "--hz: N must be at most 100000 (frequency points per response), got '0.01:1000:1e300'");
  EXPECT_EQ(InputErrorOf([] { ParseHzSpec("0.01:1000:-1e300"); }),
            "--hz: N must be at least 2, got '0.01:1000:-1e300'");
}

// wn^2/(s^2 + 2 zeta wn s + wn^2) on a grid that contains wn exactly, where
// G(j wn) = 1/(2 j zeta), the hardest point.
TEST(FrequencyResponse, SecondOrderLightlyDampedToOneInABillionAtResonance) {
  const double wn = 2 * kPi * 3.7;
  for (double zeta : {0.001, 0.01, 0.1, 0.7}) {
    for (bool refine : {false, true}) {
      const FrequencyResponseEvaluator eval(testing::SecondOrder(wn, zeta),
                                            {.balance = true, .iterative_refinement = refine});
      const cd at_wn = eval.Evaluate({.input = 0, .output = 0}, wn);
      EXPECT_LT(RelErr(at_wn, cd(0.0, -1.0 / (2 * zeta))), 1e-9) << zeta;
      for (double f : LogGridHz(0.1, 100.0, 301)) {
        const double w = 2 * kPi * f;
        const cd g = eval.Evaluate({.input = 0, .output = 0}, w);
        EXPECT_LT(RelErr(g, testing::SecondOrderResponse(wn, zeta, cd(0, w))), 1e-9)
            << "zeta " << zeta << " f " << f;
      }
    }
  }
}

// Five lightly damped modes (1 to 1210 rad/s, zeta down to 0.001) and a real
// pole in series: a product of modes, in modal coordinates.
TEST(FrequencyResponse, ProductOfModesMatchesClosedFormEverywhere) {
  const std::vector<double> wn = {1.0, 7.3, 40.0, 230.0, 1210.0};
  const std::vector<double> zeta = {0.001, 0.002, 0.005, 0.001, 0.02};
  LinearModel m = testing::FromPolynomials({5.0}, {1.0, 5.0});
  for (size_t i = 0; i < wn.size(); ++i) {
    m = testing::SeriesSiso(m, testing::ModalSecondOrder(wn[i], zeta[i]));
  }
  auto exact = [&](double w) {
    const cd s(0, w);
    cd g = 5.0 / (s + 5.0);
    for (size_t i = 0; i < wn.size(); ++i) g *= testing::SecondOrderResponse(wn[i], zeta[i], s);
    return g;
  };
  std::vector<double> omegas = wn;  // right at each resonance
  for (double f : LogGridHz(0.01, 1000.0, 400)) omegas.push_back(2 * kPi * f);
  const FrequencyResponseEvaluator eval(m);
  double worst = 0;
  for (double w : omegas) worst = std::max(worst, RelErr(eval.Evaluate({.input = 0, .output = 0}, w), exact(w)));
  EXPECT_LT(worst, 1e-9);  // about 6e-14 today, down to |G| = 1e-26 at 1 kHz
}

// Three lightly damped modes and a real pole seen through a dense similarity
// transform, so A is full rather than block triangular. Rounding the
// transformed matrices to double already moves G by about 5e-11 at the
// resonances (a long-double dense solve of the stored matrices shows it), and
// below |G| ~ 1e-6 the rounded realisation no longer has the closed form's
// relative degree (C T^-1 T B is not exactly 0): the comparison stops there.
TEST(FrequencyResponse, ProductOfModesUnderSimilarityMatchesClosedForm) {
  const std::vector<double> wn = {1.0, 7.3, 40.0};
  const std::vector<double> zeta = {0.001, 0.002, 0.005};
  LinearModel m = testing::FromPolynomials({5.0}, {1.0, 5.0});
  for (size_t i = 0; i < wn.size(); ++i) {
    m = testing::SeriesSiso(m, testing::ModalSecondOrder(wn[i], zeta[i]));
  }
  m = testing::Transformed(m, testing::RandomSimilarity(m.num_states(), 7));
  auto exact = [&](double w) {
    const cd s(0, w);
    cd g = 5.0 / (s + 5.0);
    for (size_t i = 0; i < wn.size(); ++i) g *= testing::SecondOrderResponse(wn[i], zeta[i], s);
    return g;
  };
  std::vector<double> omegas = wn;
  for (double f : LogGridHz(0.01, 1000.0, 400)) omegas.push_back(2 * kPi * f);
  const FrequencyResponseEvaluator eval(m);
  double worst = 0;
  int compared = 0;
  for (double w : omegas) {
    if (std::abs(exact(w)) < 1e-6) continue;
    worst = std::max(worst, RelErr(eval.Evaluate({.input = 0, .output = 0}, w), exact(w)));
    ++compared;
  }
  EXPECT_GT(compared, 200);  // 0.01 Hz to about 8 Hz
  EXPECT_LT(worst, 1e-9);
}

// Why balancing and refinement are on. The model above, rescaled by an exact
// power-of-two diagonal similarity (state scales 2^-9 .. 2^9, as a model mixing
// piston motor angles in rad with positions in m and forces in N can be): the
// transfer function is bit for bit the same, but the Hessenberg reduction's
// backward error, of size eps ||A||, now swamps the small entries. Without
// balancing or refinement the error at resonance is near 1e-6; balancing
// alone brings it to ~5e-10, refinement alone to ~1e-9, both to ~3e-10.
TEST(FrequencyResponse, BalancingAndRefinementRecoverBadlyScaledModel) {
  const std::vector<double> wn = {1.0, 7.3, 40.0};
  const std::vector<double> zeta = {0.001, 0.002, 0.005};
  LinearModel m = testing::FromPolynomials({5.0}, {1.0, 5.0});
  for (size_t i = 0; i < wn.size(); ++i) {
    m = testing::SeriesSiso(m, testing::ModalSecondOrder(wn[i], zeta[i]));
  }
  m = testing::Transformed(m, testing::RandomSimilarity(m.num_states(), 7));
  std::vector<int> exponents;
  for (int i = 0; i < m.num_states(); ++i) exponents.push_back(((i * 3) % 7 - 3) * 3);
  m = testing::PowerOfTwoScaled(m, exponents);
  auto exact = [&](double w) {
    const cd s(0, w);
    cd g = 5.0 / (s + 5.0);
    for (size_t i = 0; i < wn.size(); ++i) g *= testing::SecondOrderResponse(wn[i], zeta[i], s);
    return g;
  };
  auto worst_error = [&](FrequencyResponseOptions options) {
    const FrequencyResponseEvaluator eval(m, options);
    double worst = 0;
    for (double w : wn) worst = std::max(worst, RelErr(eval.Evaluate({.input = 0, .output = 0}, w), exact(w)));
    for (double f : LogGridHz(0.01, 10.0, 200)) {
      const double w = 2 * kPi * f;
      worst = std::max(worst, RelErr(eval.Evaluate({.input = 0, .output = 0}, w), exact(w)));
    }
    return worst;
  };
  const double plain = worst_error({.balance = false, .iterative_refinement = false});
  const double refined = worst_error({.balance = false, .iterative_refinement = true});
  const double balanced = worst_error({.balance = true, .iterative_refinement = false});
  const double both = worst_error({});
  EXPECT_GT(plain, 1e-7);
  EXPECT_LT(refined, plain / 100);
  EXPECT_LT(balanced, 1e-9);
  EXPECT_LT(both, 1e-9);
}

// An output that is a small difference of large state contributions:
// x1' = -x1 + u, x2' = -a x2 + u, y = x1 - x2 with a = 1 + 2^-24, so
// G(s) = 1/(s + 1) - 1/(s + a) = (a - 1) / ((s + 1)(s + a)) exactly, a
// cancellation factor (|x1| + |x2|) / |y| of 2 |s + a| / (a - 1): 3e7 at
// DC, 2e9 at 10 Hz. Solved in double, each x_i is right to eps and y loses
// what the cancellation takes (1e-7 at 10 Hz); the extended-precision
// refinement (analysis/mixed_precision_refinement.h) keeps y to 1e-9 on
// every path.
TEST(FrequencyResponse, CancellingOutputToOneInABillionOnEveryPath) {
  const double a = 1.0 + std::ldexp(1.0, -24);
  LinearModel m;
  m.A = Eigen::Vector2d(-1.0, -a).asDiagonal();
  m.B = Eigen::Vector2d(1.0, 1.0);
  m.C = Eigen::RowVector2d(1.0, -1.0);
  m.D = Eigen::MatrixXd::Zero(1, 1);
  m = testing::Named(m);
  const auto exact = [&](double w) {
    const cd s(0, w);
    return (a - 1.0) / ((s + 1.0) * (s + a));
  };
  const auto worst_error = [&](FrequencyResponseOptions options) {
    const FrequencyResponseEvaluator eval(m, options);
    EXPECT_EQ(eval.method(), options.method);
    double worst = 0;
    for (double f : LogGridHz(0.01, 10.0, 50)) {
      const double w = 2 * kPi * f;
      worst = std::max(worst, RelErr(eval.Evaluate({.input = 0, .output = 0}, w), exact(w)));
    }
    return worst;
  };
  for (FrequencyResponseMethod method : {FrequencyResponseMethod::kHessenberg, FrequencyResponseMethod::kSparse,
                                         FrequencyResponseMethod::kBordered}) {
    EXPECT_LT(worst_error({.method = method}), 1e-9) << ToString(method);
    EXPECT_GT(worst_error({.iterative_refinement = false, .method = method}), 1e-9) << ToString(method);
  }
}

// A two-input, three-output model: every entry of the matrix evaluation
// agrees with the single-pair evaluation and with the dense formula.
TEST(FrequencyResponse, AllPairsAgreeWithDenseSolve) {
  std::srand(3);
  LinearModel m;
  m.A = Eigen::MatrixXd::Random(9, 9) - 3.0 * Eigen::MatrixXd::Identity(9, 9);
  m.B = Eigen::MatrixXd::Random(9, 2);
  m.C = Eigen::MatrixXd::Random(3, 9);
  m.D = Eigen::MatrixXd::Random(3, 2);
  m = testing::Named(m);
  const FrequencyResponseEvaluator eval(m);
  for (double w : {0.0, 0.3, 2.0, 40.0}) {
    const Eigen::MatrixXcd dense =
        m.C.cast<cd>() *
            (cd(0, w) * Eigen::MatrixXcd::Identity(9, 9) - m.A.cast<cd>()).fullPivLu().solve(m.B.cast<cd>()) +
        m.D.cast<cd>();
    const Eigen::MatrixXcd all = eval.Evaluate(w);
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 2; ++j) {
        EXPECT_LT(RelErr(all(i, j), dense(i, j)), 1e-12);
        EXPECT_LT(RelErr(eval.Evaluate({.input = j, .output = i}, w), dense(i, j)), 1e-12);
        EXPECT_LT(RelErr(eval.EvaluateInput(j, w)(i), dense(i, j)), 1e-12);
      }
    }
  }
  EXPECT_THROW(eval.Evaluate({.input = 0, .output = 3}, 1.0), std::out_of_range);
  EXPECT_THROW(eval.Evaluate({.input = 2, .output = 0}, 1.0), std::out_of_range);
}

TEST(FrequencyResponse, IntegratorIsFiniteAwayFromZeroAndAClearErrorAtZero) {
  const LinearModel integrator = testing::FromPolynomials({2.0}, {1.0, 0.0});
  const FrequencyResponseEvaluator eval(integrator);
  EXPECT_LT(RelErr(eval.Evaluate({.input = 0, .output = 0}, 0.5), cd(0, -4.0)), 1e-15);
  EXPECT_EQ(PoleErrorOf([&] { eval.Evaluate({.input = 0, .output = 0}, 0.0); }),
            "the model has a pole on the imaginary axis at 0 Hz (integrator); the frequency "
            "response is infinite there");
  // A double integrator inside a larger, transformed model.
  LinearModel m = testing::SeriesSiso(testing::FromPolynomials({1.0}, {1.0, 0.0, 0.0}),
                                      testing::SecondOrder(3.0, 0.05));
  m = testing::Transformed(m, testing::RandomSimilarity(4, 11));
  EXPECT_EQ(PoleErrorOf([&] { ComputeBode(m, 0, 0, {0.0, 1.0}); }),
            "the model has a pole on the imaginary axis at 0 Hz (integrator); the frequency "
            "response is infinite there");
}

TEST(FrequencyResponse, UndampedModeAtAGridFrequencyIsAClearError) {
  const double w0 = 2 * kPi * 2.0;
  LinearModel m = testing::SecondOrder(w0, 0.0);
  m = testing::Transformed(m, testing::RandomSimilarity(2, 5));
  EXPECT_EQ(PoleErrorOf([&] { ComputeBode(m, 0, 0, {1.0, 2.0, 3.0}); }),
            "the model has a pole on the imaginary axis at 2 Hz (undamped mode); the frequency "
            "response is infinite there");
  const BodeCurve off = ComputeBode(m, 0, 0, {1.0, 1.999, 3.0});
  for (double v : off.mag_db) EXPECT_TRUE(std::isfinite(v));
}

// Three lightly damped modes in series: the phase falls continuously from 0
// to -540 deg with no 360 deg jumps.
TEST(Bode, PhaseIsUnwrappedContinuously) {
  LinearModel m = testing::SecondOrder(1.0, 0.001);
  m = testing::SeriesSiso(m, testing::SecondOrder(5.0, 0.002));
  m = testing::SeriesSiso(m, testing::SecondOrder(25.0, 0.001));
  m.input_names = {"nozzle.pitch"};
  m.output_names = {"imu.rate.q"};
  const std::vector<double> f = LogGridHz(0.001, 100.0, 2000);
  const BodeCurve c = ComputeBode(m, 0, 0, f);
  EXPECT_EQ(c.input, "nozzle.pitch");
  EXPECT_EQ(c.output, "imu.rate.q");
  ASSERT_EQ(c.phase_deg.size(), f.size());
  EXPECT_NEAR(c.phase_deg.front(), 0.0, 0.1);
  EXPECT_NEAR(c.phase_deg.back(), -540.0, 0.1);
  for (size_t i = 1; i < f.size(); ++i) {
    EXPECT_LE(c.phase_deg[i], c.phase_deg[i - 1] + 1e-9);  // minimum phase: monotone
    EXPECT_NEAR(std::remainder(c.phase_deg[i] - std::arg(c.response[i]) * 180 / kPi, 360.0), 0.0, 1e-9);
  }
  const double w0 = 2 * kPi * f.front();  // below every mode: |G| = prod 1/(1 - (w0/wn)^2)
  EXPECT_NEAR(c.mag_db.front(),
              -20 * std::log10((1 - w0 * w0) * (1 - w0 * w0 / 25) * (1 - w0 * w0 / 625)), 1e-9);
}

TEST(Bode, AllPairsInputMajor) {
  LinearModel m;
  m.A = Eigen::MatrixXd::Identity(2, 2) * -1.0;
  m.B = Eigen::MatrixXd::Identity(2, 2);
  m.C = Eigen::MatrixXd::Identity(2, 2);
  m.D = Eigen::MatrixXd::Zero(2, 2);
  m = testing::Named(m);
  const std::vector<BodeCurve> all = ComputeBodes(m, {}, {0.1, 1.0});
  ASSERT_EQ(all.size(), 4u);
  EXPECT_EQ(all[1].input, "u1");
  EXPECT_EQ(all[1].output, "y2");
  EXPECT_EQ(all[1].response[0], cd(0.0));
  EXPECT_EQ(all[1].mag_db[0], -std::numeric_limits<double>::infinity());
  EXPECT_EQ(all[1].phase_deg[0], 0.0);
}

}  // namespace
}  // namespace lvlin
