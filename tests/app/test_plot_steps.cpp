// The steps of PlotNichols and PlotPoleMap that have a contract of their own
// (app/plots.h, plot_steps): where the crossover and mode marks sit on the
// unwrapped Nichols curve, the gain axis and the curve's cut ends, the
// chart's ranges and critical points, the verdict line; the pole map's
// linear axes, damping rays and their labels, the log-radius scale, points
// and rings. No gnuplot needed.

#include "app/plots.h"

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <limits>
#include <vector>

namespace lvlin {
namespace {

using namespace plot_steps;
using Rows = std::vector<std::vector<double>>;
using cd = std::complex<double>;

/// A curve of three points: 0.1 Hz at -90 deg, 1 Hz at -200 deg, 10 Hz at
/// -560 deg (unwrapped), +20, 0, -20 dB.
BodeCurve ThreePointCurve() {
  BodeCurve c;
  c.input = "actuator.cmd";
  c.output = "gnc.feedback";
  c.freq_hz = {0.1, 1.0, 10.0};
  c.phase_deg = {-90.0, -200.0, -560.0};
  c.mag_db = {20.0, 0.0, -20.0};
  return c;
}

// Each mark on the branch (a multiple of 360 deg away from its own angle)
// nearest the curve's phase at its frequency, interpolated in log f.
TEST(PlotSteps, NicholsMarksSitOnTheBranchOfTheCurveAtTheirFrequency) {
  LoopMargins m;
  m.gain_crossovers = {{1.0, 30.0, 0.0833}, {0.1, 45.0, std::numeric_limits<double>::infinity()}};
  m.phase_crossovers = {{10.0, 20.0}, {0.0, -6.0}};
  const std::vector<NicholsMark> modes = {{"pitch1 3.16 Hz", std::sqrt(10.0), -10.0, -10.0},
                                          {"no gain", 2.0, -10.0, std::numeric_limits<double>::quiet_NaN()}};
  const NicholsMarkSet set = PlaceNicholsMarks(ThreePointCurve(), m, modes, 0.0);
  ASSERT_EQ(set.labels.size(), 5u);  // the NaN mark is left out
  EXPECT_EQ(set.labels[0].text, "PM 30.0 deg, DM 0.083 s @ 1 Hz");
  EXPECT_EQ(set.labels[0].phase_deg, -150.0);  // PM - 180, the curve at -200
  EXPECT_EQ(set.labels[0].gain_db, 0.0);
  EXPECT_EQ(set.labels[1].text, "PM 45.0 deg @ 0.1 Hz");  // no delay margin
  EXPECT_EQ(set.labels[1].phase_deg, -135.0);
  EXPECT_EQ(set.labels[2].text, "GM 20.00 dB @ 10 Hz");
  EXPECT_EQ(set.labels[2].phase_deg, -540.0);  // the curve at -560
  EXPECT_EQ(set.labels[2].gain_db, -20.0);
  EXPECT_EQ(set.labels[3].text, "GM -6.00 dB @ 0 Hz");
  EXPECT_EQ(set.labels[3].phase_deg, -180.0);  // the static crossover: the curve's first point, -90
  EXPECT_EQ(set.labels[3].gain_db, 6.0);
  EXPECT_EQ(set.labels[4].text, "pitch1 3.16 Hz");
  EXPECT_NEAR(set.labels[4].phase_deg, -370.0, 1e-9);  // -10 deg near the curve's -380 there
  EXPECT_EQ(set.gain_crossovers, (Rows{{-150.0, 0.0}, {-135.0, 0.0}}));
  EXPECT_EQ(set.phase_crossovers, (Rows{{-540.0, -20.0}, {-180.0, 6.0}}));
  ASSERT_EQ(set.modes.size(), 1u);
  EXPECT_EQ(set.modes[0][1], -10.0);

  // No curve phase: the branch nearest the mean phase given.
  const NicholsMarkSet none = PlaceNicholsMarks(BodeCurve{}, m, {}, -500.0);
  EXPECT_EQ(none.labels[0].phase_deg, -510.0);
  EXPECT_EQ(none.labels[3].phase_deg, -540.0);
}

// [-80, 80] dB, widened to 10 dB beyond every mark, out to a multiple of 10.
TEST(PlotSteps, NicholsGainAxisHoldsEveryMarkWithTenDbToSpare) {
  const NicholsGainAxis plain = NicholsGainAxisFor({});
  EXPECT_EQ(plain.floor_db, -80.0);
  EXPECT_EQ(plain.ceil_db, 80.0);
  const NicholsGainAxis inside = NicholsGainAxisFor({{"a", 0, -70.0}, {"b", 0, 70.0}});
  EXPECT_EQ(inside.floor_db, -80.0);
  EXPECT_EQ(inside.ceil_db, 80.0);
  const NicholsGainAxis wide = NicholsGainAxisFor({{"a", 0, -71.0}, {"b", 0, 75.0}});
  EXPECT_EQ(wide.floor_db, -90.0);
  EXPECT_EQ(wide.ceil_db, 90.0);
  EXPECT_EQ(NicholsGainAxisFor({{"deep", 0, -95.0}}).floor_db, -110.0);
}

// The ends beyond the axis go, keeping one row outside so the line reaches
// the edge; a dip below the floor in the middle stays.
TEST(PlotSteps, NicholsCurveIsCutWhereItsEndsLeaveTheGainAxis) {
  Rows rows;
  const std::vector<double> gains = {100, 95, 85, 50, 0, -50, -90, -100, -120};
  for (std::size_t i = 0; i < gains.size(); ++i) rows.push_back({-180.0, gains[i], 0.1 * (i + 1)});
  const NicholsCutCurve cut = CutNicholsCurve(rows, {});
  EXPECT_TRUE(cut.cut_low_f);
  EXPECT_TRUE(cut.cut_high_f);
  ASSERT_EQ(cut.rows.size(), 5u);
  EXPECT_EQ(cut.rows.front()[1], 85.0);
  EXPECT_EQ(cut.rows.back()[1], -90.0);

  const Rows dip = {{-90, 0, 1}, {-100, -90, 2}, {-110, -100, 3}, {-120, 0, 4}};
  const NicholsCutCurve whole = CutNicholsCurve(dip, {});
  EXPECT_FALSE(whole.cut_low_f);
  EXPECT_FALSE(whole.cut_high_f);
  EXPECT_EQ(whole.rows, dip);
}

TEST(PlotSteps, NicholsFrameHoldsCurveMarksAndCriticalPoints) {
  // -170 .. -100 deg, -50 .. 30 dB: no critical point inside, so the one
  // nearest the mean phase; pads 20 deg and 8 % of 80 dB.
  NicholsCutCurve curve;
  curve.rows = {{-170, 30, 0.1}, {-135, 0, 1}, {-100, -50, 10}};
  const NicholsFrame f = NicholsFrameFor(curve, {}, {}, -135.0);
  EXPECT_EQ(f.critical_points, (Rows{{-180.0, 0.0}}));
  EXPECT_DOUBLE_EQ(f.x_lo, -200.0);
  EXPECT_DOUBLE_EQ(f.x_hi, -80.0);
  EXPECT_DOUBLE_EQ(f.y_lo, -56.4);
  EXPECT_DOUBLE_EQ(f.y_hi, 36.4);

  // -600 .. 0 deg: the critical points -540 and -180 inside; a mark at 60 dB
  // widens the gain range; the cut high-frequency end ends on the floor.
  curve.rows = {{0, 20, 0.1}, {-600, -80, 10}};
  curve.cut_high_f = true;
  const NicholsFrame g = NicholsFrameFor(curve, {{"mode", -190.0, 60.0}}, {}, -300.0);
  EXPECT_EQ(g.critical_points, (Rows{{-540.0, 0.0}, {-180.0, 0.0}}));
  EXPECT_DOUBLE_EQ(g.x_lo, -648.0);  // 8 % of 600 deg
  EXPECT_DOUBLE_EQ(g.x_hi, 48.0);
  EXPECT_EQ(g.y_lo, -80.0);
  EXPECT_DOUBLE_EQ(g.y_hi, 60.0 + 0.08 * 140.0);
}

TEST(PlotSteps, NicholsVerdictNamesThePoleCounts) {
  LoopMargins m;
  m.closed_loop_stable = true;
  m.open_loop_unstable_poles = 1;
  m.nyquist_consistent = true;
  EXPECT_EQ(NicholsVerdict(m), "closed loop stable (0 closed-loop and 1 open-loop unstable poles)");
  m.closed_loop_stable = false;
  m.closed_loop_unstable_poles = 2;
  m.closed_loop_imaginary_axis_poles = 1;
  m.nyquist_consistent = false;
  EXPECT_EQ(NicholsVerdict(m), "closed loop UNSTABLE (2 closed-loop and 1 open-loop unstable poles; 1 closed-loop "
                               "within round-off of the axis); Nyquist count INCONSISTENT");
  m.closed_loop_unstable_poles = 0;
  m.nyquist_consistent = true;
  EXPECT_EQ(NicholsVerdict(m).rfind("closed loop marginal (0 closed-loop", 0), 0u);
}

// Span = max(real extent with 0, 2 max |Im|, 1e-3), padded 8 % each side;
// the imaginary half-range at least a quarter of the real range.
TEST(PlotSteps, PoleMapLinearAxesPadTheSpanOfThePoles) {
  const PoleMapLinearAxes a = PoleMapLinearAxesFor({{-2.0, 2.0}, {-2.0, -2.0}, {1.936, 0.0}});
  EXPECT_DOUBLE_EQ(a.x0, -2.32);  // span 4 (twice Im), pad 0.32
  EXPECT_DOUBLE_EQ(a.x1, 2.256);
  EXPECT_DOUBLE_EQ(a.y1, 2.32);
  const PoleMapLinearAxes far_left = PoleMapLinearAxesFor({{-100.0, 0.0}});
  EXPECT_DOUBLE_EQ(far_left.x0, -108.0);
  EXPECT_DOUBLE_EQ(far_left.x1, 8.0);
  EXPECT_DOUBLE_EQ(far_left.y1, 29.0);  // a quarter of 116
  const PoleMapLinearAxes origin = PoleMapLinearAxesFor({{0.0, 0.0}});
  EXPECT_DOUBLE_EQ(origin.x0, -8e-5);
  EXPECT_DOUBLE_EQ(origin.y1, 8e-5);
}

TEST(PlotSteps, DampingRaysAndTheirLabels) {
  const Rows rays = DampingRayRows({0.6}, 5.0);
  ASSERT_EQ(rays.size(), 6u);
  EXPECT_EQ(rays[0], (std::vector<double>{0.0, 0.0}));
  EXPECT_DOUBLE_EQ(rays[1][0], -3.0);
  EXPECT_NEAR(rays[1][1], 4.0, 1e-15);
  EXPECT_TRUE(rays[2].empty());
  EXPECT_NEAR(rays[4][1], -4.0, 1e-15);
  EXPECT_TRUE(rays[5].empty());

  // zeta 0.5 leaves the box [-2.32, ..] x [.., 2.32] through the top, zeta 0.9
  // through the left edge; the label 85 % of the way there.
  const PoleMapLinearAxes axes{-2.32, 2.256, 2.32};
  const auto [x5, y5] = DampingLabelPoint(0.5, axes, 100.0);
  EXPECT_NEAR(y5, 0.85 * 2.32, 1e-12);
  EXPECT_NEAR(x5, -0.85 * 2.32 / std::sqrt(3.0), 1e-12);
  const auto [x9, y9] = DampingLabelPoint(0.9, axes, 100.0);
  EXPECT_NEAR(x9, 0.85 * -2.32, 1e-12);
  EXPECT_NEAR(y9, 0.85 * 2.32 / 0.9 * std::sqrt(1 - 0.81), 1e-12);
  // A box right of the origin: the top or the far radius.
  const auto [xf, yf] = DampingLabelPoint(0.5, {1.0, 2.0, 1000.0}, 10.0);
  EXPECT_NEAR(xf, 0.85 * 10.0 * -0.5, 1e-12);
  EXPECT_NEAR(yf, 0.85 * 10.0 * std::sqrt(0.75), 1e-12);
}

TEST(PlotSteps, LogRadiusScaleSpansTheDecadesOfThePoles) {
  // A launcher's slow poles beside bending poles at 480 rad/s and an
  // integrator at 0: centre 1e-3 rad/s (the decade below 1.75e-3), out to 1e3.
  const std::vector<cd> launcher = {{0.0, 0.0},  {1.75e-3, 0.0}, {2e-3, 3e-2}, {2e-3, -3e-2},
                                    {-0.8, 0.0}, {-2.5, 480.0},  {-2.5, -480.0}};
  const LogRadiusScale s = LogRadiusScaleFor(launcher);
  EXPECT_EQ(s.centre_decade, -3);
  EXPECT_EQ(s.top_decade, 3);
  // At most 8 decades: 1e-9 .. 500 rad/s is centred at 1e-5.
  const LogRadiusScale wide = LogRadiusScaleFor({{-1e-9, 0.0}, {-500.0, 0.0}});
  EXPECT_EQ(wide.centre_decade, -5);
  EXPECT_EQ(wide.top_decade, 3);
  // One pole on a decade: one ring, out to the next decade.
  const LogRadiusScale one = LogRadiusScaleFor({{-1.0, 0.0}});
  EXPECT_EQ(one.centre_decade, 0);
  EXPECT_EQ(one.top_decade, 1);
}

TEST(PlotSteps, LogRadiusPointsAndRings) {
  int at_centre = 0;
  const Rows rows = LogRadiusRows({{0.0, 0.0}, {1e-3, 0.0}, {0.0, 10.0}, {-1.0, 0.0}}, 1e-3, &at_centre);
  EXPECT_EQ(at_centre, 2);  // |s| <= r_centre
  ASSERT_EQ(rows.size(), 4u);
  EXPECT_EQ(rows[0], (std::vector<double>{0.0, 0.0}));
  EXPECT_EQ(rows[1], (std::vector<double>{0.0, 0.0}));
  EXPECT_NEAR(rows[2][0], 0.0, 1e-15);  // 4 decades out, straight up
  EXPECT_NEAR(rows[2][1], 4.0, 1e-14);
  EXPECT_NEAR(rows[3][0], -3.0, 1e-14);  // 3 decades out, to the left
  EXPECT_NEAR(rows[3][1], 0.0, 1e-15);

  const Rows rings = DecadeRingRows(2);
  ASSERT_EQ(rings.size(), 2u * 182u);  // 181 points and a break per ring
  EXPECT_EQ(rings[0], (std::vector<double>{1.0, 0.0}));
  EXPECT_NEAR(rings[90][0], -1.0, 1e-15);
  EXPECT_NEAR(rings[180][0], 1.0, 1e-15);
  EXPECT_NEAR(rings[180][1], 0.0, 1e-15);
  EXPECT_TRUE(rings[181].empty());
  EXPECT_EQ(rings[182], (std::vector<double>{2.0, 0.0}));
}

}  // namespace
}  // namespace lvlin
