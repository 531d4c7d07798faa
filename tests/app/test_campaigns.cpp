// Campaigns end to end: `lvlin sweep`, `lvlin montecarlo`, `lvlin merge` on
// a copy of the lift-off case, checked against single runs (RunCase), for
// independence from threads and shards, resumption, and bad input.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>

#include "app/case_file.h"
#include "app/dispersion.h"
#include "app/loop_verdict.h"
#include "app/montecarlo.h"
#include "app/run_case.h"
#include "app/sweep.h"
#include "lib/errors.h"
#include "lib/modal_data.h"
#include "tests/utilities/input_error.h"
#include "tests/utilities/run_lvlin.h"

namespace lvlin {
namespace {
namespace fs = std::filesystem;
using testing::ReadText;
using testing::RunLvlin;

const char* kSweep = R"(
[sweep]
flight_times_s = [0.0, 1.0, 2.0]
)";

// A thrust-misalignment circle (6 points of 0.3 deg) and a Gaussian offset
// of the CG column of liftoff_mass.csv.
const char* kMonteCarlo = R"(
[montecarlo]
samples = 6
seed = 7
[[montecarlo.dispersion]]
key = "thrust.misalignment_pitch_deg"
distribution = "circle"
radius = 0.3
count = 6
axis = "cos"
[[montecarlo.dispersion]]
key = "thrust.misalignment_yaw_deg"
distribution = "circle"
radius = 0.3
count = 6
axis = "sin"
[[montecarlo.dispersion]]
key = "mass.cg_station_m"
apply = "offset"
distribution = "gaussian"
sigma = 0.05
)";

// Equal margins: the same number, or both infinite (no crossing).
::testing::AssertionResult SameMargin(double a, double b, double tol) {
  if (a == b || std::abs(a - b) <= tol) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << a << " vs " << b << " (tolerance " << tol << ")";
}

// The lift-off case and its tables in <scratch>/case, its campaign sections
// replaced by `extra`.
fs::path LiftoffCase(const std::string& extra, const std::string& folder = "case") {
  const fs::path dir = testing::ScratchDir(folder), src = fs::path(LVLIN_SOURCE_DIR) / "cases";
  for (const auto& e : fs::directory_iterator(src))
    if (e.path().filename().string().rfind("liftoff", 0) == 0 || e.path().filename() == "vega_slices.csv")
      fs::copy_file(e.path(), dir / e.path().filename());
  // The shipped case's own campaign sections give way to the test's.
  std::string text = ReadText(dir / "liftoff.toml");
  text = text.substr(0, text.find("# ---- Campaigns"));
  std::ofstream(dir / "liftoff.toml", std::ios::trunc) << text << extra;
  return dir / "liftoff.toml";
}

std::string Replace(std::string s, const std::string& from, const std::string& to) {
  const std::size_t at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return at == std::string::npos ? s : s.replace(at, from.size(), to);
}

// ---- Sweep -----------------------------------------------------------------

TEST(Sweep, PointsAreTheRunsOfTheirTimesAndDoNotDependOnJobs) {
  const fs::path c = LiftoffCase(kSweep);
  const fs::path root = c.parent_path();
  testing::RunResult r = RunLvlin("sweep liftoff.toml --out one --jobs 1 --no-plots", root);
  ASSERT_EQ(r.status, 0) << r.err;
  r = RunLvlin("sweep liftoff.toml --out two --jobs 2 --no-plots", root);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(ReadText(root / "one" / "sweep.csv"), ReadText(root / "two" / "sweep.csv"));
  EXPECT_EQ(ReadText(root / "one" / "modes.csv"), ReadText(root / "two" / "modes.csv"));

  // t = 0 is the case's own point; t = 1 s is the point `lvlin run` reaches
  // with reference = "simulation" (the same RK4 flight from 0 s).
  const CaseFile cf = LoadCaseFile(c);
  SweepOptions so;
  so.run.criteria = cf.criteria;
  so.plots = false;
  const SweepResult sweep = RunSweep(cf, so);
  ASSERT_EQ(sweep.points.size(), 3u);
  const std::vector<LoopVerdict> at0 = LoopVerdicts(RunCase(cf.vehicle, cf.analysis));
  AnalysisRequest at1_request = cf.analysis;
  at1_request.flight_time = 1.0;
  at1_request.reference = ReferenceKind::kSimulation;
  const std::vector<LoopVerdict> at1 = LoopVerdicts(RunCase(cf.vehicle, at1_request));
  ASSERT_EQ(sweep.points[0].verdicts.size(), 4u);
  for (std::size_t l = 0; l < 4; ++l) {
    EXPECT_EQ(sweep.points[0].verdicts[l].phase_margin_deg, at0[l].phase_margin_deg) << at0[l].loop;
    EXPECT_EQ(sweep.points[0].verdicts[l].gain_margin_lf_db, at0[l].gain_margin_lf_db) << at0[l].loop;
    EXPECT_TRUE(SameMargin(sweep.points[1].verdicts[l].phase_margin_deg, at1[l].phase_margin_deg, 1e-9)) << at1[l].loop;
    EXPECT_TRUE(SameMargin(sweep.points[1].verdicts[l].gain_margin_hf_db, at1[l].gain_margin_hf_db, 1e-9)) << at1[l].loop;
    EXPECT_TRUE(SameMargin(sweep.points[1].verdicts[l].gain_margin_lf_db, at1[l].gain_margin_lf_db, 1e-9)) << at1[l].loop;
    // Each loop's disk margin, as `lvlin run` reports it.
    EXPECT_EQ(sweep.points[0].verdicts[l].disk_alpha, at0[l].disk_alpha) << at0[l].loop;
    EXPECT_EQ(sweep.points[0].verdicts[l].disk_phase_margin_deg, at0[l].disk_phase_margin_deg) << at0[l].loop;
    EXPECT_NEAR(sweep.points[1].verdicts[l].disk_phase_margin_deg, at1[l].disk_phase_margin_deg, 1e-9) << at1[l].loop;
    EXPECT_NEAR(sweep.points[1].verdicts[l].disk_gain_margin_high_db, at1[l].disk_gain_margin_high_db, 1e-9);
  }
  // A disk margin guarantees gain and phase changes together, so it never
  // exceeds a classical margin of any crossing: disk PM <= PM, disk GM up <=
  // GM high, and the disk's gain reduction <= GM low (all loops stable here).
  for (const SweepPoint& p : sweep.points)
    for (const LoopVerdict& v : p.verdicts) {
      ASSERT_TRUE(v.closed_loop_stable) << v.loop;
      EXPECT_GT(v.disk_alpha, 0.05) << v.loop;
      EXPECT_GT(v.disk_phase_margin_deg, 1.0) << v.loop;
      EXPECT_LE(v.disk_phase_margin_deg, v.phase_margin_deg) << v.loop;
      EXPECT_LE(v.disk_gain_margin_high_db, v.gain_margin_hf_db) << v.loop;
      EXPECT_LE(-v.disk_gain_margin_low_db, v.gain_margin_lf_db) << v.loop;
    }
  // The margins move with flight time (mass, thrust and modes change).
  EXPECT_GT(std::abs(sweep.points[2].verdicts[0].gain_margin_lf_db - sweep.points[0].verdicts[0].gain_margin_lf_db), 1.0);
  const std::string csv = ReadText(root / "one" / "sweep.csv");
  EXPECT_EQ(csv.substr(0, csv.find('\n')),
            "flight_time_s,loop,status,closed_loop_stable,phase_margin_deg,phase_margin_freq_hz,delay_margin_s,"
            "gain_margin_hf_db,gain_margin_hf_freq_hz,gain_margin_lf_db,gain_margin_lf_freq_hz,disk_alpha,"
            "disk_gain_margin_low_db,disk_gain_margin_high_db,disk_phase_margin_deg,disk_freq_hz,violations,"
            "bending_modes,verdict");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 1 + 3 * 4);
}

