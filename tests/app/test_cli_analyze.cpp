// `lvlin analyze` end to end on the shipped example, and every bad input:
// one clear message naming the file and the problem, exit status 2, and no
// output folder (nor a staging folder) left behind.
#include <gtest/gtest.h>
#include <matio.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <limits>
#include <nlohmann/json.hpp>
#include <numbers>

#include "app/plots.h"
#include "lib/model_io.h"
#include "tests/analysis/lti_builders.h"
#include "tests/analysis/pitch_loop_example.h"
#include "tests/analysis/test_math.h"
#include "tests/utilities/run_lvlin.h"

namespace lvlin {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using lvlin::testing::FreshTempDir;
using lvlin::testing::ReadText;
using lvlin::testing::RunLvlin;

const std::string kExample = std::string(LVLIN_SOURCE_DIR) + "/cases/example/pitch_loop.mat";
constexpr double kTwoPi = 2.0 * std::numbers::pi;

json ReadJson(const fs::path& p) { return json::parse(ReadText(p)); }

using lvlin::testing::Bisect;

TEST(CliAnalyze, ExampleLoopMarginsMatchTheClosedForm) {
  const fs::path dir = FreshTempDir("cli_example");
  const auto r = RunLvlin("analyze '" + kExample + "' --out out --loop actuator.cmd:gnc.feedback",
                          dir);
  ASSERT_EQ(r.status, 0) << r.err;
  const json j = ReadJson(dir / "out/report.json");
  EXPECT_EQ(j["model"]["n"], 4);
  EXPECT_EQ(j["model"]["inputs"], json({"actuator.cmd", "wind.alpha"}));

  // Closed form of L (tests/analysis/pitch_loop_example.h).
  const example::PitchLoopParams p;
  const double gm0_db = -20.0 * std::log10(p.K_A * p.mu_c / p.mu_alpha);  // -7.68 dB
  const double w180 = std::sqrt(p.omega_f * p.K_c * (1.0 - (1.0 / p.omega_f + 1.0 / p.K_c) / p.K_R));
  const double gm_db = -20.0 * std::log10(std::abs(example::PitchLoopL(w180)));
  const double wc = Bisect([](double w) { return std::abs(example::PitchLoopL(w)) - 1.0; }, 1.0, 10.0);
  const double pm_deg = 180.0 + std::arg(example::PitchLoopL(wc)) * 180.0 / std::numbers::pi;

  ASSERT_EQ(j["margins"].size(), 1u);
  const json& m = j["margins"][0];
  EXPECT_EQ(m["input"], "actuator.cmd");
  EXPECT_EQ(m["output"], "gnc.feedback");
  EXPECT_EQ(m["closed_loop_stable"], true);
  EXPECT_EQ(m["open_loop_unstable_poles"], 1);
  EXPECT_EQ(m["closed_loop_unstable_poles"], 0);
  ASSERT_EQ(m["gain_crossovers"].size(), 1u);
  EXPECT_NEAR(m["gain_crossovers"][0]["freq_hz"].get<double>(), wc / kTwoPi, 1e-8 * wc);
  EXPECT_NEAR(m["gain_crossovers"][0]["phase_margin_deg"].get<double>(), pm_deg, 1e-6);
  EXPECT_NEAR(m["gain_crossovers"][0]["delay_margin_s"].get<double>(),
              pm_deg * std::numbers::pi / 180.0 / wc, 1e-8);
  ASSERT_EQ(m["phase_crossovers"].size(), 2u);
  EXPECT_EQ(m["phase_crossovers"][0]["freq_hz"].get<double>(), 0.0);
  EXPECT_NEAR(m["phase_crossovers"][0]["gain_margin_db"].get<double>(), gm0_db, 1e-9);
  EXPECT_NEAR(m["phase_crossovers"][1]["freq_hz"].get<double>(), w180 / kTwoPi, 1e-8 * w180);
  EXPECT_NEAR(m["phase_crossovers"][1]["gain_margin_db"].get<double>(), gm_db, 1e-6);
  // Numbers a reader can check by hand: PM 36.7 deg at 0.526 Hz, GM +23.0 dB at 3.86 Hz.
  EXPECT_NEAR(pm_deg, 36.68, 0.01);
  EXPECT_NEAR(gm_db, 22.99, 0.01);

  // Eigen table: one unstable pole, the aerodynamic divergence +sqrt(mu_alpha).
  ASSERT_EQ(j["eigen"].size(), 4u);
  int unstable = 0;
  for (const auto& e : j["eigen"])
    if (!e["stable"].get<bool>()) {
      ++unstable;
      EXPECT_NEAR(e["re"].get<double>(), std::sqrt(p.mu_alpha), 1e-12);
      const auto& d = e["dominant"];
      EXPECT_NE(std::find(d.begin(), d.end(), json("body.pitch")), d.end()) << d;
    }
  EXPECT_EQ(unstable, 1);

  // Default Bode pairs: all 2 x 5 (the loop pair is among them).
  ASSERT_EQ(j["bode"].size(), 10u);
  EXPECT_EQ(j["bode"][0]["freq_hz"].size(), 2000u);
  EXPECT_DOUBLE_EQ(j["bode"][0]["freq_hz"][0].get<double>(), 0.01);
  EXPECT_DOUBLE_EQ(j["bode"][0]["freq_hz"][1999].get<double>(), 1000.0);
  for (const auto& b : j["bode"])
    if (b["input"] == "actuator.cmd" && b["output"] == "gnc.feedback") {
      const double f = b["freq_hz"][500].get<double>();
      EXPECT_NEAR(b["mag_db"][500].get<double>(),
                  20.0 * std::log10(std::abs(example::PitchLoopL(kTwoPi * f))), 1e-9);
    }

  const std::string md = ReadText(dir / "out/report.md");
  EXPECT_NE(md.find("L(s) = +G(gnc.feedback <- actuator.cmd)(s), unity negative feedback u = -y"),
            std::string::npos);
  EXPECT_NE(md.find("gain reduction destabilises"), std::string::npos);
  EXPECT_NE(md.find("gain increase destabilises"), std::string::npos);

  if (FindGnuplot()) {
    EXPECT_TRUE(r.err.empty()) << r.err;
    for (const char* f : {"bode_actuator.cmd_gnc.feedback.png", "bode_actuator.cmd_gnc.feedback.svg",
                          "bode_wind.alpha_body.pitch.png", "nichols_actuator.cmd_gnc.feedback.png",
                          "nichols_actuator.cmd_gnc.feedback.svg", "poles.png", "poles.svg"})
      EXPECT_GT(fs::file_size(dir / "out" / f), 1000u) << f;
    // One Bode figure per pair that is not zero (round-off) everywhere.
    std::size_t drawn = 0;
    for (const auto& b : j["bode"]) {
      bool finite = false;
      for (const auto& m : b["mag_db"]) finite = finite || (m.is_number() && m.get<double>() > -240.0);
      drawn += finite;
    }
    EXPECT_GE(drawn, 8u);
    EXPECT_EQ(j["plots"].size(), 2 * drawn + 6);  // + nichols, sensitivity, poles (png and svg)
  }
  // Only the output folder is left in the working folder.
  std::vector<std::string> left;
  for (const auto& e : fs::directory_iterator(dir)) left.push_back(e.path().filename().string());
  EXPECT_EQ(left, std::vector<std::string>{"out"});
}

// The disk margin of the example loop against a dense scan of the closed
// form: sigma = 0 (|S - 1/2|) and, with --disk-skew 1, the distance of L to -1.
TEST(CliAnalyze, ExampleLoopDiskMarginMatchesTheClosedForm) {
  for (const double skew : {0.0, 1.0}) {
    const fs::path dir = FreshTempDir("cli_example_disk");
    const auto r = RunLvlin("analyze '" + kExample + "' --out out --no-plots --loop actuator.cmd:gnc.feedback" +
                                (skew == 1.0 ? " --disk-skew 1" : ""),
                            dir);
    ASSERT_EQ(r.status, 0) << r.err;
    const json d = ReadJson(dir / "out/report.json")["margins"][0]["disk_margin"];
    double at = 0.0, peak = std::abs(1.0 / (1.0 + example::PitchLoopL(0.0)) + 0.5 * (skew - 1.0));
    for (int i = 0; i <= 400000; ++i) {  // w = 0, then 1e-3 .. 1e3 rad/s
      const double w = 1e-3 * std::pow(1e6, i / 400000.0);
      const double v = std::abs(1.0 / (1.0 + example::PitchLoopL(w)) + 0.5 * (skew - 1.0));
      if (v > peak) {
        peak = v;
        at = w;
      }
    }
    EXPECT_EQ(d["skew"].get<double>(), skew);
    EXPECT_EQ(d["status"], "computed");
    EXPECT_NEAR(d["peak"].get<double>(), peak, 1e-8 * peak) << skew;
    EXPECT_NEAR(d["alpha"].get<double>(), 1.0 / peak, 1e-8 / peak) << skew;
    EXPECT_NEAR(d["freq_hz"].get<double>(), at / kTwoPi, 1e-4 * at / kTwoPi + 1e-12) << skew;
    // Never beyond the classical gain-reduction margin at 0 Hz (-7.68 dB).
    EXPECT_GT(d["gain_margin_lower_db"].get<double>(), -7.68) << skew;
  }
}

TEST(CliAnalyze, DefaultCommandWorksWithoutLoopsAndSaysHowToAskForMargins) {
  const fs::path dir = FreshTempDir("cli_default");
  const auto r = RunLvlin("analyze '" + kExample + "' --out out/example --no-plots", dir);
  ASSERT_EQ(r.status, 0) << r.err;
  const json j = ReadJson(dir / "out/example/report.json");
  EXPECT_TRUE(j["margins"].empty());
  EXPECT_EQ(j["bode"].size(), 10u);
  EXPECT_TRUE(j["plots"].empty());
  EXPECT_TRUE(r.err.empty()) << r.err;
  EXPECT_NE(ReadText(dir / "out/example/report.md").find("No loop requested (use `--loop IN:OUT`)"),
            std::string::npos);
  for (const auto& e : fs::directory_iterator(dir / "out/example"))
    EXPECT_NE(e.path().extension(), ".png");
}

TEST(CliAnalyze, IndicesSelectPairsAndLoopSignFlipsTheLoop) {
  const fs::path dir = FreshTempDir("cli_indices");
  // 1-based: input 1 = actuator.cmd, output 5 = gnc.feedback; with --loop-sign -1
  // the loop is L = -G, whose L(0) = +2.42 is not a phase crossover any more.
  const auto r = RunLvlin("analyze '" + kExample +
                              "' --out o --bode 2:4 --loop 1:5 --loop-sign -1 --hz 0.1:10:50 --no-plots",
                          dir);
  ASSERT_EQ(r.status, 0) << r.err;
  const json j = ReadJson(dir / "o/report.json");
  ASSERT_EQ(j["bode"].size(), 2u);
  EXPECT_EQ(j["bode"][0]["input"], "wind.alpha");
  EXPECT_EQ(j["bode"][0]["output"], "aero.alpha");
  EXPECT_EQ(j["bode"][1]["output"], "gnc.feedback");
  EXPECT_EQ(j["bode"][0]["freq_hz"].size(), 50u);
  EXPECT_EQ(j["margins"][0]["sign"], -1.0);
  EXPECT_EQ(j["margins"][0]["closed_loop_stable"], false);
  for (const auto& pc : j["margins"][0]["phase_crossovers"]) EXPECT_GT(pc["freq_hz"].get<double>(), 0.0);
}

TEST(CliAnalyze, WithoutGnuplotTheNumbersAreWrittenWithOneWarning) {
  const fs::path dir = FreshTempDir("cli_nognuplot");
  fs::create_directories(dir / "emptybin");
  const auto r = RunLvlin("analyze '" + kExample + "' --out out --loop actuator.cmd:gnc.feedback",
                          dir, "PATH='" + (dir / "emptybin").string() + "'");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.err, "lvlin: warning: " + GnuplotMissingWarning() + "\n");
  const json j = ReadJson(dir / "out/report.json");
  EXPECT_EQ(j["warnings"], json({GnuplotMissingWarning()}));
  EXPECT_EQ(j["margins"][0]["phase_crossovers"].size(), 2u);
  EXPECT_TRUE(j["plots"].empty());
}

