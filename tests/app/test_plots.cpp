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
  EXPECT_NE(svg.find("Magnitude (dB)"), std::string::npos);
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

TEST_F(PlotsTest, PoleMapLabelsAxesInRadPerSecond) {
  const fs::path dir = FreshTempDir("plots_poles");
  std::vector<EigenEntry> eigen(3);
  eigen[0].value = {-2.0, 2.0};
  eigen[0].stable = true;
  eigen[1].value = {-2.0, -2.0};
  eigen[1].stable = true;
  eigen[2].value = {1.936, 0.0};
  eigen[2].stable = false;
  const PlotResult r = PlotPoleMap(eigen, "Poles test", dir / "poles");
  ASSERT_EQ(r.files.size(), 2u);
  const std::string svg = ReadText(dir / "poles.svg");
  EXPECT_NE(svg.find("Real part (rad/s)"), std::string::npos);
  EXPECT_NE(svg.find("Imaginary part (rad/s)"), std::string::npos);
  EXPECT_NE(svg.find("unstable poles (1)"), std::string::npos);
  EXPECT_NE(svg.find("stable poles (2)"), std::string::npos);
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
  report.loops.push_back({ExampleMargins(), 1.0, ExampleLoopCurve(), {}, {}});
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
  report.loops.push_back({ExampleMargins(), 1.0, ExampleLoopCurve(), {}, {}});
  report.eigen.resize(1);
  report.eigen[0].value = {-15.0, 0.0};
  report.eigen[0].stable = true;
  const PlotResult r = PlotReport(report, dir);
  EXPECT_TRUE(r.warnings.empty());
  std::vector<std::string> names;
  for (const auto& f : r.files) names.push_back(f.filename().string());
  EXPECT_EQ(names, (std::vector<std::string>{
                       "bode_actuator.cmd.png", "bode_actuator.cmd.svg",
                       "nichols_actuator.cmd_gnc.feedback.png",
                       "nichols_actuator.cmd_gnc.feedback.svg", "poles.png", "poles.svg"}));
}

}  // namespace
}  // namespace lvlin