// The shipped lift-off design (cases/liftoff.toml, README "Attitude control
// design") meets the default criteria at every time of the shipped sweep,
// 0 to 108 s every 6 s: every loop closed-loop stable, every margin and
// every bending mode's verdict passing, so --strict exits 0. Its gain
// schedule is what carries the tail-off: with the lift-off numbers held,
// the tail-off fails (the first bending modes, once their slope at the IMU
// has turned over).
TEST(Sweep, TheShippedLiftoffDesignPassesAtEverySweepTime) {
  const std::string shipped = ReadText(fs::path(LVLIN_SOURCE_DIR) / "cases" / "liftoff.toml");
  const std::size_t from = shipped.find("[sweep]\n"), to = shipped.find("\n# `lvlin montecarlo", from);
  ASSERT_NE(from, std::string::npos);
  ASSERT_NE(to, std::string::npos);
  const std::string sweep = shipped.substr(from, to - from);
  EXPECT_NE(sweep.find("stop_s = 108.0\ncount = 19"), std::string::npos) << sweep;
  const fs::path c = LiftoffCase("\n" + sweep + "\n");
  const testing::RunResult r = RunLvlin("sweep liftoff.toml --out s --strict --no-plots", c.parent_path());
  ASSERT_EQ(r.status, 0) << r.err << r.out;
  const std::string csv = ReadText(c.parent_path() / "s" / "sweep.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 1 + 19 * 4);
  EXPECT_EQ(csv.find(",fail\n"), std::string::npos) << csv;
  EXPECT_EQ(csv.find(",no,"), std::string::npos) << csv;
  const std::string modes = ReadText(c.parent_path() / "s" / "modes.csv");
  EXPECT_EQ(modes.find(",fail\n"), std::string::npos) << modes;
  EXPECT_NE(modes.find("\n108,gnc.pitch,mode.pitch1,"), std::string::npos) << modes;

  // Unscheduled (the lift-off numbers held to the end), the tail-off fails.
  std::string held = ReadText(c);
  // The schedules' knots moved past the flight: each channel's gains and
  // its low-pass (the extra space aligns the filter schedule's columns).
  for (int channel = 0; channel < 2; ++channel)
    for (const char* knots : {"time_s = [86.0, 94.0]", "time_s  = [86.0, 94.0]"})
      held = Replace(held, knots, std::string(knots).replace(std::string(knots).find('['), 12, "[200.0, 201.0]"));
  held = Replace(held, "start_s = 0.0\nstop_s = 108.0\ncount = 19", "flight_times_s = [90.0, 102.0, 108.0]");
  std::ofstream(c, std::ios::trunc) << held;
  const testing::RunResult h = RunLvlin("sweep liftoff.toml --out h --strict --no-plots", c.parent_path());
  EXPECT_EQ(h.status, 3) << h.err << h.out;
  const std::string held_csv = ReadText(c.parent_path() / "h" / "sweep.csv");
  EXPECT_NE(held_csv.find("\n102,gnc.pitch,"), std::string::npos);
  EXPECT_NE(held_csv.find(",fail\n"), std::string::npos) << held_csv;
}

TEST(Sweep, StrictExitsThreeOnAFailedVerdict) {
  // The lift-off GNC loops have a phase margin of 37.7 deg: a demanding
  // 45 deg criterion fails them, a failed verdict, not an error.
  const fs::path c = LiftoffCase("\n[criteria]\nrigid_phase_margin_deg = 45.0\n\n[sweep]\nflight_times_s = [0.0]\n");
  testing::RunResult r = RunLvlin("sweep liftoff.toml --out s --strict --no-plots", c.parent_path());
  EXPECT_EQ(r.status, 3) << r.err;
  EXPECT_TRUE(fs::exists(c.parent_path() / "s" / "sweep.csv"));
  r = RunLvlin("run liftoff.toml --out r --strict --no-plots", c.parent_path());
  EXPECT_EQ(r.status, 3) << r.err;
  r = RunLvlin("run liftoff.toml --out r2 --no-plots", c.parent_path());
  EXPECT_EQ(r.status, 0) << r.err;
}

TEST(Sweep, BadSectionsNameFileLineAndKey) {
  struct Bad {
    std::string section, message;
  };
  const std::vector<Bad> cases = {
      {"[sweep]\nflight_times_s = [0.0, 2.0, 1.0]\n",
       ": sweep.flight_times_s: must be strictly increasing, got 1 s after 2 s"},
      {"[sweep]\nflight_times_s = [0.0]\ncount = 3\n", ": sweep.count: give flight_times_s or start_s/stop_s/count, not both"},
      {"[sweep]\nstart_s = 0.0\nstop_s = 10.0\ncount = 0\n", ": sweep.count: must be at least 1, got 0"},
      {"[sweep]\nstart_s = 5.0\nstop_s = 1.0\ncount = 3\n", ": sweep.stop_s: must exceed start_s (5 s), got 1 s"},
      {"[sweep]\nflight_times_s = []\n", ": sweep.flight_times_s: names no flight time"},
      {"[sweep]\nflight_times_s = [1.0]\nsave_modls = true\n", ": sweep.save_modls: unknown key; did you mean 'save_models'?"},
  };
  for (const Bad& b : cases) {
    const fs::path c = LiftoffCase("\n" + b.section, "bad");
    const testing::RunResult r = RunLvlin("sweep liftoff.toml --out s", c.parent_path());
    EXPECT_EQ(r.status, 2) << b.section;
    EXPECT_NE(r.err.find(b.message), std::string::npos) << r.err;
    EXPECT_EQ(r.err.rfind("lvlin: error: liftoff.toml:", 0), 0u) << r.err;
    EXPECT_FALSE(fs::exists(c.parent_path() / "s"));
  }
  const fs::path c = LiftoffCase("", "none");
  const testing::RunResult r = RunLvlin("sweep liftoff.toml --out s", c.parent_path());
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err, "lvlin: error: liftoff.toml: sweep: the case has no [sweep] section (flight_times_s, or start_s, "
                   "stop_s and count)\n");
}

