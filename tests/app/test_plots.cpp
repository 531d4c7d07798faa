// Plots: files written and complete when the call returns, legends and
// labels present, and a missing or failing gnuplot gives warnings only.
#include "app/plots.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <numbers>

#include "tests/analysis/pitch_loop_example.h"
#include "tests/utilities/run_lvlin.h"

namespace lvlin {
namespace {

namespace fs = std::filesystem;
using lvlin::testing::FreshTempDir;
using lvlin::testing::ReadText;

/// The example loop L on a log grid, from its closed form.
BodeCurve ExampleLoopCurve() {
  BodeCurve c;
  c.input = "actuator.cmd";
  c.output = "gnc.feedback";
  double previous = 0.0;
  for (int i = 0; i < 400; ++i) {
    const double f = 0.01 * std::pow(1e5, i / 399.0);
    const std::complex<double> l = example::PitchLoopL(2.0 * std::numbers::pi * f);
    double phase = std::arg(l) * 180.0 / std::numbers::pi;
    if (i > 0) phase += 360.0 * std::round((previous - phase) / 360.0);
    previous = phase;
    c.freq_hz.push_back(f);
    c.mag_db.push_back(20.0 * std::log10(std::abs(l)));
    c.phase_deg.push_back(phase);
    c.response.push_back(l);
  }
  return c;
}

LoopMargins ExampleMargins() {
  LoopMargins m;
  m.input = "actuator.cmd";
  m.output = "gnc.feedback";
  m.gain_crossovers = {{0.52576, 36.682, 0.1938}};
  m.phase_crossovers = {{0.0, -7.681}, {3.8577, 22.99}};
  m.closed_loop_stable = true;
  m.open_loop_unstable_poles = 1;
  m.closed_loop_unstable_poles = 0;
  m.nyquist_consistent = true;
  return m;
}

/// Occurrences of `what` in `text`.
std::size_t Count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (auto p = text.find(what); p != std::string::npos; p = text.find(what, p + 1)) ++n;
  return n;
}

bool IsPng(const fs::path& p) { return ReadText(p).rfind("\x89PNG\r\n\x1a\n", 0) == 0; }

class PlotsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!FindGnuplot()) GTEST_SKIP() << "gnuplot not on PATH";
  }
};

TEST_F(PlotsTest, BodeWritesPngAndSvgWithLegends) {
  const fs::path dir = FreshTempDir("plots_bode");
  BodeCurve zero;  // structurally zero: only in the legend
  zero.input = "wind.alpha";
  zero.output = "nozzle.pitch";
  zero.freq_hz = {0.1, 1.0};
  zero.mag_db = {-INFINITY, -INFINITY};
  zero.phase_deg = {0.0, 0.0};
  const PlotResult r = PlotBode({ExampleLoopCurve(), zero}, "Bode test", dir / "bode");
  ASSERT_EQ(r.files.size(), 2u);
  EXPECT_EQ(r.files[0], dir / "bode.png");
  EXPECT_EQ(r.files[1], dir / "bode.svg");
  EXPECT_TRUE(IsPng(r.files[0]));
  const std::string svg = ReadText(r.files[1]);
  EXPECT_NE(svg.find("</svg>"), std::string::npos) << "SVG incomplete when PlotBode returned";
  EXPECT_NE(svg.find("actuator.cmd -> gnc.feedback"), std::string::npos);
  EXPECT_NE(svg.find("Gain (dB)"), std::string::npos);
  EXPECT_NE(svg.find("Phase (deg)"), std::string::npos);
  EXPECT_NE(svg.find("Frequency (Hz)"), std::string::npos);
  EXPECT_TRUE(r.warnings.empty());
  EXPECT_NE(svg.find("wind.alpha -> nozzle.pitch: no finite gain (zero), not drawn"),
            std::string::npos);
  EXPECT_FALSE(fs::exists(dir / "bode.gnuplot.log"));
}

TEST_F(PlotsTest, NicholsMarksCriticalPointAndEveryCrossing) {
  const fs::path dir = FreshTempDir("plots_nichols");
  const PlotResult r =
      PlotNichols(ExampleLoopCurve(), ExampleMargins(), "Nichols test", dir / "nichols");
  ASSERT_EQ(r.files.size(), 2u) << (r.warnings.empty() ? "" : r.warnings[0]);
  EXPECT_TRUE(r.warnings.empty());
  const std::string svg = ReadText(dir / "nichols.svg");
  EXPECT_NE(svg.find("Open-loop phase (deg)"), std::string::npos);
  EXPECT_NE(svg.find("Open-loop gain (dB)"), std::string::npos);
  EXPECT_NE(svg.find("critical point (-180 + k*360 deg, 0 dB)"), std::string::npos);
  EXPECT_NE(svg.find("PM 36.7 deg, DM 0.194 s @ 0.526 Hz"), std::string::npos);
  EXPECT_NE(svg.find("GM -7.68 dB @ 0 Hz"), std::string::npos);
  EXPECT_NE(svg.find("GM 22.99 dB @ 3.86 Hz"), std::string::npos);
  EXPECT_NE(svg.find("closed loop stable (0 closed-loop and 1 open-loop unstable poles)"),
            std::string::npos);
}