TEST(CliAnalyze, ReadsLvlinsJsonAndMatrixMarketExportsToo) {
  const fs::path dir = FreshTempDir("cli_exports");
  ExportLinearModel(example::PitchLoopModel(), dir / "export");
  const std::string loop = " --loop actuator.cmd:gnc.feedback --hz 0.1:10:20 --no-plots";
  const auto from_mat = RunLvlin("analyze '" + kExample + "' --out mat" + loop, dir);
  const auto from_json = RunLvlin("analyze export/model.json --out json" + loop, dir);
  const auto from_mtx = RunLvlin("analyze export/mtx --out mtx" + loop, dir);
  ASSERT_EQ(from_mat.status, 0) << from_mat.err;
  ASSERT_EQ(from_json.status, 0) << from_json.err;
  ASSERT_EQ(from_mtx.status, 0) << from_mtx.err;
  const json m = ReadJson(dir / "mat/report.json");
  for (const char* other : {"json", "mtx"}) {
    const json o = ReadJson(dir / other / "report.json");
    EXPECT_EQ(o["margins"][0]["phase_crossovers"], m["margins"][0]["phase_crossovers"]) << other;
    EXPECT_EQ(o["margins"][0]["gain_crossovers"], m["margins"][0]["gain_crossovers"]) << other;
    EXPECT_EQ(o["bode"], m["bode"]) << other;
    EXPECT_EQ(o["model"]["outputs"], m["model"]["outputs"]) << other;
  }
}