// ---- Dispersions --------------------------------------------------------------

TEST(Dispersion, CaseTextSetsOffsetsAndScalesKeysAndColumns) {
  const fs::path c = LiftoffCase(kMonteCarlo);
  const CaseFile cf = LoadCaseFile(c);
  ASSERT_TRUE(cf.montecarlo);
  const std::vector<DispersionSpec>& d = cf.montecarlo->dispersions;
  ASSERT_EQ(d.size(), 3u);
  // Sample k of the circle: pitch = r cos(2 pi k / 6), yaw = r sin(2 pi k / 6).
  for (std::uint64_t k = 0; k < 6; ++k) {
    const std::vector<double> v = DrawSample(d, 7, k, 6);
    EXPECT_NEAR(v[0], 0.3 * std::cos(2 * std::numbers::pi * k / 6.0), 1e-15);
    EXPECT_NEAR(v[1], 0.3 * std::sin(2 * std::numbers::pi * k / 6.0), 1e-15);
  }
  const std::string text = DispersedCaseText(cf.text, "liftoff.toml", c.parent_path(), d, {0.25, -0.1, 0.5});
  const CaseFile sample = LoadCaseText(text, "sample", c.parent_path(), "sample");
  constexpr double kDeg = std::numbers::pi / 180.0;
  EXPECT_NEAR(sample.vehicle.thrust.misalignment_pitch, 0.25 * kDeg, 1e-15);
  EXPECT_NEAR(sample.vehicle.thrust.misalignment_yaw, -0.1 * kDeg, 1e-15);
  // The CG column of the CSV table moved by +0.5 m at every row.
  for (double t : {0.0, 30.0, 100.0})
    EXPECT_NEAR(sample.vehicle.mass.cg_station(t), cf.vehicle.mass.cg_station(t) + 0.5, 1e-12) << t;
  // A scale of the same column, and a column given `set`, which is refused.
  DispersionSpec scale = d[2];
  scale.apply = DispersionApply::kScale;
  const CaseFile scaled =
      LoadCaseText(DispersedCaseText(cf.text, "x", c.parent_path(), {scale}, {1.1}), "s", c.parent_path(), "s");
  EXPECT_NEAR(scaled.vehicle.mass.cg_station(0.0), 1.1 * cf.vehicle.mass.cg_station(0.0), 1e-12);
  DispersionSpec set = d[2];
  set.apply = DispersionApply::kSet;
  set.where = {"liftoff.toml", 9, "montecarlo.dispersion[2].key"};
  try {
    DispersedCaseText(cf.text, "x", c.parent_path(), {set}, {1.0});
    ADD_FAILURE() << "no throw";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), "liftoff.toml:9: montecarlo.dispersion[2].key: 'mass.cg_station_m' is a table "
                                     "column; it takes apply = \"offset\" or \"scale\"");
  }
}

