// No lost data: every command that writes a folder refuses one holding its
// inputs, the current folder, and any non-empty folder lvlin did not write;
// a signal during a run leaves no staging folder behind.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <map>
#include <string>
#include <thread>

#include "tests/utilities/run_lvlin.h"

namespace lvlin {
namespace {
namespace fs = std::filesystem;
using testing::ReadText;
using testing::RunLvlin;

// Every regular file below `dir` with its bytes, for before/after checks.
std::map<std::string, std::string> Snapshot(const fs::path& dir) {
  std::map<std::string, std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file()) files[fs::relative(e.path(), dir).string()] = ReadText(e.path());
  return files;
}

// A copy of the max-q case and its tables in <scratch>/cases.
fs::path CopyMaxqCase(const fs::path& root) {
  const fs::path cases = root / "cases", src = fs::path(LVLIN_SOURCE_DIR) / "cases";
  fs::create_directories(cases);
  for (const char* f : {"maxq.toml", "liftoff_mass.csv", "liftoff_aero.csv", "vega_slices.csv"})
    fs::copy_file(src / f, cases / f);
  return cases;
}

const std::string kHoldsInput =
    ", an input of this run; lvlin never replaces a folder with its inputs (choose another --out)\n";

TEST(OutputSafety, RunRefusesTheCaseFolder) {
  const fs::path root = testing::ScratchDir("run");
  const fs::path cases = CopyMaxqCase(root);
  const auto before = Snapshot(cases);
  const testing::RunResult r = RunLvlin("run cases/maxq.toml --out cases --no-plots", root);
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err, "lvlin: error: cases: holds cases/maxq.toml" + kHoldsInput);
  EXPECT_EQ(Snapshot(cases), before);
  EXPECT_EQ(std::distance(fs::directory_iterator(root), fs::directory_iterator()), 1);
}

TEST(OutputSafety, AnalyzeAndConvertRefuseTheModelFolderAndTheCurrentOne) {
  const fs::path root = testing::ScratchDir("model");
  fs::create_directories(root / "m");
  fs::copy_file(fs::path(LVLIN_SOURCE_DIR) / "cases/example/pitch_loop.mat", root / "m" / "model.mat");
  const auto before = Snapshot(root / "m");
  testing::RunResult r = RunLvlin("analyze m/model.mat --out m --no-plots", root);
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err, "lvlin: error: m: holds m/model.mat" + kHoldsInput);
  r = RunLvlin("convert m/model.mat --out m", root);
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err, "lvlin: error: m: holds m/model.mat" + kHoldsInput);
  r = RunLvlin("convert model.mat --out .", root / "m");
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err,
            "lvlin: error: .: is the current folder or one of its parents; lvlin will not replace it (choose a new "
            "folder for --out)\n");
  EXPECT_EQ(Snapshot(root / "m"), before);
}

TEST(OutputSafety, OnlyLvlinFoldersAreReplaced) {
  const fs::path root = testing::ScratchDir("replace");
  fs::copy_file(fs::path(LVLIN_SOURCE_DIR) / "cases/example/pitch_loop.mat", root / "model.mat");
  fs::create_directories(root / "notes");
  std::ofstream(root / "notes" / "todo.txt") << "mine";
  testing::RunResult r = RunLvlin("convert model.mat --out notes", root);
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err,
            "lvlin: error: notes: exists and was not written by lvlin (it has no .lvlin-output marker); lvlin "
            "replaces only its own output folders: remove it or choose another --out\n");
  EXPECT_EQ(ReadText(root / "notes" / "todo.txt"), "mine");
  // lvlin's own folder is replaced, again and again.
  ASSERT_EQ(RunLvlin("convert model.mat --out out", root).status, 0);
  EXPECT_TRUE(fs::exists(root / "out" / ".lvlin-output"));
  r = RunLvlin("convert model.mat --out out", root);
  EXPECT_EQ(r.status, 0) << r.err;
}

// SIGTERM while `lvlin simulate` integrates: the staging folder goes, the
// exit status is 128 + 15, and no output folder appears.
TEST(OutputSafety, SignalDuringSimulateRemovesTheStagingFolder) {
  const fs::path root = testing::ScratchDir("signal");
  const std::string case_file = std::string(LVLIN_SOURCE_DIR) + "/cases/liftoff.toml";
  const std::string out = (root / "sim").string();
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    if (!freopen("/dev/null", "w", stdout) || !freopen("/dev/null", "w", stderr)) _exit(126);
    execl(LVLIN_EXE, LVLIN_EXE, "simulate", case_file.c_str(), "--out", out.c_str(), "--t1", "100", nullptr);
    _exit(127);
  }
  auto staging_exists = [&] {
    for (const auto& e : fs::directory_iterator(root))
      if (e.path().filename().string().rfind(".sim.staging-", 0) == 0) return true;
    return false;
  };
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (!staging_exists() && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  ASSERT_TRUE(staging_exists()) << "simulate never created its staging folder";
  kill(pid, SIGTERM);
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 128 + SIGTERM);
  EXPECT_FALSE(staging_exists());
  EXPECT_FALSE(fs::exists(root / "sim"));
}

}  // namespace
}  // namespace lvlin
