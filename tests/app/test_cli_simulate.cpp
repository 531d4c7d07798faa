// `lvlin simulate` as a user runs it:
//   * --t0 after the case's initial time is reached by flying there: the
//     state at t0 is the one a flight from the initial time gives (the
//     lift-off case at t0 = 2 s moves, it no longer sits on the pad with the
//     thrust of t0); a --t0 before it is refused with one message;
//   * the figures (attitude, pistons, local angles, hinge loads, modal
//     coordinates) are written through the report's plotting code, their
//     plots.gp redraws them from the output folder, --no-plots writes only
//     signals.csv.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "app/plots.h"
#include "tests/utilities/run_lvlin.h"

namespace lvlin {
namespace {

namespace fs = std::filesystem;
using lvlin::testing::FreshTempDir;
using lvlin::testing::ReadText;
using lvlin::testing::RunLvlin;

using testing::kCasesDir;
using testing::kLiftoffCase;
const std::string kMaxq = kCasesDir + "/maxq.toml";

/// signals.csv: the header and the rows of numbers.
struct Csv {
  std::vector<std::string> header;
  std::vector<std::vector<double>> rows;
  int column(const std::string& name) const {
    for (std::size_t i = 0; i < header.size(); ++i)
      if (header[i] == name) return static_cast<int>(i);
    ADD_FAILURE() << "no column " << name;
    return 0;
  }
};

Csv ReadCsv(const fs::path& file) {
  Csv c;
  std::ifstream in(file);
  std::string line, cell;
  std::getline(in, line);
  for (std::stringstream s(line); std::getline(s, cell, ',');) c.header.push_back(cell);
  while (std::getline(in, line)) {
    std::vector<double> row;
    for (std::stringstream s(line); std::getline(s, cell, ',');) row.push_back(std::stod(cell));
    c.rows.push_back(row);
  }
  return c;
}

TEST(CliSimulate, LaterStartIsReachedByFlyingFromTheInitialTime) {
  const fs::path dir = FreshTempDir("simulate_t0");
  const auto flown = RunLvlin("simulate '" + kLiftoffCase + "' --out late --t0 2 --t1 2.05 --no-plots", dir);
  ASSERT_EQ(flown.status, 0) << flown.err;
  EXPECT_NE(flown.out.find("flown from the initial time 0 s to t0 first (2000 steps"), std::string::npos)
      << flown.out;
  const auto whole = RunLvlin("simulate '" + kLiftoffCase + "' --out whole --t1 2.05 --no-plots", dir);
  ASSERT_EQ(whole.status, 0) << whole.err;
  const Csv late = ReadCsv(dir / "late" / "signals.csv"), all = ReadCsv(dir / "whole" / "signals.csv");
  ASSERT_EQ(late.rows.size(), 6u);  // 2 s to 2.05 s every 10 ms
  ASSERT_EQ(all.rows.size(), 206u);
  EXPECT_EQ(late.rows[0][0], 2.0);
  EXPECT_NEAR(all.rows[200][0], 2.0, 1e-12);
  // The state at t0 is the flight's: same speed, altitude and attitude as
  // the run from 0 s at 2 s, to the rounding of 2000 RK4 steps.
  for (const char* name : {"body.speed[m/s]", "body.altitude[m]", "body.pitch[rad]", "piston1.pos[m]"}) {
    const double a = late.rows[0][late.column(name)], b = all.rows[200][all.column(name)];
    EXPECT_NEAR(a, b, 1e-9 * std::max(1.0, std::abs(b))) << name;
  }
  // Lifted off: at 2 s the vehicle moves and has climbed above the 14 m of
  // the pad (it sat there at speed 0 before t0 was flown to).
  EXPECT_GT(late.rows[0][late.column("body.speed[m/s]")], 5.0);
  EXPECT_GT(late.rows[0][late.column("body.altitude[m]")], 15.0);
}

TEST(CliSimulate, StartBeforeTheInitialTimeIsRefused) {
  const fs::path dir = FreshTempDir("simulate_t0_early");
  const auto r = RunLvlin("simulate '" + kMaxq + "' --out out --t0 10", dir);
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err, "lvlin: error: --t0: 10 s is before the initial time of " + kMaxq +
                       " (20 s, [initial] time_s): the state before it is not known\n");
  EXPECT_FALSE(fs::exists(dir / "out"));
}

TEST(CliSimulate, UnknownSliceIsRefused) {
  const fs::path dir = FreshTempDir("simulate_slices");
  const auto r = RunLvlin("simulate '" + kLiftoffCase + "' --out out --t1 0.1 --slices slice01,slice3O", dir);
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err, "lvlin: error: --slices: unknown slice 'slice3O'; closest known: slice30 slice01 slice02\n");
  EXPECT_FALSE(fs::exists(dir / "out"));
}

TEST(CliSimulate, FiguresAndARelocatableScript) {
  const fs::path dir = FreshTempDir("simulate_plots");
  const auto none = RunLvlin("simulate '" + kLiftoffCase + "' --out bare --t1 0.2 --no-plots", dir);
  ASSERT_EQ(none.status, 0) << none.err;
  std::vector<std::string> files;
  for (const auto& e : fs::directory_iterator(dir / "bare"))
    if (e.path().filename().string().front() != '.') files.push_back(e.path().filename().string());  // not the marker
  EXPECT_EQ(files, std::vector<std::string>{"signals.csv"});

  if (!FindGnuplot()) GTEST_SKIP() << "gnuplot not on PATH: the figures are not drawn";
  const auto r = RunLvlin("simulate '" + kLiftoffCase + "' --out out --t1 1 --slices slice01,slice15,slice30", dir);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.err, "");
  const std::vector<std::string> stems = {"attitude", "pistons", "alpha_local", "hinge", "modes"};
  for (const std::string& s : stems)
    for (const char* ext : {".png", ".svg"}) EXPECT_GT(fs::file_size(dir / "out" / (s + ext)), 1000u) << s << ext;
  // The script names its files relative to its folder: no staging path, no
  // absolute path; moved elsewhere it redraws every figure.
  const std::string gp = ReadText(dir / "out" / "plots.gp");
  EXPECT_EQ(gp.find(dir.string()), std::string::npos);
  EXPECT_EQ(gp.find("'/"), std::string::npos);
  EXPECT_NE(gp.find("datafile = 'signals.csv'"), std::string::npos);
  EXPECT_NE(gp.find("title 'nozzle.hinge_torque.y'"), std::string::npos);
  EXPECT_NE(gp.find("noenhanced"), std::string::npos);
  fs::rename(dir / "out", dir / "moved");
  for (const std::string& s : stems) fs::remove(dir / "moved" / (s + ".png"));
  ASSERT_EQ(std::system(("cd '" + (dir / "moved").string() + "' && gnuplot plots.gp 2>gnuplot.log").c_str()), 0);
  EXPECT_EQ(ReadText(dir / "moved" / "gnuplot.log"), "");
  for (const std::string& s : stems) EXPECT_GT(fs::file_size(dir / "moved" / (s + ".png")), 1000u) << s;
}

}  // namespace
}  // namespace lvlin