// Two --loop pairs: their simultaneous disk margin, every loop broken at
// once, on the spinning satellite of the disk-margin tutorial (Seiler,
// Packard and Gahinet, IEEE Control Systems Magazine 40(4), 2020) and of
// python-control's MIMO disk-margin test (0.3754; mu itself gives 0.3762 at
// w = 0, where the margin binds), beside each loop alone with the other
// closed (alpha = 2: any gain). Pairs sharing a signal get a note instead.
TEST(CliAnalyze, TwoLoopsGetTheirSimultaneousDiskMargin) {
  const fs::path dir = FreshTempDir("cli_two_loops");
  LinearModel sat;
  sat.A = (Eigen::Matrix2d() << 0, 10, -10, 0).finished();
  sat.B = (Eigen::Matrix2d() << 1, -2, 0, 1).finished();  // B K with B = I
  sat.C = (Eigen::Matrix2d() << 1, 10, -10, 1).finished();
  sat.D = Eigen::Matrix2d::Zero();
  ExportLinearModel(testing::Named(sat), dir / "sat");
  auto r = RunLvlin("analyze sat/model.json --out two --no-plots --loop u1:y1 --loop u2:y2", dir);
  ASSERT_EQ(r.status, 0) << r.err;
  const json report = ReadJson(dir / "two/report.json");
  ASSERT_TRUE(report.contains("disk_margins")) << report.dump(1).substr(0, 400);
  const json set = report["disk_margins"][0];
  EXPECT_EQ(set["loops"], json({"u1 -> y1", "u2 -> y2"}));
  EXPECT_EQ(set["status"], "computed");
  EXPECT_TRUE(set["bound_is_exact"].get<bool>());
  const double alpha = set["simultaneous"]["alpha"].get<double>();
  EXPECT_NEAR(alpha, 0.3762, 5e-4);
  EXPECT_NEAR(set["simultaneous"]["phase_margin_deg"].get<double>(), 21.26, 0.1);
  for (const json& one : set["loop_at_a_time"]) {
    EXPECT_NEAR(one["alpha"].get<double>(), 2.0, 1e-6) << one.dump();
    EXPECT_GE(one["alpha"].get<double>(), alpha);
  }
  const std::string md = ReadText(dir / "two/report.md");
  EXPECT_NE(md.find("## Disk margins, loops together"), std::string::npos);
  EXPECT_NE(md.find("| loops | all together: u1 -> y1, u2 -> y2 | 0.376"), std::string::npos) << md;

  r = RunLvlin("analyze sat/model.json --out shared --no-plots --loop u1:y1 --loop u1:y2", dir);
  ASSERT_EQ(r.status, 0) << r.err;
  const json shared = ReadJson(dir / "shared/report.json");
  EXPECT_FALSE(shared.contains("disk_margins"));
  EXPECT_NE(shared["notes"].dump().find("no simultaneous disk margin: the --loop pairs share an input or an output"),
            std::string::npos)
      << shared["notes"].dump();
}