// A bending mode's frequency and damping ratio, dispersed by mode name:
// written into [modes.adjust.<mode>] (scales multiply, offsets add) and so
// changed in every flight condition of the modal data.
TEST(Dispersion, ModeFrequencyAndDampingByScaleAndOffset) {
  const fs::path c = LiftoffCase("");
  const CaseFile cf = LoadCaseFile(c);
  const InputLocation where{"liftoff.toml", 40, "montecarlo.dispersion[0].key"};
  auto spec = [&](const std::string& key, DispersionApply apply) {
    DispersionSpec d;
    d.key = key;
    d.apply = apply;
    d.where = where;
    return d;
  };
  const std::vector<DispersionSpec> d = {spec("modes.pitch1.freq_hz", DispersionApply::kScale),
                                         spec("modes.pitch1.freq_hz", DispersionApply::kScale),
                                         spec("modes.pitch1.freq_hz", DispersionApply::kOffset),
                                         spec("modes.yaw2.damping_ratio", DispersionApply::kScale),
                                         spec("modes.yaw2.damping_ratio", DispersionApply::kOffset)};
  const std::string text = DispersedCaseText(cf.text, "liftoff.toml", c.parent_path(), d, {1.2, 0.9, 0.1, 2.0, 0.003});
  EXPECT_NE(text.find("[modes.adjust.pitch1]"), std::string::npos) << text;
  const CaseFile sample = LoadCaseText(text, "sample", c.parent_path(), "sample");
  ASSERT_TRUE(sample.vehicle.modes && cf.vehicle.modes);
  for (std::size_t k = 0; k < cf.vehicle.modes->conditions.size(); ++k)
    for (std::size_t m = 0; m < cf.vehicle.modes->conditions[k].modes.size(); ++m) {
      const BendingMode& before = cf.vehicle.modes->conditions[k].modes[m];
      const BendingMode& after = sample.vehicle.modes->conditions[k].modes[m];
      const double f = before.omega_rad_s / (2 * std::numbers::pi), z = before.damping_ratio;
      EXPECT_NEAR(after.omega_rad_s / (2 * std::numbers::pi), before.name == "pitch1" ? 1.2 * 0.9 * f + 0.1 : f,
                  1e-12 * f)
          << before.name;
      EXPECT_NEAR(after.damping_ratio, before.name == "yaw2" ? 2.0 * z + 0.003 : z, 1e-15) << before.name;
    }
  EXPECT_EQ(testing::InputErrorOf([&] {
              DispersedCaseText(cf.text, "x", c.parent_path(), {spec("modes.pitch1.freq_hz", DispersionApply::kSet)},
                                {5.0});
            }),
            "liftoff.toml:40: montecarlo.dispersion[0].key: 'modes.pitch1.freq_hz': a mode's frequency is given per "
            "flight condition; it takes apply = \"scale\" or \"offset\"");
}

// ---- Monte Carlo -------------------------------------------------------------

TEST(MonteCarlo, ThreadsShardsAndResumeGiveTheSameBytes) {
  const fs::path c = LiftoffCase(kMonteCarlo);
  const fs::path root = c.parent_path();
  ASSERT_EQ(RunLvlin("montecarlo liftoff.toml --out j1 --jobs 1 --no-plots", root).status, 0);
  testing::RunResult r = RunLvlin("montecarlo liftoff.toml --out j2 --jobs 2 --no-plots", root);
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string samples = ReadText(root / "j1" / "samples.csv");
  EXPECT_EQ(ReadText(root / "j2" / "samples.csv"), samples);
  EXPECT_EQ(ReadText(root / "j2" / "summary.json"), ReadText(root / "j1" / "summary.json"));
  EXPECT_EQ(std::count(samples.begin(), samples.end(), '\n'), 7);

  // Two shards, then a merge: the single run's bytes.
  r = RunLvlin("montecarlo liftoff.toml --out p1 --shard 1/2 --no-plots", root);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("campaign incomplete"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(root / "p1" / "samples.csv"));
  ASSERT_EQ(RunLvlin("montecarlo liftoff.toml --out p2 --shard 2/2 --no-plots", root).status, 0);
  r = RunLvlin("merge p1 p2 --out merged --no-plots", root);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(ReadText(root / "merged" / "samples.csv"), samples);
  EXPECT_EQ(ReadText(root / "merged" / "samples.json"), ReadText(root / "j1" / "samples.json"));
  EXPECT_EQ(ReadText(root / "merged" / "summary.json"), ReadText(root / "j1" / "summary.json"));

  // Resume: a lost sample is recomputed, the others are kept.
  fs::remove(root / "j1" / "samples" / "000000004.json");
  r = RunLvlin("montecarlo liftoff.toml --out j1 --no-plots", root);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find(": 1 sample computed, 5 already done"), std::string::npos) << r.out;
  EXPECT_EQ(ReadText(root / "j1" / "samples.csv"), samples);
}

