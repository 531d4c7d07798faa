// report.json keeps its documented shape (plus documented extras) and
// report.md shows every crossing with units and the sign convention.
#include "app/report.h"

#include <gtest/gtest.h>

#include <cmath>

#include "tests/utilities/run_lvlin.h"
#include "tests/utilities/input_error.h"

namespace lvlin {
namespace {

using nlohmann::json;

AnalysisReport SmallReport() {
  AnalysisReport r;
  r.title = "test report";
  r.model_file = "models/two.mat";
  r.model.A = Eigen::MatrixXd::Zero(2, 2);
  r.model.B = Eigen::MatrixXd::Zero(2, 1);
  r.model.C = Eigen::MatrixXd::Zero(1, 2);
  r.model.D = Eigen::MatrixXd::Zero(1, 1);
  r.model.state_names = {"x_pos", "x.rate"};
  r.model.state_units = {"m", "m/s"};
  r.model.input_names = {"piston1.cmd"};
  r.model.input_units = {"m"};
  r.model.output_names = {"nozzle.yaw"};
  r.model.output_units = {"rad"};
  r.model.provenance.source = "models/two.mat";
  r.grid = {0.01, 1000.0, 3};
  auto entry = [](std::complex<double> v, double f, double z, double tau,
                  std::vector<std::string> dominant) {
    EigenEntry e;
    e.value = v;
    e.freq_hz = f;
    e.damping = z;
    e.time_constant_s = tau;
    e.stable = v.real() < 0;
    e.side = e.stable ? PoleSide::kStable : PoleSide::kUnstable;
    e.dominant = std::move(dominant);
    return e;
  };
  r.eigen = {entry({-0.5, 0.0}, 0.5 / (2 * M_PI), 1.0, 2.0, {"x_pos"}),
             entry({-0.1, 3.0}, 3.0017 / (2 * M_PI), 0.0333, NAN, {"x_pos", "x.rate"}),
             entry({-0.1, -3.0}, 3.0017 / (2 * M_PI), 0.0333, NAN, {"x_pos", "x.rate"})};
  BodeCurve c;
  c.input = "piston1.cmd";
  c.output = "nozzle.yaw";
  c.freq_hz = {0.01, 1.0, 1000.0};
  c.mag_db = {3.0, -INFINITY, -40.0};
  c.phase_deg = {-10.0, -90.0, -270.0};
  r.bode = {c};
  LoopAnalysis loop;
  loop.sign = -1.0;
  loop.margins.input = "piston1.cmd";
  loop.margins.output = "nozzle.yaw";
  loop.margins.gain_crossovers = {{0.5, 40.0, 0.2222}, {2.0, -15.0, INFINITY}};
  loop.margins.phase_crossovers = {{0.0, -6.5}, {4.0, 12.25}};
  loop.margins.closed_loop_stable = false;
  loop.margins.open_loop_unstable_poles = 1;
  loop.margins.closed_loop_unstable_poles = 2;
  loop.margins.nyquist_consistent = true;
  loop.margins.note = "lightly damped";
  loop.loop_response = c;
  r.loops = {loop};
  r.warnings = {"gnuplot not found on PATH"};
  return r;
}

TEST(Report, JsonHasTheDocumentedShape) {
  const json j = ReportJson(SmallReport());
  EXPECT_EQ(j["model"]["n"], 2);
  EXPECT_EQ(j["model"]["states"], json({"x_pos", "x.rate"}));
  EXPECT_EQ(j["model"]["inputs"], json({"piston1.cmd"}));
  EXPECT_EQ(j["model"]["outputs"], json({"nozzle.yaw"}));
  EXPECT_EQ(j["model"]["output_units"], json({"rad"}));
  EXPECT_EQ(j["model"]["file"], "models/two.mat");
  ASSERT_EQ(j["eigen"].size(), 3u);
  EXPECT_EQ(j["eigen"][1]["re"], -0.1);
  EXPECT_EQ(j["eigen"][1]["im"], 3.0);
  EXPECT_EQ(j["eigen"][1]["damping"], 0.0333);
  EXPECT_TRUE(j["eigen"][1]["time_constant_s"].is_null());  // NaN -> null
  EXPECT_EQ(j["eigen"][1]["dominant"], json({"x_pos", "x.rate"}));
  EXPECT_EQ(j["eigen"][0]["freq_hz"], 0.5 / (2 * M_PI));
  ASSERT_EQ(j["bode"].size(), 1u);
  EXPECT_EQ(j["bode"][0]["input"], "piston1.cmd");
  EXPECT_EQ(j["bode"][0]["output"], "nozzle.yaw");
  EXPECT_EQ(j["bode"][0]["freq_hz"], json({0.01, 1.0, 1000.0}));
  EXPECT_EQ(j["bode"][0]["mag_db"], json({3.0, nullptr, -40.0}));  // -inf dB -> null
  EXPECT_EQ(j["bode"][0]["phase_deg"], json({-10.0, -90.0, -270.0}));
  ASSERT_EQ(j["margins"].size(), 1u);
  const json& m = j["margins"][0];
  EXPECT_EQ(m["input"], "piston1.cmd");
  EXPECT_EQ(m["output"], "nozzle.yaw");
  EXPECT_EQ(m["closed_loop_stable"], false);
  EXPECT_EQ(m["sign"], -1.0);
  EXPECT_EQ(m["loop"], "L(s) = -G(nozzle.yaw <- piston1.cmd)(s), unity negative feedback u = -y");
  EXPECT_EQ(m["open_loop_unstable_poles"], 1);
  EXPECT_EQ(m["closed_loop_unstable_poles"], 2);
  ASSERT_EQ(m["gain_crossovers"].size(), 2u);
  EXPECT_EQ(m["gain_crossovers"][0]["freq_hz"], 0.5);
  EXPECT_EQ(m["gain_crossovers"][0]["phase_margin_deg"], 40.0);
  EXPECT_EQ(m["gain_crossovers"][0]["delay_margin_s"], 0.2222);
  EXPECT_TRUE(m["gain_crossovers"][1]["delay_margin_s"].is_null());
  ASSERT_EQ(m["phase_crossovers"].size(), 2u);
  EXPECT_EQ(m["phase_crossovers"][0]["freq_hz"], 0.0);
  EXPECT_EQ(m["phase_crossovers"][0]["gain_margin_db"], -6.5);
  EXPECT_EQ(j["frequency_grid"]["n"], 3);
  EXPECT_EQ(j["warnings"], json({"gnuplot not found on PATH"}));
  EXPECT_TRUE(j.contains("conventions"));
  // Round trip through text: the file is valid JSON.
  EXPECT_EQ(json::parse(j.dump(2)), j);
}

TEST(Report, ExtraSectionsLandUnderTheirNameAndMayNotClash) {
  AnalysisReport r = SmallReport();
  r.sections.push_back({"trim", "Trim point", json{{"flight_time_s", 72.0}}, "At t = 72 s."});
  r.sections.push_back({"residuals", "", json::array({1e-9, 2e-9}), ""});
  const json j = ReportJson(r);
  EXPECT_EQ(j["trim"]["flight_time_s"], 72.0);
  EXPECT_EQ(j["residuals"], json::array({1e-9, 2e-9}));
  const std::string md = ReportMarkdown(r);
  EXPECT_NE(md.find("## Trim point\n\nAt t = 72 s.\n"), std::string::npos);
  EXPECT_NE(md.find("## residuals\n\nSee report.json, key \"residuals\".\n"), std::string::npos);

  r.sections.push_back({"margins", "", json{}, ""});
  EXPECT_THROW(ReportJson(r), std::invalid_argument);
  r.sections.back().name = "trim";
  EXPECT_THROW(ReportJson(r), std::invalid_argument);
  r.sections.back().name = "";
  EXPECT_THROW(ReportJson(r), std::invalid_argument);
}

TEST(Report, MarkdownListsEveryCrossingWithUnitsAndConvention) {
  const std::string md = ReportMarkdown(SmallReport());
  EXPECT_NE(md.find("# test report\n"), std::string::npos);
  EXPECT_NE(md.find("from `models/two.mat`"), std::string::npos);
  EXPECT_NE(md.find("2 states, 1 input, 1 output ("), std::string::npos);
  EXPECT_NE(md.find("| 1 | `x_pos` | m |"), std::string::npos);
  EXPECT_NE(md.find("| 1 | `nozzle.yaw` | rad |"), std::string::npos);
  // Eigen table: the complex pair once, with units in the header.
  EXPECT_NE(md.find("| # | eigenvalue (rad/s) | frequency (Hz) | damping ratio | "
                    "time constant (s) | stable | dominant states |"),
            std::string::npos);
  EXPECT_NE(md.find("| 2 | -0.1 ± 3j | 0.4777 | 0.0333 | - | yes | `x_pos`, `x.rate` |"),
            std::string::npos)
      << md;
  EXPECT_EQ(md.find("| 3 |"), std::string::npos);
  // Loop: definition with the sign, verdict, every crossing.
  EXPECT_NE(md.find("L(s) = -G(nozzle.yaw <- piston1.cmd)(s), unity negative feedback u = -y"),
            std::string::npos);
  EXPECT_NE(md.find("**UNSTABLE** (2 unstable closed-loop poles; 1 unstable open-loop pole)"),
            std::string::npos);
  EXPECT_NE(md.find("| frequency (Hz) | phase margin (deg) | delay margin (s) |"),
            std::string::npos);
  EXPECT_NE(md.find("| 0.5 | 40.00 | 0.2222 |"), std::string::npos);
  EXPECT_NE(md.find("| 2 | -15.00 | inf |"), std::string::npos);
  EXPECT_NE(md.find("| 0 | -6.50 | 0.4732 | gain reduction destabilises |"), std::string::npos);
  EXPECT_NE(md.find("| 4 | 12.25 | 4.097 | gain increase destabilises |"), std::string::npos);
  EXPECT_NE(md.find("Note: lightly damped"), std::string::npos);
  EXPECT_NE(md.find("- Binding margins: gain reduction -6.50 dB at 0 Hz; gain increase 12.25 dB at "
                    "4 Hz; phase -15.00 deg at 2 Hz.\n"),
            std::string::npos);
  EXPECT_NE(md.find("- gnuplot not found on PATH"), std::string::npos);
  EXPECT_NE(md.find("unity negative feedback"), std::string::npos);
}

TEST(Report, NumbersAtTheirMeaningfulPrecision) {
  // An undamped pair computed as -1.3e-17 ± 12.5j: the real part is
  // round-off of |lambda|, printed as 0; a real pole's tiny imaginary part
  // is not printed at all; a trim residual norm with 2 digits and its unit.
  AnalysisReport r = SmallReport();
  auto entry = [](std::complex<double> v) {
    EigenEntry e;
    e.value = v;
    e.freq_hz = std::abs(v) / (2 * M_PI);
    e.stable = true;
    e.side = PoleSide::kStable;
    return e;
  };
  r.eigen = {entry({-1.29691707e-17, 12.5}), entry({-1.29691707e-17, -12.5}), entry({-2.0, 3e-16})};
  r.model.provenance.trim_residual_norm = 3.14159e-11;
  r.model.provenance.flight_time_s = 2.546610123;
  const std::string md = ReportMarkdown(r);
  EXPECT_NE(md.find("| 1 | 0 ± 12.5j | 1.989 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| 2 | -2 | 0.3183 |"), std::string::npos) << md;
  EXPECT_EQ(md.find("e-17"), std::string::npos);
  EXPECT_NE(md.find("3 eigenvalues, 0 unstable"), std::string::npos);
  EXPECT_NE(md.find(" Flight time 2.547 s."), std::string::npos);
  EXPECT_NE(md.find(" Trim residual norm 3.1e-11 1/s."), std::string::npos);
  EXPECT_NE(md.find("The full curves (1 pair)"), std::string::npos);
}

TEST(Report, WritersCreateFilesAndNameTheFileOnFailure) {
  const auto dir = lvlin::testing::FreshTempDir("report_write");
  WriteReportJson(SmallReport(), dir / "report.json");
  WriteReportMarkdown(SmallReport(), dir / "report.md");
  EXPECT_EQ(json::parse(lvlin::testing::ReadText(dir / "report.json")), ReportJson(SmallReport()));
  EXPECT_EQ(lvlin::testing::ReadText(dir / "report.md"), ReportMarkdown(SmallReport()));
  EXPECT_EQ(lvlin::testing::RuntimeErrorOf([&] { WriteReportJson(SmallReport(), dir / "missing" / "report.json"); }),
            "cannot open " + (dir / "missing" / "report.json").string() + " for writing");
}

}  // namespace
}  // namespace lvlin