TEST(CliAnalyze, EveryFrequencyResponseMethodGivesTheSameMargins) {
  const fs::path dir = FreshTempDir("cli_methods");
  const std::string loop = " --loop actuator.cmd:gnc.feedback --hz 0.1:10:20 --no-plots";
  const auto dflt = RunLvlin("analyze '" + kExample + "' --out auto" + loop, dir);
  ASSERT_EQ(dflt.status, 0) << dflt.err;
  const json ref = ReadJson(dir / "auto/report.json");
  for (const char* method : {"dense", "sparse", "bordered"}) {
    const auto r = RunLvlin("analyze '" + kExample + "' --out " + method + " --method " + method + loop,
                            dir);
    ASSERT_EQ(r.status, 0) << method << ": " << r.err;
    const json o = ReadJson(dir / method / "report.json");
    for (const char* kind : {"gain_crossovers", "phase_crossovers"}) {
      const json& a = o["margins"][0][kind];
      const json& b = ref["margins"][0][kind];
      ASSERT_EQ(a.size(), b.size()) << method << " " << kind;
      ASSERT_GT(a.size() + b.size(), 0u);
      for (std::size_t i = 0; i < a.size(); ++i) {
        const double fa = a[i]["freq_hz"].get<double>(), fb = b[i]["freq_hz"].get<double>();
        EXPECT_NEAR(fa, fb, 1e-8 * fb) << method << " " << kind << " " << i;
      }
    }
  }
}