#ifdef LVLIN_MPI_EXE
// The MPI entry on 2 local ranks: rank 0 deals the samples, both compute;
// the tables are the threaded run's, byte for byte.
TEST(MonteCarlo, MpiOnTwoRanksWritesTheThreadedRunsBytes) {
  const fs::path c = LiftoffCase(kMonteCarlo);
  const fs::path root = c.parent_path();
  ASSERT_EQ(RunLvlin("montecarlo liftoff.toml --out threads --jobs 2 --no-plots", root).status, 0);
  const std::string mpi = std::string("'") + LVLIN_MPIEXEC + "' --allow-run-as-root --oversubscribe -n 2 '" +
                          LVLIN_MPI_EXE + "' montecarlo liftoff.toml --out mpi --no-plots";
  const int raw = std::system(("cd '" + root.string() + "' && " + mpi + " >mpi.out 2>mpi.err").c_str());
  ASSERT_TRUE(WIFEXITED(raw) && WEXITSTATUS(raw) == 0) << ReadText(root / "mpi.err");
  EXPECT_NE(ReadText(root / "mpi.out").find("on 2 ranks: 6 samples computed"), std::string::npos)
      << ReadText(root / "mpi.out");
  EXPECT_EQ(ReadText(root / "mpi" / "samples.csv"), ReadText(root / "threads" / "samples.csv"));
  EXPECT_EQ(ReadText(root / "mpi" / "summary.json"), ReadText(root / "threads" / "summary.json"));
  // Bad input on every rank: exit 2, one message.
  const int bad = std::system(("cd '" + root.string() + "' && '" + LVLIN_MPIEXEC +
                               "' --allow-run-as-root --oversubscribe -n 2 '" + LVLIN_MPI_EXE +
                               "' montecarlo liftoff.toml --out mpi --seed 9 >bad.out 2>bad.err")
                                  .c_str());
  EXPECT_TRUE(WIFEXITED(bad) && WEXITSTATUS(bad) == 2) << ReadText(root / "bad.err");
  EXPECT_NE(ReadText(root / "bad.err")
                .find("lvlin-mpi: error: mpi: holds another campaign (its seed (7 there, 9 here) differs)"),
            std::string::npos)
      << ReadText(root / "bad.err");
}
#endif

// [montecarlo.simulation]: each sample flown (RK4, 1 ms) and its peaks taken
// every 5 ms over the window. Checked against `lvlin simulate` of the
// sample's standalone case with the same integrator: its 10 ms log is a
// subset of the campaign's 5 ms one, so each campaign peak is at least the
// simulate peak (to the CSV's digits) and, for these slow signals, within
// 2 % of it.
const char* kFlight = R"(
[montecarlo.simulation]
t1_s = 2.0
window_start_s = 0.5
method = "rk4"
peaks = ["nozzle.pitch", "gnc.channel_cmd", "piston1.pos", "piston1.rate", "q_alpha"]
[montecarlo.simulation.limits]
"piston1.pos" = 0.141
"nozzle.pitch" = 1e-4
)";

double PeakOfColumn(const std::string& csv, const std::string& column, double from_s) {
  std::istringstream in(csv);
  std::string line, cell;
  std::getline(in, line);
  std::istringstream header(line);
  int col = -1, k = 0;
  while (std::getline(header, cell, ',')) {
    if (cell.rfind(column + "[", 0) == 0) col = k;
    ++k;
  }
  EXPECT_GE(col, 0) << column;
  double peak = 0.0;
  while (std::getline(in, line)) {
    std::vector<double> v;
    std::istringstream row(line);
    while (std::getline(row, cell, ',')) v.push_back(std::stod(cell));
    if (col >= 0 && v[0] >= from_s - 1e-9) peak = std::max(peak, std::abs(v[static_cast<std::size_t>(col)]));
  }
  return peak;
}

TEST(MonteCarlo, EachSampleFliesAndItsPeaksAreTheFlightsOwn) {
  // The flights alone (linear = false) but for one sample run both ways.
  const fs::path c = LiftoffCase(
      Replace(Replace(kMonteCarlo, "samples = 6", "samples = 2"), "seed = 7", "seed = 7\nlinear = false") + kFlight);
  const fs::path root = c.parent_path();
  testing::RunResult r = RunLvlin("montecarlo liftoff.toml --out mc --no-plots", root);
  ASSERT_EQ(r.status, 0) << r.err;
  const CaseFile cf = LoadCaseFile(c);
  ASSERT_TRUE(cf.montecarlo && cf.montecarlo->flight);
  EXPECT_EQ(cf.montecarlo->flight_peaks,
            std::vector<std::string>({"nozzle.pitch", "gnc.pitch_cmd", "gnc.yaw_cmd", "gnc.roll_cmd", "piston1.pos",
                                      "piston1.rate", "q_alpha"}));
  const SampleRecord rec = RunSample(cf, *cf.montecarlo, 1, {});
  ASSERT_EQ(rec.flight_status, "ok") << rec.flight_message;
  ASSERT_EQ(rec.flight_peaks.size(), 7u);
  // The 0.3 deg misalignment needs more than 1e-4 rad of nozzle: that limit fails the flight.
  EXPECT_FALSE(rec.flight_pass);
  EXPECT_NE(rec.flight_message.find("nozzle.pitch peak"), std::string::npos) << rec.flight_message;
  EXPECT_FALSE(rec.pass);

  ASSERT_EQ(RunLvlin("montecarlo liftoff.toml --out one --sample 1 --no-plots", root).status, 0);
  r = RunLvlin("simulate one/sample_1.toml --t1 2 --method rk4 --out sim --no-plots", root);
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string log = ReadText(root / "sim" / "signals.csv");
  const std::vector<std::string> direct = {"nozzle.pitch", "gnc.pitch_cmd", "gnc.yaw_cmd", "gnc.roll_cmd",
                                           "piston1.pos"};
  for (std::size_t k = 0; k < direct.size(); ++k) {
    const double sim = PeakOfColumn(log, direct[k], 0.5);
    EXPECT_GE(rec.flight_peaks[k], sim * (1 - 1e-8)) << direct[k];  // the CSV's digits
    EXPECT_LE(rec.flight_peaks[k], sim * 1.02 + 1e-15) << direct[k];
  }
  EXPECT_GT(rec.flight_peaks[0], 1e-4);
  EXPECT_GT(rec.flight_peaks[5], 0.0);  // the stroke rate
  EXPECT_GT(rec.flight_peaks[6], 0.0);  // q alpha (the vehicle is rising: q > 0)
  // The tables: the peak columns, the flight's verdict, and the record's values.
  const std::string samples = ReadText(root / "mc" / "samples.csv");
  const std::string header = samples.substr(0, samples.find('\n'));
  EXPECT_NE(header.find(",flight.status,flight.peak.nozzle.pitch,flight.peak.gnc.pitch_cmd,"), std::string::npos)
      << header;
  EXPECT_NE(header.find(",flight.peak.q_alpha,flight.verdict,flight.message,verdict"), std::string::npos) << header;
  EXPECT_NE(ReadText(root / "mc" / "summary.md").find("Flight (t1 2 s, window from 0.5 s, rk4 step 0.001 s"),
            std::string::npos);
  EXPECT_EQ(samples.find("gnc.pitch."), std::string::npos);  // no linear verdicts
  EXPECT_TRUE(rec.verdicts.empty());
  EXPECT_EQ(rec.pass, rec.flight_pass);

  // With the linear verdicts too: the same flight, and both decide the pass.
  MonteCarloRequest both = *cf.montecarlo;
  both.linear = true;
  const SampleRecord with_linear = RunSample(cf, both, 1, {});
  EXPECT_EQ(with_linear.verdicts.size(), 4u);
  EXPECT_EQ(with_linear.flight_peaks, rec.flight_peaks);
  EXPECT_FALSE(with_linear.pass);
}

