// The steps of ComputeLoopMargins one by one (analysis/margin_steps.h):
// the verdict's pole counts, the brackets of a scan, the refined crossings
// of K / (s (s+1) (s+2)) against their closed forms (the phase crossover at
// sqrt(2) rad/s, the gain crossover a root of x^3 + 5x^2 + 4x - K^2, x = w^2),
// the residual test that refuses a false bracket, and the Nyquist count
// (0 encirclements for a stable K, 2 clockwise for K = 9, Z = 2, P = 0).

#include "analysis/margin_steps.h"

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <limits>
#include <vector>

#include "analysis/loop_response.h"
#include "analysis/pole_classification.h"
#include "tests/analysis/lti_builders.h"

namespace lvlin {
namespace {

using cd = std::complex<double>;
using margin_steps::LoopSample;

ClassifiedPole Pole(cd value, PoleSide side) {
  ClassifiedPole p;
  p.value = value;
  p.side = side;
  p.roundoff_radius = 1e-12;
  return p;
}

// The verdict counts each pole once: slow poles apart (out of P and Z),
// unstable into P or Z, near-axis apart; stable only with Z = 0 and no
// closed-loop pole on the axis.
TEST(MarginSteps, CountLoopPolesSetsSlowAndNearAxisPolesApart) {
  PoleClassification open_loop, closed_loop;
  open_loop.poles = {Pole({0.5, 0}, PoleSide::kUnstable), Pole({0, 3}, PoleSide::kNearAxis),
                     Pole({1e-4, 0}, PoleSide::kUnstable), Pole({-2, 0}, PoleSide::kStable)};
  closed_loop.poles = {Pole({-1, 2}, PoleSide::kStable), Pole({-3e-4, 0}, PoleSide::kStable),
                       Pole({2e-4, 0}, PoleSide::kUnstable)};
  LoopMargins m;
  const double slow_max_re = margin_steps::CountLoopPoles(open_loop, closed_loop, 1e-3, &m);
  EXPECT_EQ(m.open_loop_unstable_poles, 1);
  EXPECT_EQ(m.open_loop_imaginary_axis_poles, 1);
  EXPECT_EQ(m.open_loop_slow_poles, 1);
  EXPECT_EQ(m.closed_loop_unstable_poles, 0);
  EXPECT_EQ(m.closed_loop_slow_poles, 2);
  EXPECT_EQ(slow_max_re, 2e-4);
  EXPECT_TRUE(m.closed_loop_stable);
  closed_loop.poles.push_back(Pole({0, 5}, PoleSide::kNearAxis));
  LoopMargins marginal;
  margin_steps::CountLoopPoles(open_loop, closed_loop, 1e-3, &marginal);
  EXPECT_EQ(marginal.closed_loop_imaginary_axis_poles, 1);
  EXPECT_FALSE(marginal.closed_loop_stable);
}

// A gain bracket where |L| crosses 1, a phase bracket where Im L changes
// sign with Re L < 0, none where arg L passes 0 (Re L > 0), and the round-off
// pairs left out with the frequency they start at.
TEST(MarginSteps, BracketsAreTheSignChangesOfGainAndOfPhaseThroughMinus180) {
  const std::vector<LoopSample> samples = {
      {1.0, {3.0, -1.0}},     // |L| > 1
      {2.0, {0.2, -0.5}},     // |L| < 1: gain bracket after 1
      {3.0, {-0.3, -0.1}},    // Im < 0, Re < 0
      {4.0, {-0.3, 0.1}},     // Im > 0, Re < 0: phase bracket after 3
      {5.0, {0.2, 0.1}},      // Im > 0, Re > 0
      {6.0, {0.2, -0.1}},     // Im < 0, Re > 0 at both ends: arg through 0, no bracket
      {7.0, {1e-14, 1e-14}},  // both below the floor from here
      {8.0, {-1e-14, -1e-14}},
  };
  const margin_steps::CrossingBrackets b = margin_steps::FindCrossingBrackets(samples, 1e-12);
  EXPECT_EQ(b.after, (std::vector<std::size_t>{1, 3}));
  EXPECT_EQ(b.noise_from_rad_s, 7.0);
  const margin_steps::CrossingBrackets no_floor = margin_steps::FindCrossingBrackets(samples, 0.0);
  EXPECT_EQ(no_floor.after, (std::vector<std::size_t>{1, 3, 7}));
  EXPECT_EQ(no_floor.noise_from_rad_s, std::numeric_limits<double>::infinity());
}

// L = K / (s (s+1) (s+2)) on the exact response: scan, refine, bracket,
// refine the crossings; they match the closed forms to Brent's tolerance.
TEST(MarginSteps, TheRefinedCrossingsOfAThirdOrderLoopAreItsClosedForms) {
  const double k = 2.0;
  const LinearModel model = testing::FromPolynomials({k}, {1, 3, 2, 0});
  const LoopResponse loop(model, 0, 0, +1.0);
  std::vector<double> grid;
  for (int i = 0; i <= 60; ++i) grid.push_back(std::pow(10.0, -2.0 + 4.0 * i / 60));
  std::vector<LoopSample> samples = margin_steps::ScanLoop(loop, grid, 1);
  ASSERT_EQ(samples.size(), grid.size());
  MarginOptions options;
  options.threads = 1;
  EXPECT_FALSE(margin_steps::RefineScan(loop, samples, options));
  EXPECT_GT(samples.size(), grid.size());  // the phase moves > 10 deg per grid step near the crossings
  for (std::size_t i = 1; i < samples.size(); ++i) {
    EXPECT_LT(std::abs(std::arg(samples[i].l / samples[i - 1].l)) * 180 / std::numbers::pi, 10.0 + 1e-9);
  }
  const margin_steps::CrossingBrackets brackets = margin_steps::FindCrossingBrackets(samples, 1e-12);
  ASSERT_EQ(brackets.after.size(), 2u);
  const margin_steps::CrossingFrequencies roots =
      margin_steps::RefineCrossings(loop, samples, brackets.after, 1e-12, 2);
  // x^3 + 5 x^2 + 4 x - K^2 = 0 by bisection on [0, 1].
  double lo = 0, hi = 1;
  for (int i = 0; i < 200; ++i) {
    const double x = 0.5 * (lo + hi);
    (x * x * x + 5 * x * x + 4 * x - k * k < 0 ? lo : hi) = x;
  }
  ASSERT_EQ(roots.gain_rad_s.size(), 1u);
  ASSERT_EQ(roots.phase_rad_s.size(), 1u);
  EXPECT_NEAR(roots.gain_rad_s[0], std::sqrt(lo), 1e-11);
  EXPECT_NEAR(roots.phase_rad_s[0], std::sqrt(2.0), 1e-11);
  // A bracket the exact response does not confirm (arg L is near -100 deg
  // on [0.1, 0.2] rad/s) is no crossing.
  const std::vector<LoopSample> false_bracket = {{0.1, {-0.3, -0.1}}, {0.2, {-0.3, 0.1}}};
  const margin_steps::CrossingFrequencies none = margin_steps::RefineCrossings(loop, false_bracket, {1}, 1e-12, 1);
  EXPECT_TRUE(none.phase_rad_s.empty());
  EXPECT_TRUE(none.gain_rad_s.empty());
}

// The integrator's pole at the origin is indented; K = 2 leaves -1 outside
// (N = 0), K = 9 > 6 is encircled twice clockwise (N = Z - P = 2).
TEST(MarginSteps, NyquistCountOfAThirdOrderLoopIsZMinusP) {
  for (const auto& [k, encirclements] : {std::pair{2.0, 0}, std::pair{9.0, 2}}) {
    const LinearModel model = testing::FromPolynomials({k}, {1, 3, 2, 0});
    const LoopResponse loop(model, 0, 0, +1.0);
    const PoleClassification open_loop = ClassifyPoles(model.A);
    const PoleClassification closed_loop = ClassifyPoles(model.A - model.B * model.C);
    margin_steps::NyquistContourSpec spec;
    spec.open_loop = &open_loop;
    spec.closed_loop = &closed_loop;
    spec.open_loop_values = open_loop.Values();
    spec.closed_loop_values = closed_loop.Values();
    spec.w_lo = 1e-3;
    spec.w_hi = 1e3;
    const margin_steps::NyquistCount count = margin_steps::CountNyquistEncirclements(loop, spec);
    ASSERT_TRUE(count.counted) << k;
    EXPECT_EQ(count.encirclements, encirclements) << k;
    EXPECT_NEAR(count.winding_ccw, -encirclements, 1e-6) << k;
    EXPECT_EQ(closed_loop.Count(PoleSide::kUnstable), encirclements) << k;
  }
}

}  // namespace
}  // namespace lvlin
