// The loop's scan forms (analysis/loop_response.h) against its exact
// response and against closed forms, and the margins found with and without
// the triangular scan.
#include "analysis/loop_response.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "analysis/eigen_decomposition.h"
#include "analysis/lti_builders.h"
#include "analysis/margins.h"
#include "lib/errors.h"
#include "tests/utilities/input_error.h"

namespace lvlin {
namespace {

using testing::cd;
using testing::RelErr;

std::vector<double> LogSpaced(double lo, double hi, int n) {
  std::vector<double> w(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) w[static_cast<size_t>(i)] = lo * std::pow(hi / lo, i / (n - 1.0));
  return w;
}

// A flexible loop in closed form: a first-order lag 20/(s + 20) in series
// with three lightly damped modes (2, 13 and 40 rad/s, zeta 0.005, 0.01,
// 0.02), each in phase-variable form (a nearly defective-free but unbalanced
// A), seen through a well-conditioned random similarity.
LinearModel FlexibleLoop() {
  LinearModel lag;
  lag.A = Eigen::MatrixXd::Constant(1, 1, -20.0);
  lag.B = Eigen::MatrixXd::Constant(1, 1, 20.0);
  lag.C = Eigen::MatrixXd::Constant(1, 1, 1.0);
  lag.D = Eigen::MatrixXd::Zero(1, 1);
  LinearModel m = testing::SeriesSiso(testing::Named(lag), testing::SecondOrder(2.0, 0.005));
  m = testing::SeriesSiso(m, testing::SecondOrder(13.0, 0.01));
  m = testing::SeriesSiso(m, testing::SecondOrder(40.0, 0.02));
  return testing::Transformed(m, testing::RandomSimilarity(m.num_states(), 7));
}

cd FlexibleLoopClosedForm(cd s) {
  return 20.0 / (s + 20.0) * testing::SecondOrderResponse(2.0, 0.005, s) *
         testing::SecondOrderResponse(13.0, 0.01, s) * testing::SecondOrderResponse(40.0, 0.02, s);
}

TEST(LoopResponse, TriangularScanOfAFlexibleLoopMatchesTheClosedForm) {
  LoopResponse loop(FlexibleLoop(), 0, 0, -1.0);
  loop.ChooseScanForm(nullptr, {});
  ASSERT_EQ(loop.scan_form(), LoopScanForm::kTriangular);
  // The form's relative accuracy falls in the roll-off of relative degree
  // 7 (its sum c_t z cancels as |L| drops): 1e-10 at 100 rad/s, 2e-7 at
  // 400. Its band holds every mode, from the first check frequency (a
  // tenth of the slowest pole) up.
  EXPECT_NEAR(loop.band_lo_rad_s(), 0.2, 1e-12);
  EXPECT_GT(loop.band_hi_rad_s(), 400.0);
  EXPECT_LT(loop.scan_error(), 1e-6);
  // Through every resonance (the peaks are 100, 50 and 25 times the static
  // gain). The model's own response is the closed form's to the rounding of
  // its entries by the similarity (1e-12 at 50 rad/s).
  for (double w : LogSpaced(0.2, 60.0, 400)) {
    const cd exact = loop.L(w);
    EXPECT_LT(RelErr(loop.Scan(w), exact), 1e-10) << "w = " << w;
    EXPECT_LT(RelErr(exact, -FlexibleLoopClosedForm({0.0, w})), 1e-10) << "w = " << w;
  }
  // Below the band, the exact response.
  EXPECT_EQ(loop.Scan(0.1), loop.L(0.1));
  // Off the axis (the Nyquist contour's indentations).
  const cd s(-0.5, 13.0);
  EXPECT_LT(RelErr(loop.ScanAt(s), -FlexibleLoopClosedForm(s)), 1e-10);
}

TEST(LoopResponse, AtAPoleOfTheFormTheScanHasNoValue) {
  LinearModel m = testing::SecondOrder(3.0, 0.0);  // undamped: poles at +-3j
  LoopResponse loop(m, 0, 0, 1.0);
  LoopScanOptions o;
  loop.ChooseScanForm(nullptr, o);
  ASSERT_EQ(loop.scan_form(), LoopScanForm::kTriangular);
  const Eigen::VectorXcd poles = ComputeEigenvalues(loop.siso().A);
  const double w_pole = std::abs(poles(0).imag());
  EXPECT_FALSE(loop.TryScan(w_pole).has_value());
  EXPECT_FALSE(loop.TryL(w_pole).has_value());
  EXPECT_THROW(loop.Scan(w_pole), PoleError);
  EXPECT_THROW(loop.L(w_pole), PoleError);
  // Next to the pole both forms have a value, and agree.
  const std::optional<cd> near = loop.TryScan(w_pole * (1 + 1e-6));
  ASSERT_TRUE(near.has_value());
  EXPECT_LT(RelErr(*near, loop.L(w_pole * (1 + 1e-6))), 1e-9);
}

TEST(LoopResponse, AToleranceNoFormMeetsLeavesTheExactResponse) {
  LoopResponse loop(FlexibleLoop(), 0, 0, 1.0);
  LoopScanOptions o;
  o.max_relative_error = 0.0;
  loop.ChooseScanForm(nullptr, o);
  EXPECT_EQ(loop.scan_form(), LoopScanForm::kExact);
  for (double w : {0.1, 2.0, 13.0, 100.0}) EXPECT_EQ(loop.Scan(w), loop.L(w));
  LoopScanOptions off;
  off.triangular = false;
  loop.ChooseScanForm(nullptr, off);
  EXPECT_EQ(loop.scan_form(), LoopScanForm::kExact);
}

TEST(LoopResponse, LargeModelsWithTheirEigendecompositionScanTheModalForm) {
  const LinearModel m = FlexibleLoop();
  const EigenDecomposition eig = ComputeEigenDecomposition(m.A);
  LoopResponse loop(m, 0, 0, 1.0);
  LoopScanOptions o;
  o.modal_min_states = m.num_states();
  loop.ChooseScanForm(&eig, o);
  ASSERT_EQ(loop.scan_form(), LoopScanForm::kModal);
  for (double w : LogSpaced(0.01, 60.0, 50)) EXPECT_LT(RelErr(loop.Scan(w), loop.L(w)), 1e-9) << "w = " << w;
  // Without the decomposition a large model has no scan form.
  loop.ChooseScanForm(nullptr, o);
  EXPECT_EQ(loop.scan_form(), LoopScanForm::kExact);
}

// A frozen launcher's loop is the case of a band: its slow cluster and its
// roll-off are beyond any double-precision form. Here, a loop whose exact
// response is refined where a plain solve is not: 1/(s + 1) through a
// numerically cancelling output (c x with c = [1, -1] on two nearly equal
// states), whose relative accuracy in double falls as |L| drops below
// eps |c| |x|. The form is used where it passed its checks and the exact
// response elsewhere, bit for bit.
TEST(LoopResponse, OutsideItsBandTheScanIsTheExactResponse) {
  // x1' = -x1 + u, x2' = -x2 + u - eps2 x3, x3' = -1e3 x3 + 1e3 u (a fast lag);
  // y = x1 - x2 = eps2 x3 / (s + 1): |y| falls as 1/w^2 past 1e3 rad/s
  // while x1 and x2 fall as 1/w only, so y is a cancelling difference.
  const double e2 = 1e-9;
  LinearModel m;
  m.A = Eigen::MatrixXd::Zero(3, 3);
  m.A << -1.0, 0.0, 0.0, 0.0, -1.0, -e2, 0.0, 0.0, -1e3;
  m.B.resize(3, 1);
  m.B << 1.0, 1.0, 1e3;
  m.C.resize(1, 3);
  m.C << 1.0, -1.0, 0.0;
  m.D = Eigen::MatrixXd::Zero(1, 1);
  m = testing::Named(m);
  const auto closed_form = [&](double w) {
    const cd s(0.0, w);
    return e2 * 1e3 / ((s + 1.0) * (s + 1e3));
  };
  LoopResponse loop(m, 0, 0, 1.0);
  loop.ChooseScanForm(nullptr, {});
  ASSERT_EQ(loop.scan_form(), LoopScanForm::kTriangular);
  ASSERT_TRUE(std::isfinite(loop.band_hi_rad_s())) << "the form passed every check";
  EXPECT_GT(loop.band_hi_rad_s(), 10.0);
  for (double w : LogSpaced(0.01, 1e6, 60)) {
    const cd exact = loop.L(w);
    // Refined: 1e-8 where y is 1e-12 of x1 and x2 (the extended
    // precision's reach), where a double solve keeps no digit.
    EXPECT_LT(RelErr(exact, closed_form(w)), 1e-7) << "w = " << w;
    if (w < loop.band_lo_rad_s() || w > loop.band_hi_rad_s()) {
      EXPECT_EQ(loop.Scan(w), exact) << "w = " << w;
    } else {
      EXPECT_LT(RelErr(loop.Scan(w), exact), 1e-6) << "w = " << w;
    }
  }
}

// The margins found on the triangular scan are the margins found on the
// exact response throughout: the same crossings, their frequencies to the
// Brent tolerance and their margins to what that moves them.
TEST(LoopResponse, MarginsOnTheTriangularScanAreTheExactScansMargins) {
  // The flexible loop under a gain that makes it cross in every mode.
  LinearModel m = FlexibleLoop();
  m.C *= 400.0;
  // Over the band a case would search (freq_min_hz, freq_max_hz): the
  // triangular form passes its checks over 0.2 to 460 rad/s here, and the
  // exact response is used outside that.
  MarginOptions scan;
  scan.min_freq_rad_s = 0.3;
  scan.max_freq_rad_s = 400.0;
  MarginOptions exact = scan;
  exact.triangular_scan = false;
  const LoopMargins a = ComputeLoopMargins(m, 0, 0, 1.0, scan);
  const LoopMargins b = ComputeLoopMargins(m, 0, 0, 1.0, exact);
  ASSERT_EQ(a.gain_crossovers.size(), b.gain_crossovers.size());
  ASSERT_EQ(a.phase_crossovers.size(), b.phase_crossovers.size());
  EXPECT_GE(a.gain_crossovers.size(), 2u);
  EXPECT_GE(a.phase_crossovers.size(), 2u);
  for (size_t i = 0; i < a.gain_crossovers.size(); ++i) {
    EXPECT_NEAR(a.gain_crossovers[i].freq_hz, b.gain_crossovers[i].freq_hz, 1e-9 * b.gain_crossovers[i].freq_hz);
    EXPECT_NEAR(a.gain_crossovers[i].phase_margin_deg, b.gain_crossovers[i].phase_margin_deg, 1e-6);
  }
  for (size_t i = 0; i < a.phase_crossovers.size(); ++i) {
    EXPECT_NEAR(a.phase_crossovers[i].freq_hz, b.phase_crossovers[i].freq_hz, 1e-9 * b.phase_crossovers[i].freq_hz);
    EXPECT_NEAR(a.phase_crossovers[i].gain_margin_db, b.phase_crossovers[i].gain_margin_db, 1e-7);
  }
  EXPECT_EQ(a.closed_loop_stable, b.closed_loop_stable);
  EXPECT_EQ(a.nyquist_encirclements, b.nyquist_encirclements);
  // And the scan does what it is for: a small share of exact evaluations.
  EXPECT_EQ(b.exact_evaluations, b.evaluations);
  EXPECT_LT(a.exact_evaluations, b.exact_evaluations / 4);
}

TEST(LoopResponse, ScanOptionsOutOfRangeAreRefused) {
  LoopResponse loop(FlexibleLoop(), 0, 0, 1.0);
  LoopScanOptions o;
  EXPECT_EQ(o.Validate(), "");
  o.max_relative_error = 2.0;
  EXPECT_EQ(testing::InvalidArgumentOf([&] { loop.ChooseScanForm(nullptr, o); }),
            "LoopResponse::ChooseScanForm: max_relative_error must be in [0, 1], got 2");
  o = {};
  o.modal_min_states = -1;
  EXPECT_EQ(o.Validate(), "modal_min_states must be >= 0, got -1");
}

}  // namespace
}  // namespace lvlin