// ---- bad input ------------------------------------------------------------

/// Writes a .mat with the given real double matrices (column-major data).
struct MatVar {
  std::string name;
  std::size_t rows, cols;
  std::vector<double> data;
};
void WriteMatFile(const fs::path& path, const std::vector<MatVar>& vars) {
  mat_t* mat = Mat_CreateVer(path.c_str(), nullptr, MAT_FT_MAT5);
  ASSERT_NE(mat, nullptr);
  for (const auto& v : vars) {
    size_t dims[2] = {v.rows, v.cols};
    std::vector<double> copy = v.data;
    matvar_t* var = Mat_VarCreate(v.name.c_str(), MAT_C_DOUBLE, MAT_T_DOUBLE, 2, dims,
                                  copy.data(), 0);
    ASSERT_NE(var, nullptr);
    ASSERT_EQ(Mat_VarWrite(mat, var, MAT_COMPRESSION_NONE), 0);
    Mat_VarFree(var);
  }
  Mat_Close(mat);
}

std::vector<double> Zeros(std::size_t n) { return std::vector<double>(n, 0.0); }

class CliBadInput : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = FreshTempDir(std::string("cli_bad_") +
                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
  }

  /// Runs analyze with `args`, expects exit 2, the exact one-line message,
  /// and nothing written in the working folder but the fixtures.
  void ExpectRejected(const std::string& args, const std::string& message) {
    const std::set<std::string> before = Listing();
    const auto r = RunLvlin("analyze " + args + " --out results/run1", dir_);
    EXPECT_EQ(r.status, 2) << args << "\n" << r.err;
    EXPECT_EQ(r.err, "lvlin: error: " + message + "\n") << args;
    EXPECT_TRUE(r.out.empty()) << r.out;
    EXPECT_EQ(Listing(), before) << "output or staging folder left behind by: " << args;
  }

  /// Every path under the working folder, hidden ones included.
  std::set<std::string> Listing() const {
    std::set<std::string> paths;
    for (const auto& e : fs::recursive_directory_iterator(dir_))
      paths.insert(fs::relative(e.path(), dir_).string());
    return paths;
  }

  fs::path dir_;
};

TEST_F(CliBadInput, MissingFile) {
  ExpectRejected("missing.mat", "missing.mat: no such file");
}

TEST_F(CliBadInput, NotAMatFile) {
  std::ofstream(dir_ / "text.mat") << "this is not a MAT file\n";
  const auto r = RunLvlin("analyze text.mat --out results", dir_);
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err.rfind("lvlin: error: text.mat: not a MATLAB .mat file (or unreadable)", 0), 0u)
      << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "results"));
}

TEST_F(CliBadInput, MatWithoutD) {
  WriteMatFile(dir_ / "nod.mat", {{"A", 2, 2, Zeros(4)}, {"B", 2, 1, Zeros(2)}, {"C", 1, 2, Zeros(2)}});
  ExpectRejected("nod.mat", "nod.mat: no variable 'D'");
}

TEST_F(CliBadInput, NonSquareA) {
  WriteMatFile(dir_ / "rect.mat", {{"A", 2, 3, Zeros(6)}, {"B", 2, 1, Zeros(2)},
                                   {"C", 1, 2, Zeros(2)}, {"D", 1, 1, Zeros(1)}});
  ExpectRejected("rect.mat", "rect.mat: A is 2x3, must be square");
}

TEST_F(CliBadInput, MismatchedDimensions) {
  WriteMatFile(dir_ / "dims.mat", {{"A", 2, 2, Zeros(4)}, {"B", 3, 1, Zeros(3)},
                                   {"C", 1, 2, Zeros(2)}, {"D", 1, 1, Zeros(1)}});
  ExpectRejected("dims.mat", "dims.mat: B has 3 rows but A is 2x2");
}