// Labels that used to sit on each other (a bending-mode peak next to a
// phase crossover, three gain crossovers within 40 deg) are placed apart;
// the title is the caller's; a curve rolling off towards -300 dB ends at
// the bottom of the gain axis with a label saying where it went.
TEST_F(PlotsTest, NicholsLabelsStayApartAndTheRollOffIsLabelled) {
  const fs::path dir = FreshTempDir("plots_nichols_crowded");
  BodeCurve loop = ExampleLoopCurve();
  for (int i = 1; i <= 50; ++i) {  // 1 kHz to 100 kHz, down to about -300 dB
    loop.freq_hz.push_back(1000.0 * std::pow(100.0, i / 50.0));
    loop.mag_db.push_back(loop.mag_db.back() - 5.0);
    loop.phase_deg.push_back(loop.phase_deg.back() - 1.0);
    loop.response.push_back(loop.response.back() * 0.5);
  }
  LoopMargins m = ExampleMargins();
  m.gain_crossovers.push_back({0.61, 30.1, 0.137});
  m.gain_crossovers.push_back({0.70, 22.4, 0.089});
  m.phase_crossovers.push_back({3.95, 21.8});
  const std::vector<NicholsMark> marks = {{"pitch2 FAIL 3.9 Hz", 3.9, -180.5, -21.0},
                                          {"pitch3 4.1 Hz", 4.1, -182.0, -23.5}};
  const PlotResult r = PlotNichols(loop, m, "Nichols: loop of model_gnc.pitch", dir / "nichols", {},
                                   {{"rigid", -210.0, -150.0, -6.0, 6.0}}, marks);
  ASSERT_EQ(r.files.size(), 2u) << (r.warnings.empty() ? "" : r.warnings[0]);
  EXPECT_TRUE(r.warnings.empty()) << r.warnings[0];
  const std::string svg = ReadText(dir / "nichols.svg");
  EXPECT_EQ(Count(svg, "Nichols: loop of model_gnc.pitch"), 1u);
  for (const char* label : {"GM 22.99 dB @ 3.86 Hz", "GM 21.80 dB @ 3.95 Hz", "pitch2 FAIL 3.9 Hz",
                            "pitch3 4.1 Hz", "PM 30.1 deg, DM 0.137 s @ 0.61 Hz", "rigid zone"})
    EXPECT_EQ(Count(svg, label), 1u) << label;
  EXPECT_NE(svg.find("below -80 dB above "), std::string::npos);
}

TEST_F(PlotsTest, PoleMapLabelsAxesInRadPerSecond) {
  const fs::path dir = FreshTempDir("plots_poles");
  std::vector<EigenEntry> eigen(3);
  eigen[0].value = {-2.0, 2.0};
  eigen[0].stable = true;
  eigen[0].side = PoleSide::kStable;
  eigen[1].value = {-2.0, -2.0};
  eigen[1].stable = true;
  eigen[1].side = PoleSide::kStable;
  eigen[2].value = {1.936, 0.0};
  eigen[2].stable = false;
  eigen[2].side = PoleSide::kUnstable;
  const PlotResult r = PlotPoleMap(eigen, "Poles test", dir / "poles");
  ASSERT_EQ(r.files.size(), 2u);
  const std::string svg = ReadText(dir / "poles.svg");
  EXPECT_NE(svg.find("Real part (rad/s)"), std::string::npos);
  EXPECT_NE(svg.find("Imaginary part (rad/s)"), std::string::npos);
  EXPECT_NE(svg.find("unstable poles (1)"), std::string::npos);
  EXPECT_NE(svg.find("stable poles (2)"), std::string::npos);
}

