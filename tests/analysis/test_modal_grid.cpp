// Modal frequency grids: every lightly damped peak of a reported response is
// sampled within 0.1 dB of its true height, on synthetic modes with known
// poles and on the lift-off model's report (cases/liftoff.toml), where the
// plain 400-point log grid drew the 24.4 Hz peak of piston1.cmd ->
// piston2.force 3.4 dB low.
#include "analysis/modal_grid.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include <Eigen/Eigenvalues>

#include "app/case_file.h"
#include "app/run_case.h"
#include "models/case_loader.h"
#include "tests/analysis/lti_builders.h"

namespace lvlin {
namespace {

using testing::cd;
constexpr double kTwoPi = 2.0 * std::numbers::pi;

double Db(cd g) { return 20.0 * std::log10(std::abs(g)); }

/// The largest |G| in dB on [f_lo, f_hi] Hz: a scan of 400 points, then a
/// golden-section search in log f around the best of them (a peak is
/// unimodal within one scan step when the scan step is below its width).
template <class Gain>
std::pair<double, double> TruePeakDb(const Gain& gain_db, double f_lo, double f_hi) {
  constexpr int kScan = 400;
  double best_f = f_lo, best = -INFINITY;
  for (int i = 0; i <= kScan; ++i) {
    const double f = f_lo * std::pow(f_hi / f_lo, static_cast<double>(i) / kScan);
    const double g = gain_db(f);
    if (g > best) best = g, best_f = f;
  }
  const double step = std::pow(f_hi / f_lo, 1.0 / kScan);
  double a = std::log(best_f / step), b = std::log(best_f * step);
  const double r = (std::sqrt(5.0) - 1.0) / 2.0;
  for (int it = 0; it < 100; ++it) {
    const double c = b - r * (b - a), d = a + r * (b - a);
    if (gain_db(std::exp(c)) > gain_db(std::exp(d))) b = d;
    else a = c;
  }
  const double f = std::exp(0.5 * (a + b));
  const double g = gain_db(f);
  return g > best ? std::make_pair(f, g) : std::make_pair(best_f, best);
}

/// Worst shortfall (true peak - largest sampled gain near it) over the
/// peaks of `curve` near the lightly damped modes of `eigenvalues`: for each
/// mode with 0 < zeta < 0.2 inside the grid, the true peak is searched over
/// w_d +- 3 h (h = |Re lambda|); an interior maximum is a peak, and the
/// curve's samples within 0.5 h of it must reach it.
struct Shortfall {
  double worst_db = 0.0;
  double at_hz = 0.0;
  int peaks = 0;
};
template <class Gain>
Shortfall WorstPeakShortfall(const BodeCurve& curve, const Gain& gain_db,
                             const std::vector<cd>& eigenvalues) {
  Shortfall s;
  const double f_lo = curve.freq_hz.front(), f_hi = curve.freq_hz.back();
  for (const cd& l : eigenvalues) {
    const double zeta = -l.real() / std::abs(l);
    if (!(l.imag() > 0.0 && zeta > 0.0 && zeta < 0.2)) continue;
    const double h = -l.real();
    const double a = (l.imag() - 3.0 * h) / kTwoPi, b = (l.imag() + 3.0 * h) / kTwoPi;
    if (a <= f_lo || b >= f_hi) continue;
    const auto [f_peak, peak_db] = TruePeakDb(gain_db, a, b);
    if (f_peak < a * 1.0001 || f_peak > b / 1.0001) continue;  // no interior peak here
    ++s.peaks;
    double sampled = -INFINITY;
    for (std::size_t i = 0; i < curve.freq_hz.size(); ++i)
      if (std::abs(curve.freq_hz[i] - f_peak) * kTwoPi <= 0.5 * h)
        sampled = std::max(sampled, curve.mag_db[i]);
    if (peak_db - sampled > s.worst_db) {
      s.worst_db = peak_db - sampled;
      s.at_hz = f_peak;
    }
  }
  return s;
}

std::vector<cd> EigenvaluesOf(const LinearModel& m) {
  const Eigen::VectorXcd l = Eigen::EigenSolver<Eigen::MatrixXd>(m.A, false).eigenvalues();
  return {l.data(), l.data() + l.size()};
}

/// Five modes, zeta 0.0005 to 0.05, in modal form: x = (q, q'),
/// q'' + 2 zeta w q' + w^2 q = b u, y = sum c q. Mode 3 sits 2% above mode 2
/// with a residue of opposite sign (a near pole-zero cancellation, whose
/// peak is off the modal frequency).
LinearModel LightlyDampedModes() {
  const std::vector<double> f_hz = {0.73, 4.5, 4.59, 24.41, 130.0};
  const std::vector<double> zeta = {0.02, 0.005, 0.003, 0.0005, 0.05};
  const std::vector<double> residue = {1.0, 0.5, -0.4, 0.05, 3.0};
  const int k = static_cast<int>(f_hz.size());
  LinearModel m;
  m.A = Eigen::MatrixXd::Zero(2 * k, 2 * k);
  m.B = Eigen::MatrixXd::Zero(2 * k, 1);
  m.C = Eigen::MatrixXd::Zero(1, 2 * k);
  m.D = Eigen::MatrixXd::Zero(1, 1);
  for (int i = 0; i < k; ++i) {
    const double w = kTwoPi * f_hz[static_cast<std::size_t>(i)];
    m.A(2 * i, 2 * i + 1) = 1.0;
    m.A(2 * i + 1, 2 * i) = -w * w;
    m.A(2 * i + 1, 2 * i + 1) = -2.0 * zeta[static_cast<std::size_t>(i)] * w;
    m.B(2 * i + 1, 0) = w * w;
    m.C(0, 2 * i) = residue[static_cast<std::size_t>(i)];
  }
  return testing::Named(m);
}

TEST(ModalGrid, AppendsEvenlySpacedPointsAroundTheDampedFrequency) {
  std::vector<double> grid;
  AppendModalFrequencies({-0.5, 100.0}, 1.0, 1000.0, 5, 2.0, false, grid);
  ASSERT_EQ(grid.size(), 5u);
  const std::vector<double> expected = {99.0, 99.5, 100.0, 100.5, 101.0};
  for (std::size_t i = 0; i < 5; ++i) EXPECT_DOUBLE_EQ(grid[i], expected[i]);
  // The lower conjugate and real poles add nothing; a pole on the axis
  // loses its centre; points outside (w_lo, w_hi) are dropped.
  grid.clear();
  AppendModalFrequencies({-0.5, -100.0}, 1.0, 1000.0, 5, 2.0, false, grid);
  AppendModalFrequencies({-3.0, 0.0}, 1.0, 1000.0, 5, 2.0, false, grid);
  EXPECT_TRUE(grid.empty());
  AppendModalFrequencies({0.0, 100.0}, 1.0, 1000.0, 5, 2.0, true, grid);
  EXPECT_EQ(grid.size(), 4u);
  EXPECT_EQ(std::count(grid.begin(), grid.end(), 100.0), 0);
  grid.clear();
  AppendModalFrequencies({-0.5, 100.0}, 1.0, 100.2, 5, 2.0, false, grid);
  EXPECT_EQ(grid, (std::vector<double>{99.0, 99.5, 100.0}));
}

TEST(ModalGrid, OptionsValidateThemselves) {
  ModalGridOptions o;
  o.points_per_mode = 0;
  EXPECT_NE(o.Validate(), "");
  o = {};
  o.mode_halfwidths = 0.0;
  EXPECT_THROW(ModalResponseGridHz({0.1, 10.0, 10}, {}, o), std::invalid_argument);
  o = {};
  o.max_log_step_halfwidths = -1.0;
  EXPECT_NE(o.Validate(), "");
  EXPECT_THROW(ModalResponseGridHz({10.0, 1.0, 10}, {}), std::invalid_argument);
}

TEST(ModalGrid, LeavesTheLogGridAloneWhereItResolvesTheModes) {
  // zeta = 0.5 at 10.3 Hz: the 80-per-decade log step (2.9%) is 0.06 h.
  const FrequencyGridSpec spec{0.01, 1000.0, 401};
  const double w = kTwoPi * 10.3;
  const std::vector<cd> heavy = {{-0.5 * w, w * std::sqrt(0.75)}, {-0.5 * w, -w * std::sqrt(0.75)}};
  EXPECT_EQ(ModalResponseGridHz(spec, heavy), LogGridHz(spec));
  // zeta = 0.001: 23 points added (11 over +-1 h, 6 a side out to 8 h),
  // sorted and inside the range.
  const std::vector<cd> light = {{-0.001 * w, w}, {-0.001 * w, -w}};
  const std::vector<double> g = ModalResponseGridHz(spec, light);
  EXPECT_EQ(g.size(), 401u + 23u);
  EXPECT_TRUE(std::is_sorted(g.begin(), g.end()));
  EXPECT_EQ(g.front(), 0.01);
  EXPECT_EQ(g.back(), 1000.0);
}

TEST(ModalGrid, SyntheticLightlyDampedPeaksWithinATenthOfADecibel) {
  const LinearModel m = LightlyDampedModes();
  const std::vector<cd> eig = EigenvaluesOf(m);
  const FrequencyResponseEvaluator ev(m);
  auto gain_db = [&](double f) { return Db(ev.Evaluate({.input = 0, .output = 0}, kTwoPi * f)); };
  const FrequencyGridSpec spec{0.01, 1000.0, 400};
  const BodeCurve modal = ComputeBodes(m, {{0, 0}}, ModalResponseGridHz(spec, eig)).front();
  const Shortfall s = WorstPeakShortfall(modal, gain_db, eig);
  EXPECT_EQ(s.peaks, 5);
  EXPECT_LT(s.worst_db, 0.1) << "at " << s.at_hz << " Hz";
  // The plain log grid misses them by decibels (some it never samples within
  // half a half-width): the test can tell.
  const BodeCurve plain = ComputeBodes(m, {{0, 0}}, LogGridHz(spec)).front();
  EXPECT_GT(WorstPeakShortfall(plain, gain_db, eig).worst_db, 3.0);
}

TEST(ModalGrid, LiftoffReportResolvesEveryPeak) {
  const CaseFile liftoff = LoadCaseFile(std::string(LVLIN_SOURCE_DIR) + "/cases/liftoff.toml");
  const RunCaseResult r = RunCase(liftoff.vehicle, liftoff.analysis);
  const LinearModel& m = r.main.model;
  const std::vector<cd> eig = EigenvaluesOf(m);
  const FrequencyResponseEvaluator ev(m);
  ASSERT_EQ(r.report.bode.size(), 2u);
  int peaks = 0;
  for (const BodeCurve& c : r.report.bode) {
    const auto in = std::find(m.input_names.begin(), m.input_names.end(), c.input) - m.input_names.begin();
    const auto out = std::find(m.output_names.begin(), m.output_names.end(), c.output) - m.output_names.begin();
    auto gain_db = [&](double f) {
      return Db(ev.Evaluate({.input = static_cast<int>(in), .output = static_cast<int>(out)}, kTwoPi * f));
    };
    const Shortfall s = WorstPeakShortfall(c, gain_db, eig);
    peaks += s.peaks;
    EXPECT_LT(s.worst_db, 0.1) << c.input << " -> " << c.output << " at " << s.at_hz << " Hz";
    if (c.output != "piston2.force") continue;
    // The third bending mode's peak, 6.07 dB at 24.41 Hz with the case's
    // proportional-integral TVC loops (4.15 dB with the proportional loops of
    // earlier releases, drawn at 0.80 dB by the 400-point log grid alone).
    double near = -INFINITY;
    for (std::size_t i = 0; i < c.freq_hz.size(); ++i)
      if (c.freq_hz[i] > 24.0 && c.freq_hz[i] < 24.8) near = std::max(near, c.mag_db[i]);
    const auto [f_peak, peak_db] = TruePeakDb(gain_db, 24.0, 24.8);
    EXPECT_NEAR(f_peak, 24.41, 0.01);
    EXPECT_NEAR(peak_db, 6.07, 0.01);
    EXPECT_LT(peak_db - near, 0.1);
  }
  EXPECT_GE(peaks, 6);
}

}  // namespace
}  // namespace lvlin
