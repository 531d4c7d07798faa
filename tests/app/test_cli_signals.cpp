// `lvlin signals CASE.toml` lists every signal, group, loop and state of
// the case's plant with its unit and meaning, and refuses a bad case with
// exit 2 and the reader's message.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "tests/utilities/run_lvlin.h"

namespace lvlin {
namespace {

namespace fs = std::filesystem;
using lvlin::testing::FreshTempDir;
using lvlin::testing::RunLvlin;

using testing::kLiftoffCase;

TEST(CliSignals, ListsEverySignalGroupLoopAndStateWithItsUnit) {
  const fs::path dir = FreshTempDir("signals");
  const auto r = RunLvlin("signals '" + kLiftoffCase + "'", dir);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.err, "");
  auto has = [&](const std::string& text) { EXPECT_NE(r.out.find(text), std::string::npos) << text << "\n" << r.out; };
  has(kLiftoffCase + ": ");
  has("\nSignals (each one an input point, an output point or an opening of a request):\n");
  // name, unit and meaning on one line, columns aligned.
  for (const char* name : {"piston1.cmd", "gnc.pitch_cmd", "nozzle.hinge_torque.y", "slice07.alpha_local",
                           "wind.disturbance.y", "mode.", "body.pos.x", "gnc.pitch.x1"})
    has(std::string("\n  ") + name);
  std::istringstream lines(r.out);
  std::string line;
  bool saw_cmd = false, saw_state = false;
  while (std::getline(lines, line)) {
    std::istringstream words(line);
    std::string name, unit;
    words >> name >> unit;
    if (name == "piston1.cmd") saw_cmd = unit == "m" && line.find("piston 1 stroke command") != std::string::npos;
    if (name == "body.rate.q" && line.find("body rate in B") != std::string::npos) saw_state = unit == "rad/s";
  }
  EXPECT_TRUE(saw_cmd);
  EXPECT_TRUE(saw_state);
  has("  gnc.piston_cmd");
  has("piston1.cmd, piston2.cmd");
  // The group of the two wind inputs stands for them (it named body.pitch
  // and body.yaw, the signals with their offsets as ids).
  has("wind.disturbance.y, wind.disturbance.z\n");
  has("in gnc.pitch_cmd, out gnc.pitch_cmd, openings gnc.pitch_cmd");
  has("\nMain model of this case: inputs ");
  has("; openings gnc.piston_cmd\n");
}

TEST(CliSignals, BadCaseIsRefusedWithExitTwo) {
  const fs::path dir = FreshTempDir("signals_bad");
  auto r = RunLvlin("signals missing.toml", dir);
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.out, "");
  EXPECT_EQ(r.err, "lvlin: error: missing.toml: cannot open case file\n");
  std::ofstream(dir / "bad.toml") << "[mass]\ntime_s = [0.0]\nmass_kg = [1.0]\nbogus = 1\n";
  r = RunLvlin("signals bad.toml", dir);
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.out, "");
  EXPECT_EQ(r.err, "lvlin: error: bad.toml:1: mass.cg_station_m: missing required key\n");
}

}  // namespace
}  // namespace lvlin