// The slow region of a launcher (rigid-body drift, gravity-gradient and
// aerodynamic poles, 1e-3 to 1 rad/s) beside bending and actuator poles at
// hundreds of rad/s: a log-radius panel beside the linear one gives each
// decade a ring; poles at the origin are counted at its centre.
TEST_F(PlotsTest, PoleMapHasALogRadiusPanelForTheSlowPoles) {
  const fs::path dir = FreshTempDir("plots_poles_log");
  std::vector<EigenEntry> eigen;
  auto add = [&](std::complex<double> v, bool stable, PoleSide side = PoleSide::kUnstable) {
    EigenEntry e;
    e.value = v;
    e.stable = stable;
    e.side = stable ? PoleSide::kStable : side;
    eigen.push_back(e);
  };
  add({0.0, 0.0}, false, PoleSide::kNearAxis);  // a rigid-body integrator: its own mark
  add({1.75e-3, 0.0}, false);
  add({2e-3, 3e-2}, false);
  add({2e-3, -3e-2}, false);
  add({-0.8, 0.0}, true);
  add({-2.5, 480.0}, true);
  add({-2.5, -480.0}, true);
  const PlotResult r = PlotPoleMap(eigen, "Poles test", dir / "poles");
  ASSERT_EQ(r.files.size(), 2u) << (r.warnings.empty() ? "" : r.warnings[0]);
  const std::string svg = ReadText(dir / "poles.svg");
  EXPECT_NE(svg.find("Linear axes"), std::string::npos);
  EXPECT_NE(svg.find("Log radius: distance from the centre = log10 |s|, angle = arg s"), std::string::npos);
  // Rings from 1e-3 (the centre) out to 1000 rad/s.
  for (const char* ring : {"0.01 rad/s", "0.1 rad/s", "1 rad/s", "10 rad/s", "100 rad/s", "1000 rad/s"})
    EXPECT_EQ(Count(svg, std::string(">") + ring + "<"), 1u) << ring;
  EXPECT_NE(svg.find("1 pole with |s| &lt; 0.001 rad/s at the centre"), std::string::npos);
  EXPECT_NE(svg.find("unstable poles (3)"), std::string::npos);
  EXPECT_NE(svg.find("within round-off of the axis (1)"), std::string::npos);
}

// One figure per pair: the gain axis names the pair's unit, so no dB axis
// ever holds two units; a pair below round-off gets no figure (report.md
// lists it as zero); a weak coupling says how weak.
TEST_F(PlotsTest, ReportBodeFiguresHaveOneUnitEach) {
  const fs::path dir = FreshTempDir("plots_bode_units");
  AnalysisReport report;
  report.model.input_names = {"piston1.cmd"};
  report.model.input_units = {"m"};
  report.model.output_names = {"nozzle.yaw", "piston2.force", "body.rate.r", "nozzle.pitch", "roll"};
  report.model.output_units = {"rad", "N", "rad/s", "rad", "rad"};
  auto curve = [](const std::string& out, double scale) {
    BodeCurve c = ExampleLoopCurve();
    c.input = "piston1.cmd";
    c.output = out;
    for (auto& g : c.response) g *= scale;
    for (auto& m : c.mag_db) m += 20.0 * std::log10(scale);
    return c;
  };
  report.bode = {curve("nozzle.yaw", 1.0), curve("piston2.force", 1e4), curve("body.rate.r", 0.1),
                 curve("nozzle.pitch", 1e-4), curve("roll", 1e-16)};
  EXPECT_TRUE(BelowRoundOff(report.bode[4]));
  EXPECT_FALSE(BelowRoundOff(report.bode[3]));
  PlotOptions svg_only;
  svg_only.png = false;
  const PlotResult r = PlotReport(report, dir, svg_only);
  EXPECT_TRUE(r.warnings.empty()) << r.warnings[0];
  std::vector<std::string> names;
  for (const auto& f : r.files) names.push_back(f.filename().string());
  EXPECT_EQ(names, (std::vector<std::string>{"bode_piston1.cmd_nozzle.yaw.svg", "bode_piston1.cmd_piston2.force.svg",
                                             "bode_piston1.cmd_body.rate.r.svg", "bode_piston1.cmd_nozzle.pitch.svg"}));
  const std::vector<std::string> labels = {"Gain (dB re 1 rad/m)", "Gain (dB re 1 N/m)",
                                           "Gain (dB re 1 (rad/s)/m)", "Gain (dB re 1 rad/m)"};
  for (std::size_t k = 0; k < names.size(); ++k) {
    const std::string svg = ReadText(dir / names[k]);
    EXPECT_EQ(Count(svg, "Gain (dB"), 1u) << names[k];
    EXPECT_EQ(Count(svg, labels[k]), 1u) << names[k];
    EXPECT_EQ(Count(svg, "Phase (deg)"), 1u) << names[k];
    EXPECT_EQ(Count(svg, "Frequency (Hz)"), 1u) << names[k];
  }
  EXPECT_NE(ReadText(dir / names[3]).find("Bode: piston1.cmd -> nozzle.pitch, peak 80 dB below "
                                          "piston1.cmd -> nozzle.yaw"),
            std::string::npos);
  EXPECT_EQ(ReadText(dir / names[0]).find("dB below"), std::string::npos);
  EXPECT_EQ(GainUnit("rad", "m/s"), "rad/(m/s)");
  EXPECT_EQ(GainUnit("N*m", "m"), "N*m/m");
  EXPECT_EQ(GainUnit("", "m"), "");
}

