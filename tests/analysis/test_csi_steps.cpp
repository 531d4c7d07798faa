// The steps of AnalyzeCsi one by one (analysis/csi_steps.h) on loops given
// in closed form as functions of frequency: the mode windows and their grid
// size, the scan's peak and phase distance, the golden-section peak, the
// crossovers a window takes from margins.h, the classification's sentences,
// the rigid-body checks and the violation lines.

#include "analysis/csi_steps.h"

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <numbers>
#include <vector>

namespace lvlin {
namespace {

using namespace csi_steps;
using cd = std::complex<double>;
constexpr double kDeg = std::numbers::pi / 180.0;

TEST(CsiSteps, PhaseDistanceIsTheWrappedDistanceFromMinus180) {
  EXPECT_NEAR(PhaseDistanceDeg(std::polar(2.0, -150.0 * kDeg)), 30.0, 1e-12);
  EXPECT_NEAR(PhaseDistanceDeg(std::polar(0.5, 170.0 * kDeg)), 10.0, 1e-12);
  EXPECT_EQ(PhaseDistanceDeg(cd(-1.0, 0.0)), 0.0);
  EXPECT_EQ(PhaseDistanceDeg(cd(3.0, 0.0)), 180.0);
  EXPECT_NEAR(PhaseDeg(cd(0.0, -1.0)), -90.0, 1e-12);
}

// +-25 % around the mode, cut at the geometric mean with each neighbour; a
// neighbour within 1e-9 of the mode is the mode itself.
TEST(CsiSteps, ModeWindowsMeetAtTheGeometricMeanOfNeighbours) {
  const FrequencyWindow alone = ModeWindow(5.0, {5.0}, 1.25);
  EXPECT_DOUBLE_EQ(alone.lo_hz, 4.0);
  EXPECT_DOUBLE_EQ(alone.hi_hz, 6.25);
  const FrequencyWindow between = ModeWindow(5.0, {6.0, 5.0, 2.0}, 1.25);
  EXPECT_DOUBLE_EQ(between.lo_hz, 4.0);  // sqrt(2 * 5) = 3.16 is further out
  EXPECT_DOUBLE_EQ(between.hi_hz, std::sqrt(30.0));  // 5.477 Hz
  const FrequencyWindow same = ModeWindow(5.0, {5.0 * (1 + 1e-10)}, 1.25);
  EXPECT_DOUBLE_EQ(same.hi_hz, 6.25);

  const std::vector<CsiMode> modes = {{"pitch1", 5.0, 0.005}, {"pitch2", 6.0, 0.005}};
  EXPECT_TRUE(InAnyModeWindow(5.5, modes, 1.25));   // pitch2's window starts at 5.477
  EXPECT_TRUE(InAnyModeWindow(7.5, modes, 1.25));   // pitch2's upper end, included
  EXPECT_FALSE(InAnyModeWindow(7.6, modes, 1.25));
  EXPECT_FALSE(InAnyModeWindow(3.9, modes, 1.25));
}

// ceil(span / step) + 1 with step = min(max_log_step, max(zeta, 1e-4) / 5),
// clamped to [3, 40001]; span = ln(6.25 / 4) = 0.4463.
TEST(CsiSteps, GridPointsResolveTheHalfPowerBand) {
  const FrequencyWindow w{4.0, 6.25};
  EXPECT_EQ(WindowGridPoints(w, 0.005, 2e-3), 448);    // step 1e-3
  EXPECT_EQ(WindowGridPoints(w, 0.05, 2e-3), 225);     // step 2e-3 (the cap)
  EXPECT_EQ(WindowGridPoints(w, 0.0, 2e-3), 22316);    // damping floor 1e-4: step 2e-5
  EXPECT_EQ(WindowGridPoints({1.0, 1000.0}, 0.0, 2e-3), 40001);
  EXPECT_EQ(WindowGridPoints({5.0, 5.000001}, 0.005, 2e-3), 3);
}

// |L| = 2 (+6 dB) from 5.5 Hz up, 0.1 (-20 dB) below; arg L = -180 deg +
// 40 ln(f / 5 Hz) deg: the phase distance above -6 dB is
// smallest at the first sample at or above 5.5 Hz, 40 ln(1.1) = 3.81 deg.
TEST(CsiSteps, ScanFindsThePeakAndThePhaseDistanceAboveTheAttenuation) {
  const LoopAtHz loop = [](double f) {
    return std::polar(f >= 5.5 ? 2.0 : 0.1, (-180.0 + 40.0 * std::log(f / 5.0)) * kDeg);
  };
  const FrequencyWindow w{4.0, 6.25};
  const WindowScan scan = ScanWindow(loop, w, 448, 6.0);
  ASSERT_EQ(scan.ln_f.size(), 448u);
  EXPECT_EQ(scan.ln_f.front(), std::log(4.0));
  EXPECT_NEAR(scan.ln_f.back(), std::log(6.25), 1e-15);
  // The first sample of the plateau: ln(5.5 / 4) / span * 447 = 318.96.
  EXPECT_EQ(scan.peak_index, 319);
  EXPECT_FALSE(scan.PeakOnEdge());
  EXPECT_NEAR(scan.phase_distance_freq_hz, 5.5, 5.5 * 1e-3);  // within one grid step
  EXPECT_GE(scan.phase_distance_freq_hz, 5.5);
  EXPECT_NEAR(scan.phase_distance_deg, 40.0 * std::log(1.1), 40.0 * 1e-3);

  // Nothing above -25 dB: no phase distance; a rising gain peaks on the edge.
  const WindowScan low = ScanWindow([](double f) { return cd(0.01 * f, 0.0); }, w, 448, 6.0);
  EXPECT_EQ(low.phase_distance_deg, std::numeric_limits<double>::infinity());
  EXPECT_EQ(low.phase_distance_freq_hz, 0.0);
  EXPECT_EQ(low.peak_index, 447);
  EXPECT_TRUE(low.PeakOnEdge());
}

// A smooth peak at 5.2 Hz (a Lorentzian in ln f, 1 % wide) is found to
// 1e-8 relative; a single-sample spike (flat elsewhere) keeps the sample.
TEST(CsiSteps, GoldenSectionRefinesThePeakBetweenItsNeighbours) {
  const FrequencyWindow w{4.0, 6.25};
  const LoopAtHz smooth = [](double f) {
    const double x = (std::log(f) - std::log(5.2)) / 0.01;
    return cd(1.0 / (1.0 + x * x), 0.0);
  };
  const WindowScan scan = ScanWindow(smooth, w, 448, 6.0);
  const WindowPeak peak = RefinePeak(smooth, scan);
  EXPECT_NEAR(std::exp(peak.ln_f), 5.2, 5.2 * 1e-8);
  EXPECT_NEAR(std::abs(peak.l), 1.0, 1e-12);
  EXPECT_GT(std::abs(peak.l), scan.gain[static_cast<std::size_t>(scan.peak_index)]);

  const double spike_hz = std::exp(std::log(4.0) + std::log(6.25 / 4.0) * 200 / 447);
  const LoopAtHz spike = [&](double f) { return cd(f == spike_hz ? 1.0 : 0.5, 0.0); };
  const WindowScan spiky = ScanWindow(spike, w, 448, 6.0);
  ASSERT_EQ(spiky.peak_index, 200);
  const WindowPeak kept = RefinePeak(spike, spiky);
  EXPECT_EQ(kept.ln_f, spiky.ln_f[200]);
  EXPECT_EQ(kept.l, cd(1.0, 0.0));
}

// Only crossovers inside [4, 6.25] Hz count; a gain crossover lowers the
// distance to its |PM|, a phase crossover above -6 dB sets it to 0.
TEST(CsiSteps, WindowCrossoversCanOnlyLowerThePhaseDistance) {
  LoopMargins m;
  m.gain_crossovers = {{3.0, 10.0, 0.1}, {4.5, -35.0, 0.2}, {6.0, 40.0, 0.1}};
  m.phase_crossovers = {{5.8, 10.0}, {7.0, 1.0}};
  CsiModeResult r;
  r.window_lo_hz = 4.0;
  r.window_hi_hz = 6.25;
  r.phase_distance_deg = 50.0;
  r.phase_distance_freq_hz = 5.1;
  AddWindowCrossovers(m, 6.0, r);
  ASSERT_EQ(r.gain_crossovers.size(), 2u);
  EXPECT_EQ(r.gain_crossovers[0].freq_hz, 4.5);
  EXPECT_EQ(r.gain_crossovers[1].freq_hz, 6.0);
  ASSERT_EQ(r.phase_crossovers.size(), 1u);  // GM 10 dB: -10 dB is below -6, no change
  EXPECT_EQ(r.phase_distance_deg, 35.0);
  EXPECT_EQ(r.phase_distance_freq_hz, 4.5);

  m.phase_crossovers.push_back({5.5, 3.0});  // -3 dB at -180 deg: right on the point
  CsiModeResult on;
  on.window_lo_hz = 4.0;
  on.window_hi_hz = 6.25;
  AddWindowCrossovers(m, 6.0, on);
  EXPECT_EQ(on.phase_distance_deg, 0.0);
  EXPECT_EQ(on.phase_distance_freq_hz, 5.5);
}

TEST(CsiSteps, ClassificationQuotesTheDecidingNumbers) {
  const CsiCriteria criteria;  // 6 dB attenuation, 30 deg
  CsiModeResult r;
  r.peak_gain_db = -6.0;  // at the attenuation: gain-stabilised
  r.peak_freq_hz = 5.0;
  ClassifyMode(criteria, r);
  EXPECT_EQ(r.classification, CsiClass::kGainStabilised);
  EXPECT_TRUE(r.pass);
  EXPECT_EQ(r.reason, "peak -6.0 dB at 5.000 Hz is at or below -6.0 dB");

  r.peak_gain_db = 2.5;
  r.peak_freq_hz = 12.5;
  r.phase_distance_deg = 30.0;  // at the criterion: phase-stabilised
  ClassifyMode(criteria, r);
  EXPECT_EQ(r.classification, CsiClass::kPhaseStabilised);
  EXPECT_TRUE(r.pass);
  EXPECT_EQ(r.reason, "peak +2.5 dB at 12.50 Hz is above -6.0 dB; there the phase stays 30.0 deg or more "
                      "from -180 deg (needs 30.0 deg)");

  r.peak_gain_db = -3.0;
  r.peak_freq_hz = 5.0;
  r.phase_distance_deg = 10.4;
  r.phase_distance_freq_hz = 5.1;
  ClassifyMode(criteria, r);
  EXPECT_EQ(r.classification, CsiClass::kViolation);
  EXPECT_FALSE(r.pass);
  EXPECT_EQ(r.reason, "peak -3.0 dB at 5.000 Hz is above -6.0 dB and the phase comes within 10.4 deg of -180 deg "
                      "at 5.100 Hz (phase stabilisation needs 30.0 deg)");
}

// Crossovers outside the 5 Hz window, sorted by frequency (a gain crossover
// before a phase crossover at the same frequency), each against its own
// criterion; the violation lines name the criterion and who set it.
TEST(CsiSteps, RigidChecksAndViolationLines) {
  CsiReport rep;
  rep.criteria.Set("rigid_phase_margin_deg", 35.0);
  rep.margins.gain_crossovers = {{0.5, 40.0, 0.2}, {5.0, 20.0, 0.01}, {2.0, -25.0, 0.1}};
  rep.margins.phase_crossovers = {{0.0, -8.0}, {3.0, 4.0}, {2.0, 12.0}};
  const std::vector<CsiMode> modes = {{"pitch1", 5.0, 0.005}};
  rep.rigid = RigidBodyChecks(rep.margins, modes, rep.criteria, 1.25);
  ASSERT_EQ(rep.rigid.size(), 5u);  // the 5 Hz gain crossover is the mode's
  const std::vector<std::string> kinds = {"gain margin (low frequency, aerodynamic)", "phase margin", "phase margin",
                                          "gain margin (high frequency)", "gain margin (high frequency)"};
  const std::vector<double> freqs = {0.0, 0.5, 2.0, 2.0, 3.0}, values = {8.0, 40.0, 25.0, 12.0, 4.0},
                            criteria = {6.0, 35.0, 35.0, 6.0, 6.0};
  const std::vector<bool> pass = {true, true, false, true, false};
  for (std::size_t i = 0; i < 5; ++i) {
    EXPECT_EQ(rep.rigid[i].kind, kinds[i]) << i;
    EXPECT_EQ(rep.rigid[i].freq_hz, freqs[i]) << i;
    EXPECT_EQ(rep.rigid[i].value, values[i]) << i;
    EXPECT_EQ(rep.rigid[i].criterion, criteria[i]) << i;
    EXPECT_EQ(rep.rigid[i].pass, pass[i]) << i;
  }

  CsiModeResult failed;
  failed.name = "pitch1";
  failed.mode_freq_hz = 5.0;
  failed.reason = "peak -3.0 dB at 5.000 Hz is above -6.0 dB";
  failed.pass = false;
  rep.modes = {failed};
  rep.margins.closed_loop_unstable_poles = 1;
  rep.closed_loop_stable = false;
  const std::vector<std::string> expected = {
      "bending mode 'pitch1' (5.000 Hz): peak -3.0 dB at 5.000 Hz is above -6.0 dB; criteria 6 dB (lvlin default) "
      "attenuation, 30 deg (lvlin default) phase",
      "rigid body phase margin 25.0 deg at 2.000 Hz is below 35 deg (case)",
      "rigid body gain margin (high frequency) 4.00 dB at 3.000 Hz is below 6 dB (lvlin default)",
      "closed loop not stable: 1 poles in the right half plane, 0 within round-off of the imaginary axis"};
  EXPECT_EQ(CsiViolations(rep), expected);
}

}  // namespace
}  // namespace lvlin