TEST(MonteCarlo, BadFlightRequestsNameFileLineAndKey) {
  struct Bad {
    std::string from, to, message;
  };
  const std::vector<Bad> cases = {
      {"\"q_alpha\"]", "\"q_alpha\", \"nozle.pitch\"]",
       ": montecarlo.simulation.peaks: unknown signal 'nozle.pitch'; closest known: nozzle.pitch"},
      {"t1_s = 2.0", "t1_s = -1.0", ": montecarlo.simulation.t1_s: must be after initial.time_s (0 s), got -1 s"},
      {"window_start_s = 0.5", "window_start_s = 2.0",
       ": montecarlo.simulation.window_start_s: must be in [initial.time_s, t1_s) = [0, 2) s, got 2 s"},
      {"\"piston1.pos\" = 0.141", "\"piston2.pos\" = 0.141",
       ": montecarlo.simulation.limits.piston2.pos: 'piston2.pos' is not one of the flight's peaks; closest "
       "known: piston1.pos"},
      {"method = \"rk4\"", "method = \"euler\"", ": montecarlo.simulation.method: "},
      {"method = \"rk4\"", "method = \"rk4\"\nstep_s = 1e-12",
       ": montecarlo.simulation.step_s: a run from 0 s to 2 s in steps of 1e-12 s takes 2e+12 integration steps, "
       "more than the limit of 100000000"},
  };
  {
    // linear = false without a flight: nothing to compute.
    const fs::path c = LiftoffCase(Replace(kMonteCarlo, "seed = 7", "seed = 7\nlinear = false"), "nothing");
    const testing::RunResult r = RunLvlin("montecarlo liftoff.toml --out mc", c.parent_path());
    EXPECT_EQ(r.status, 2);
    EXPECT_NE(r.err.find(": montecarlo.linear: false leaves nothing to compute per sample without a "
                         "[montecarlo.simulation] flight"),
              std::string::npos)
        << r.err;
  }
  for (const Bad& b : cases) {
    const fs::path c = LiftoffCase(kMonteCarlo + Replace(kFlight, b.from, b.to), "bad");
    const testing::RunResult r = RunLvlin("montecarlo liftoff.toml --out mc", c.parent_path());
    EXPECT_EQ(r.status, 2) << b.to;
    EXPECT_NE(r.err.find(b.message), std::string::npos) << r.err;
    EXPECT_EQ(r.err.rfind("lvlin: error: liftoff.toml:", 0), 0u) << r.err;
    EXPECT_FALSE(fs::exists(c.parent_path() / "mc")) << b.to;
  }
}

TEST(MonteCarlo, OneSampleRerunsAsAStandaloneCase) {
  const fs::path c = LiftoffCase(kMonteCarlo);
  const fs::path root = c.parent_path();
  testing::RunResult r = RunLvlin("montecarlo liftoff.toml --out one --sample 2 --no-plots", root);
  ASSERT_EQ(r.status, 0) << r.err;
  ASSERT_TRUE(fs::exists(root / "one" / "sample_2.toml"));
  // The standalone case runs anywhere (its tables are absolute paths) and
  // gives the sample's verdicts.
  fs::create_directories(root / "elsewhere");
  fs::copy_file(root / "one" / "sample_2.toml", root / "elsewhere" / "s2.toml");
  const CaseFile s2 = LoadCaseFile(root / "elsewhere" / "s2.toml");
  const std::vector<LoopVerdict> v = LoopVerdicts(RunCase(s2.vehicle, s2.analysis));
  const CaseFile cf = LoadCaseFile(c);
  const SampleRecord rec = RunSample(cf, *cf.montecarlo, 2, {});
  ASSERT_EQ(rec.status, "ok") << rec.message;
  ASSERT_EQ(rec.verdicts.size(), v.size());
  for (std::size_t l = 0; l < v.size(); ++l) EXPECT_EQ(rec.verdicts[l].phase_margin_deg, v[l].phase_margin_deg);
  // A misaligned thrust changes the trim, hence the margins, a little.
  const std::vector<LoopVerdict> nominal = LoopVerdicts(RunCase(cf.vehicle, cf.analysis));
  EXPECT_NE(rec.verdicts[0].phase_margin_deg, nominal[0].phase_margin_deg);
  EXPECT_NEAR(rec.verdicts[0].phase_margin_deg, nominal[0].phase_margin_deg, 1.0);
}