TEST_F(PlotsTest, OnlyTheChosenFormatsAreWritten) {
  const fs::path dir = FreshTempDir("plots_formats");
  PlotOptions opt;
  opt.svg = false;
  const PlotResult r = PlotBode({ExampleLoopCurve()}, "t", dir / "b", opt);
  ASSERT_EQ(r.files.size(), 1u);
  EXPECT_EQ(r.files[0], dir / "b.png");
  EXPECT_FALSE(fs::exists(dir / "b.svg"));
}

TEST(Plots, MissingGnuplotIsOneWarningNotAFailure) {
  const fs::path dir = FreshTempDir("plots_missing");
  const std::string saved = std::getenv("PATH") ? std::getenv("PATH") : "";
  ::setenv("PATH", (dir / "empty").c_str(), 1);
  EXPECT_FALSE(FindGnuplot().has_value());
  AnalysisReport report;
  report.bode = {ExampleLoopCurve()};
  report.loops.push_back({ExampleMargins(), 1.0, ExampleLoopCurve(), {}, {}, {}, {}});
  const PlotResult r = PlotReport(report, dir);
  ::setenv("PATH", saved.c_str(), 1);
  EXPECT_TRUE(r.files.empty());
  ASSERT_EQ(r.warnings.size(), 1u);
  EXPECT_EQ(r.warnings[0], GnuplotMissingWarning());
  EXPECT_EQ(r.warnings[0],
            "gnuplot not found on PATH: plots skipped (the numbers in report.json and report.md "
            "are complete; install gnuplot-nox or pass --no-plots)");
  EXPECT_TRUE(fs::is_empty(dir));
}

TEST(Plots, FailingGnuplotGivesWarningsNotACrash) {
  // A "gnuplot" that exits at once without reading: writes fail (SIGPIPE must
  // not kill the caller), the failure and the missing files are reported.
  const fs::path dir = FreshTempDir("plots_failing");
  PlotOptions opt;
  opt.gnuplot = "/bin/false";
  const PlotResult r = PlotBode({ExampleLoopCurve()}, "t", dir / "b", opt);
  EXPECT_TRUE(r.files.empty());
  ASSERT_EQ(r.warnings.size(), 3u);
  EXPECT_EQ(r.warnings[0], "gnuplot, plotting b: gnuplot exit status 1");
  EXPECT_EQ(r.warnings[1], "gnuplot did not write " + (dir / "b.png").string());
  EXPECT_EQ(r.warnings[2], "gnuplot did not write " + (dir / "b.svg").string());
  EXPECT_FALSE(fs::exists(dir / "b.gnuplot.log"));
}

TEST_F(PlotsTest, ReportFiguresAreNamedAfterSignals) {
  const fs::path dir = FreshTempDir("plots_report");
  AnalysisReport report;
  report.model.provenance.source = "cases/example/pitch_loop.mat";
  BodeCurve other = ExampleLoopCurve();
  other.output = "body/pitch";  // not file-safe
  report.bode = {ExampleLoopCurve(), other};
  report.loops.push_back({ExampleMargins(), 1.0, ExampleLoopCurve(), {}, {}, {}, {}});
  report.eigen.resize(1);
  report.eigen[0].value = {-15.0, 0.0};
  report.eigen[0].stable = true;
  report.eigen[0].side = PoleSide::kStable;
  const PlotResult r = PlotReport(report, dir);
  EXPECT_TRUE(r.warnings.empty());
  std::vector<std::string> names;
  for (const auto& f : r.files) names.push_back(f.filename().string());
  EXPECT_EQ(names, (std::vector<std::string>{
                       "bode_actuator.cmd_gnc.feedback.png", "bode_actuator.cmd_gnc.feedback.svg",
                       "bode_actuator.cmd_body_pitch.png", "bode_actuator.cmd_body_pitch.svg",
                       "nichols_actuator.cmd_gnc.feedback.png", "nichols_actuator.cmd_gnc.feedback.svg",
                       "sensitivity_actuator.cmd_gnc.feedback.png", "sensitivity_actuator.cmd_gnc.feedback.svg",
                       "poles.png", "poles.svg"}));
}

}  // namespace
}  // namespace lvlin
