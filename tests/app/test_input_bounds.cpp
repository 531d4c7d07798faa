// Bad input that used to crash, hang or take gigabytes: the `lvlin` command
// refuses each up front with one message and exit status 2, and writes
// nothing.
//   * a case nested thousands of levels deep (toml++ recursed into each);
//   * a required key misspelt next to a valid one (the message named the
//     valid one);
//   * `simulate` with an infinite or NaN time, or a run of terabytes of rows
//     or trillions of steps;
//   * `analyze --hz` with ten million frequency points;
//   * a folder given as the case file.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "tests/utilities/run_lvlin.h"

namespace lvlin {
namespace {

namespace fs = std::filesystem;
using lvlin::testing::FreshTempDir;
using lvlin::testing::ReadText;
using lvlin::testing::RunLvlin;
using lvlin::testing::WriteText;

using testing::kCasesDir;
using testing::kLiftoffCase;
const std::string kExampleModel = kCasesDir + "/example/pitch_loop.mat";


// Expects exit status 2, exactly `message` on stderr and no output folder.
void ExpectRefused(const std::string& args, const fs::path& dir, const std::string& message) {
  const auto r = RunLvlin(args, dir);
  EXPECT_EQ(r.status, 2) << args << "\n" << r.err;
  EXPECT_EQ(r.err, "lvlin: error: " + message + "\n") << args;
  EXPECT_FALSE(fs::exists(dir / "out")) << args;
}

TEST(InputBounds, DeeplyNestedCaseIsRefusedBeforeParsing) {
  const fs::path dir = FreshTempDir("nested");
  WriteText(dir / "arrays.toml", "# 100000 '['\nx = " + std::string(100000, '[') + "\n");
  ExpectRefused("check arrays.toml", dir, "arrays.toml:2: nesting deeper than 100 levels");
  std::string inline_tables = "x = ";
  for (int i = 0; i < 100000; ++i) inline_tables += "{a=";
  WriteText(dir / "inline.toml", inline_tables + "1" + std::string(100000, '}') + "\n");
  ExpectRefused("run inline.toml --out out", dir, "inline.toml:1: nesting deeper than 100 levels");
  std::string dotted;
  for (int i = 0; i < 100000; ++i) dotted += "a.";
  WriteText(dir / "dotted.toml", "[case]\n" + dotted + "b = 1\n");  // segfaulted inside toml++
  ExpectRefused("simulate dotted.toml --out out", dir, "dotted.toml:2: nesting deeper than 100 levels");
}

TEST(InputBounds, MissingRequiredKeyNamesTheMisspeltKeyOfItsTable) {
  const fs::path dir = FreshTempDir("misspelt");
  for (const auto& e : fs::directory_iterator(kCasesDir))
    if (e.is_regular_file()) fs::copy_file(e.path(), dir / e.path().filename());
  std::string text = ReadText(dir / "heavy_lift.toml");
  const std::string jyy = "Jyy_kg_m2    = [9.1e7";
  ASSERT_NE(text.find(jyy), std::string::npos);
  text.replace(text.find(jyy), jyy.size(), "Jyy    = [9.1e7");
  WriteText(dir / "heavy_lift.toml", text);
  // It named 'Jxx_kg_m2' (line 39), a valid key, not the misspelt 'Jyy'.
  ExpectRefused("check heavy_lift.toml", dir,
                "heavy_lift.toml:35: mass.Jyy_kg_m2: missing required key; is 'Jyy' on line 40 meant to be "
                "'Jyy_kg_m2'?");
}

TEST(InputBounds, SimulateChecksEachTimeOptionAndBoundsTheRun) {
  const fs::path dir = FreshTempDir("simulate");
  const std::string sim = "simulate '" + kLiftoffCase + "' --out out ";
  ExpectRefused(sim + "--t1 inf", dir, "--t1: must be a finite number, got inf");  // segfaulted
  ExpectRefused(sim + "--t0 nan", dir, "--t0: must be a finite number, got nan");  // "--t1: must exceed --t0"
  ExpectRefused(sim + "--t0 -inf --t1 1", dir, "--t0: must be a finite number, got -inf");
  ExpectRefused(sim + "--t0 5 --t1 3", dir, "--t1: must exceed --t0 (5 s), got 3 s");
  ExpectRefused(sim + "--step 0", dir, "--step: must be a finite positive number, got 0");
  // Terabytes of rows, trillions of steps: refused before any work.
  ExpectRefused(sim + "--t0 0 --t1 1e12", dir,
                "--t1: a run from 0 s to 1e+12 s logs 1e+14 rows (one every 0.01 s), more than the limit of "
                "10000000");
  ExpectRefused(sim + "--t0 0 --step 1e-12", dir,
                "--step: a run from 0 s to 20 s in steps of 1e-12 s takes 2e+13 integration steps, more than the "
                "limit of 100000000");
}

TEST(InputBounds, AnalyzeBoundsTheFrequencyGrid) {
  const fs::path dir = FreshTempDir("analyze");
  // Ten million points on one pair took 2 GB and wrote an 850 MB report.
  ExpectRefused("analyze '" + kExampleModel + "' --out out --bode 1:1 --hz 0.01:1000:10000000", dir,
                "--hz: N must be at most 100000 (frequency points per response), got '0.01:1000:10000000'");
}

TEST(InputBounds, FolderGivenAsTheCaseFile) {
  const fs::path dir = FreshTempDir("folder");
  fs::create_directory(dir / "cases");
  ExpectRefused("run cases --out out", dir, "cases: is a folder, not a case file");
  ExpectRefused("check cases/", dir, "cases/: is a folder, not a case file");
  ExpectRefused("simulate cases --out out", dir, "cases: is a folder, not a case file");
}

}  // namespace
}  // namespace lvlin