TEST(MonteCarlo, ABadSampleIsARowNotTheEndOfTheCampaign) {
  // Scaling the nozzle stiffness by a uniform factor in [-1, 1]: samples with
  // a negative stiffness are refused by the case loader, the others run.
  const fs::path c = LiftoffCase(R"(
[montecarlo]
samples = 4
seed = 3
[[montecarlo.dispersion]]
key = "nozzle.stiffness_Nm_rad"
apply = "scale"
distribution = "grid"
min = -1.0
max = 1.0
count = 4
)");
  const testing::RunResult r = RunLvlin("montecarlo liftoff.toml --out mc --no-plots --strict", c.parent_path());
  EXPECT_EQ(r.status, 3) << r.err;
  const std::string csv = ReadText(c.parent_path() / "mc" / "samples.csv");
  EXPECT_NE(csv.find("\n0,failed,"), std::string::npos) << csv;
  EXPECT_NE(csv.find("\n0,failed,\"liftoff.toml (sample 0):240: nozzle.stiffness_Nm_rad: must be non-negative, got "
                     "-870900\",-1,"),
            std::string::npos)
      << csv;
  EXPECT_NE(csv.find("\n3,ok,,1,"), std::string::npos) << csv;
  const std::string summary = ReadText(c.parent_path() / "mc" / "summary.json");
  EXPECT_NE(summary.find("\"incomplete_samples\": 2"), std::string::npos) << summary;
}