TEST_F(CliBadInput, NaNEntry) {
  std::vector<double> a = {0.0, 1.0, std::numeric_limits<double>::quiet_NaN(), 0.0};  // A(1,2)
  WriteMatFile(dir_ / "nan.mat", {{"A", 2, 2, a}, {"B", 2, 1, Zeros(2)},
                                  {"C", 1, 2, Zeros(2)}, {"D", 1, 1, Zeros(1)}});
  ExpectRejected("nan.mat", "nan.mat: A(1,2) is NaN");
}

TEST_F(CliBadInput, InfEntry) {
  WriteMatFile(dir_ / "inf.mat", {{"A", 2, 2, Zeros(4)}, {"B", 2, 1, Zeros(2)},
                                  {"C", 1, 2, Zeros(2)}, {"D", 1, 1, {-INFINITY}}});
  ExpectRejected("inf.mat", "inf.mat: D(1,1) is -Inf");
}

TEST_F(CliBadInput, UnknownSignalName) {
  ExpectRejected("'" + kExample + "' --loop actuator.cmd:nozle.pitch",
                 kExample + ": unknown output 'nozle.pitch'; closest known: nozzle.pitch body.pitch body.rate.q");
}

TEST_F(CliBadInput, IndexOutOfRange) {
  ExpectRejected("'" + kExample + "' --bode 3:1", kExample + ": input index 3 out of range 1..2");
  ExpectRejected("'" + kExample + "' --loop 1:6", kExample + ": output index 6 out of range 1..5");
}

TEST_F(CliBadInput, MalformedPair) {
  ExpectRejected("'" + kExample + "' --bode actuator.cmd",
                 "--bode: expected IN:OUT (signal names or 1-based indices), got 'actuator.cmd'");
  ExpectRejected("'" + kExample + "' --loop a:b:c",
                 "--loop: expected IN:OUT (signal names or 1-based indices), got 'a:b:c'");
}

TEST_F(CliBadInput, MalformedHz) {
  const auto r = RunLvlin("analyze '" + kExample + "' --hz 10:1:50 --out results", dir_);
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err.rfind("lvlin: error: --hz: ", 0), 0u) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "results"));
  const auto r2 = RunLvlin("analyze '" + kExample + "' --hz 0.1:10 --out results", dir_);
  EXPECT_EQ(r2.status, 2);
  EXPECT_EQ(r2.err.rfind("lvlin: error: --hz: ", 0), 0u) << r2.err;
  EXPECT_FALSE(fs::exists(dir_ / "results"));
}

TEST_F(CliBadInput, BadLoopSign) {
  ExpectRejected("'" + kExample + "' --loop 1:5 --loop-sign 2", "--loop-sign: must be +1 or -1, got '2'");
}

TEST_F(CliBadInput, BadDiskSkew) {
  for (const std::string bad : {"2", "-1.5", "nan", "inf", "0.5x", "balanced"})
    ExpectRejected("'" + kExample + "' --loop 1:5 --disk-skew " + bad,
                   "--disk-skew: must be a number in [-1, 1], got '" + bad + "'");
}

TEST_F(CliBadInput, BadFrequencyResponseMethod) {
  ExpectRejected("'" + kExample + "' --loop 1:5 --method klu",
                 "--method: expected auto, dense, sparse or bordered, got 'klu'");
  // bordered where A has no bordered block-diagonal structure: a dense 12 x 12.
  std::vector<double> a(144, 1.0);
  for (int i = 0; i < 12; ++i) a[i * 12 + i] = -20.0;
  WriteMatFile(dir_ / "dense12.mat", {{"A", 12, 12, a}, {"B", 12, 1, std::vector<double>(12, 1.0)},
                                      {"C", 1, 12, std::vector<double>(12, 1.0)}, {"D", 1, 1, Zeros(1)}});
  ExpectRejected("dense12.mat --method bordered",
                 "--method: bordered: the state matrix is not bordered block diagonal (blocks of at "
                 "most 8 states once at most 3 of its 12 states are set apart as the border); use "
                 "auto, dense or sparse");
}

TEST_F(CliBadInput, ExistingOutputIsKeptWhenTheRunFails) {
  fs::create_directories(dir_ / "results/run1");
  std::ofstream(dir_ / "results/run1/report.json") << "{}";
  ExpectRejected("missing.mat", "missing.mat: no such file");
  EXPECT_EQ(ReadText(dir_ / "results/run1/report.json"), "{}");
}

}  // namespace
}  // namespace lvlin