// Each sample swept over the sweep's times on its own flight: the points are
// the sweeps of the samples' own cases, and the envelope holds their
// smallest, median and largest margins at each time.
TEST(MonteCarlo, SweptSamplesGiveTheMarginEnvelope) {
  const fs::path c = LiftoffCase(kSweep + Replace(kMonteCarlo, "seed = 7", "seed = 7\nsweep = true"));
  const fs::path root = c.parent_path();
  testing::RunResult r = RunLvlin("montecarlo liftoff.toml --out mc --jobs 2", root);
  ASSERT_EQ(r.status, 0) << r.err;
  const CaseFile cf = LoadCaseFile(c);
  ASSERT_TRUE(cf.montecarlo && cf.montecarlo->sweep);
  std::vector<SampleRecord> records;
  for (auto& [i, rec] : LoadSampleRecords(root / "mc")) records.push_back(rec);
  ASSERT_EQ(records.size(), 6u);
  // The records are the samples' own (RunSample), as written.
  EXPECT_EQ(RunSample(cf, *cf.montecarlo, 4, {}).sweep[2].verdicts[0].phase_margin_deg,
            records[4].sweep[2].verdicts[0].phase_margin_deg);
  // Sample 4's points are `lvlin sweep` of its standalone case.
  ASSERT_EQ(RunLvlin("montecarlo liftoff.toml --out one --sample 4 --no-plots", root).status, 0);
  const CaseFile s4 = LoadCaseFile(root / "one" / "sample_4.toml");
  SweepOptions so;
  so.run.criteria = s4.criteria;
  so.plots = false;
  const SweepResult sweep = RunSweep(s4, so);
  ASSERT_EQ(records[4].sweep_status, "ok") << records[4].sweep_message;
  ASSERT_EQ(records[4].sweep.size(), 3u);
  for (std::size_t k = 0; k < 3; ++k) {
    ASSERT_EQ(records[4].sweep[k].verdicts.size(), 4u);
    EXPECT_EQ(records[4].sweep[k].flight_time_s, sweep.points[k].flight_time_s);
    for (std::size_t l = 0; l < 4; ++l) {
      EXPECT_EQ(records[4].sweep[k].verdicts[l].phase_margin_deg, sweep.points[k].verdicts[l].phase_margin_deg);
      EXPECT_EQ(records[4].sweep[k].verdicts[l].gain_margin_lf_db, sweep.points[k].verdicts[l].gain_margin_lf_db);
    }
  }
  // The t = 0 point is the sample's own single-point run.
  for (std::size_t l = 0; l < 4; ++l)
    EXPECT_EQ(records[4].sweep[0].verdicts[l].phase_margin_deg, records[4].verdicts[l].phase_margin_deg);
  // The envelope: a row per time and loop; its minimum, median and maximum
  // phase margin are those of the six samples' points.
  const std::string csv = ReadText(root / "mc" / "envelope.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 1 + 3 * 4);
  EXPECT_EQ(csv.substr(0, csv.find(',', csv.find(',', csv.find(',', csv.find(',') + 1) + 1) + 1)),
            "flight_time_s,loop,samples,failures");
  CampaignTable envelope = EnvelopeTable(IdentityOf(cf, *cf.montecarlo), records);
  EXPECT_EQ(envelope.Csv(), csv);
  const std::vector<double> pm_min = envelope.Numbers("phase_margin_deg.min"),
                            pm_med = envelope.Numbers("phase_margin_deg.median"),
                            pm_max = envelope.Numbers("phase_margin_deg.max"),
                            pm_at = envelope.Numbers("phase_margin_deg.min_sample"),
                            n = envelope.Numbers("samples");
  for (std::size_t k = 0; k < 3; ++k)
    for (std::size_t l = 0; l < 4; ++l) {
      std::vector<double> pm;
      for (const SampleRecord& rec : records) pm.push_back(rec.sweep[k].verdicts[l].phase_margin_deg);
      const std::size_t row = 4 * k + l;
      const auto lo = std::min_element(pm.begin(), pm.end());
      EXPECT_EQ(n[row], 6.0);
      EXPECT_EQ(pm_min[row], *lo);
      EXPECT_EQ(pm_at[row], static_cast<double>(lo - pm.begin()));
      EXPECT_EQ(pm_max[row], *std::max_element(pm.begin(), pm.end()));
      std::sort(pm.begin(), pm.end());
      EXPECT_DOUBLE_EQ(pm_med[row], 0.5 * (pm[2] + pm[3]));
      EXPECT_LT(pm_min[row], pm_max[row]);  // the dispersions move the margins
    }
  // The samples table says how many times each sample fails; the plots exist.
  const std::string samples = ReadText(root / "mc" / "samples.csv");
  EXPECT_NE(samples.find(",sweep.status,sweep.failed_times,sweep.verdict,sweep.message,verdict\n"), std::string::npos);
  for (const char* loop : {"gnc.pitch", "gnc.yaw", "actuator.piston1", "actuator.piston2"})
    EXPECT_TRUE(fs::exists(root / "mc" / (std::string("envelope_") + loop + ".png"))) << loop;
  const std::string summary = ReadText(root / "mc" / "summary.md");
  EXPECT_NE(summary.find("## Margin envelope over flight time"), std::string::npos);
  // Without a [sweep] section, or with linear = false: bad input at the key.
  {
    const fs::path bad = LiftoffCase(Replace(kMonteCarlo, "seed = 7", "seed = 7\nsweep = true"), "nosweep");
    r = RunLvlin("montecarlo liftoff.toml --out mc", bad.parent_path());
    EXPECT_EQ(r.status, 2);
    EXPECT_NE(r.err.find(": montecarlo.sweep: true sweeps every sample over the [sweep] flight times, and the case "
                         "has no [sweep] section"),
              std::string::npos)
        << r.err;
    EXPECT_FALSE(fs::exists(bad.parent_path() / "mc"));
  }
  {
    const fs::path bad = LiftoffCase(kSweep + Replace(kMonteCarlo, "seed = 7", "seed = 7\nsweep = true\nlinear = false") +
                                         kFlight,
                                     "nolinear");
    r = RunLvlin("montecarlo liftoff.toml --out mc", bad.parent_path());
    EXPECT_EQ(r.status, 2);
    EXPECT_NE(r.err.find(": montecarlo.sweep: true needs the linear analysis, which linear = false turns off"),
              std::string::npos)
        << r.err;
  }
}

TEST(MonteCarlo, BadInputExitsTwoAndWritesNothing) {
  struct Bad {
    std::string from, to, message;
  };
  const std::vector<Bad> cases = {
      {"sigma = 0.05", "sigma = -1", ": montecarlo.dispersion[2].sigma: sigma must be >= 0, got -1"},
      {"samples = 6", "samples = 0", ": montecarlo.samples: must be at least 1, got 0"},
      {"key = \"mass.cg_station_m\"", "key = \"mass.cg_statoin_m\"",
       ": montecarlo.dispersion[2].key: 'mass.cg_statoin_m' is not in the case file; did you mean "
       "'mass.cg_station_m'?"},
      {"key = \"thrust.misalignment_pitch_deg\"", "key = \"thrust.misalignmnt_pitch_deg\"",
       ": montecarlo.dispersion[0].key: 'thrust.misalignmnt_pitch_deg' is not a key the case accepts: unknown key; "
       "did you mean 'misalignment_pitch_deg'?"},
      {"key = \"thrust.misalignment_yaw_deg\"", "key = \"case.name\"",
       ": montecarlo.dispersion[1].key: 'case.name' is a string; only numbers and table columns can be dispersed"},
      {"key = \"mass.cg_station_m\"", "key = \"modes.pitch9.freq_hz\"",
       ": montecarlo.dispersion[2].key: 'modes.pitch9.freq_hz' is not a key the case accepts: no mode of the "
       "condition at t = 0 s is named 'pitch9'; closest known: pitch1 pitch2 pitch3"},
      {"sigma = 0.05", "sigma = 0.05\ntruncate = [0.1, 0.2]",
       ": montecarlo.dispersion[2].truncate: truncation interval [0.1, 0.2] excludes the mean 0"},
  };
  for (const Bad& b : cases) {
    const fs::path c = LiftoffCase(Replace(kMonteCarlo, b.from, b.to), "bad");
    const testing::RunResult r = RunLvlin("montecarlo liftoff.toml --out mc", c.parent_path());
    EXPECT_EQ(r.status, 2) << b.to;
    EXPECT_NE(r.err.find(b.message), std::string::npos) << r.err;
    EXPECT_EQ(r.err.rfind("lvlin: error: liftoff.toml:", 0), 0u) << r.err;
    EXPECT_FALSE(fs::exists(c.parent_path() / "mc")) << b.to;
  }
  const fs::path c = LiftoffCase(kMonteCarlo, "other");
  const fs::path root = c.parent_path();
  testing::RunResult r = RunLvlin("montecarlo liftoff.toml --out mc --shard 3/2", root);
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err, "lvlin: error: --shard: must be K/N with 1 <= K <= N (e.g. 3/16), got '3/2'\n");
  ASSERT_EQ(RunLvlin("montecarlo liftoff.toml --out mc --shard 1/2 --no-plots", root).status, 0);
  // The same folder for another seed: another campaign, refused.
  r = RunLvlin("montecarlo liftoff.toml --out mc --seed 8", root);
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err, "lvlin: error: mc: holds another campaign (its seed (7 there, 8 here) differs); choose another "
                   "--out, or remove the folder to start again\n");
  ASSERT_EQ(RunLvlin("montecarlo liftoff.toml --out s8 --seed 8 --shard 2/2 --no-plots", root).status, 0);
  r = RunLvlin("merge mc s8 --out m", root);
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err, "lvlin: error: s8: belongs to another campaign than mc (case, seed, sample count or dispersions "
                   "differ)\n");
  r = RunLvlin("merge mc --out m", root);
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err, "lvlin: error: merge: the parts hold 3 of 6 samples; missing 1, 3, 5\n");
  EXPECT_FALSE(fs::exists(root / "m"));
}

}  // namespace
}  // namespace lvlin
