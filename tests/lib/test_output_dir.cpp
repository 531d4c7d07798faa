#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "lib/errors.h"
#include "lib/output_dir.h"
#include "tests/utilities/input_error.h"
#include "tests/utilities/scratch.h"

namespace lvlin {
namespace {
namespace fs = std::filesystem;
using testing::InputErrorOf;

using testing::ReadText;
using testing::ScratchDir;
using testing::WriteText;

int CountEntries(const fs::path& dir) {
  int n = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir)) ++n;
  return n;
}

TEST(AtomicOutputDir, CommitMovesStagingIntoPlace) {
  const fs::path root = ScratchDir("commit");
  const fs::path out = root / "out";
  {
    AtomicOutputDir dir(out);
    EXPECT_EQ(dir.staging().parent_path(), root);
    EXPECT_TRUE(fs::is_directory(dir.staging()));
    EXPECT_FALSE(fs::exists(out));  // nothing visible before Commit
    WriteText(dir.staging() / "report.json", "{}");
    dir.Commit();
    EXPECT_TRUE(dir.committed());
  }
  EXPECT_EQ(ReadText(out / "report.json"), "{}");
  EXPECT_EQ(CountEntries(root), 1);  // no staging or old folder left
}

TEST(AtomicOutputDir, FailedRunLeavesNothingAndKeepsPreviousOutput) {
  const fs::path root = ScratchDir("fail");
  const fs::path out = root / "out";
  fs::create_directories(out);
  WriteText(out / "report.json", "previous");
  WriteText(out / kOutputMarkerFile, "lvlin");
  try {
    AtomicOutputDir dir(out);
    WriteText(dir.staging() / "report.json", "half");
    throw InputError("bad input");
  } catch (const InputError&) {
  }
  EXPECT_EQ(ReadText(out / "report.json"), "previous");
  EXPECT_EQ(CountEntries(root), 1);
  // A fresh run without a previous output leaves no folder at all.
  const fs::path fresh = root / "fresh";
  { AtomicOutputDir dir(fresh); WriteText(dir.staging() / "x", "x"); }
  EXPECT_FALSE(fs::exists(fresh));
  EXPECT_EQ(CountEntries(root), 1);
}

TEST(AtomicOutputDir, CommitReplacesExistingOutputCompletely) {
  const fs::path root = ScratchDir("replace");
  const fs::path out = root / "out";
  fs::create_directories(out / "plots");
  WriteText(out / "stale.txt", "stale");
  WriteText(out / kOutputMarkerFile, "lvlin");
  AtomicOutputDir dir(out / "");  // a trailing separator names the same folder
  EXPECT_EQ(dir.staging().parent_path(), root);
  WriteText(dir.staging() / "report.md", "new");
  dir.Commit();
  EXPECT_EQ(ReadText(out / "report.md"), "new");
  EXPECT_TRUE(fs::exists(out / kOutputMarkerFile));
  EXPECT_FALSE(fs::exists(out / "stale.txt"));
  EXPECT_FALSE(fs::exists(out / "plots"));
  EXPECT_EQ(CountEntries(root), 1);
  EXPECT_THROW(dir.Commit(), std::logic_error);
}

TEST(AtomicOutputDir, CreatesMissingParentsAndRejectsAFile) {
  const fs::path root = ScratchDir("parents");
  {
    AtomicOutputDir dir(root / "a" / "b" / "out");
    dir.Commit();
  }
  EXPECT_TRUE(fs::is_directory(root / "a" / "b" / "out"));
  WriteText(root / "file", "x");
  EXPECT_EQ(InputErrorOf([&] { AtomicOutputDir dir(root / "file"); }),
            (root / "file").string() + ": exists and is not a folder");
}

TEST(AtomicOutputDir, TwoRunsSideBySideGetDistinctStaging) {
  const fs::path root = ScratchDir("two");
  AtomicOutputDir a(root / "out"), b(root / "out");
  EXPECT_NE(a.staging(), b.staging());
  WriteText(a.staging() / "who", "a");
  WriteText(b.staging() / "who", "b");
  a.Commit();
  b.Commit();  // the later run wins, the earlier output is replaced whole
  EXPECT_EQ(ReadText(root / "out" / "who"), "b");
  EXPECT_EQ(CountEntries(root), 1);
}

TEST(AtomicOutputDir, RelativePathWithoutParent) {
  const fs::path root = ScratchDir("relative");
  const fs::path cwd = fs::current_path();
  fs::current_path(root);
  {
    AtomicOutputDir dir("out");
    WriteText(dir.staging() / "f", "1");
    dir.Commit();
  }
  fs::current_path(cwd);
  EXPECT_EQ(ReadText(root / "out" / "f"), "1");
}

// What lvlin may replace: its own folders (the marker), empty ones and new
// ones; never a foreign folder, one with the run's inputs or the current one.
// "no InputError" when the folder is accepted.
std::string RefusalOf(const fs::path& out, const std::vector<fs::path>& inputs = {}) {
  return InputErrorOf([&] { AtomicOutputDir dir(out, inputs); });
}

TEST(AtomicOutputDir, RefusesAFolderItDidNotWrite) {
  const fs::path root = ScratchDir("foreign");
  fs::create_directories(root / "mine");
  WriteText(root / "mine" / "thesis.tex", "years of work");
  EXPECT_EQ(RefusalOf(root / "mine"),
            (root / "mine").string() +
                ": exists and was not written by lvlin (it has no .lvlin-output marker); lvlin replaces only its "
                "own output folders: remove it or choose another --out");
  EXPECT_EQ(ReadText(root / "mine" / "thesis.tex"), "years of work");
  EXPECT_EQ(CountEntries(root), 1);  // no staging folder left either
  fs::create_directories(root / "empty");
  EXPECT_EQ(RefusalOf(root / "empty"), "no InputError");  // nothing to lose
}

TEST(AtomicOutputDir, RefusesAFolderHoldingAnInputEvenWithTheMarker) {
  const fs::path root = ScratchDir("inputs");
  fs::create_directories(root / "cases" / "data");
  WriteText(root / "cases" / "data" / "maxq.toml", "case");
  WriteText(root / "cases" / kOutputMarkerFile, "lvlin");
  const fs::path input = root / "cases" / "data" / "maxq.toml";
  const std::string why = (root / "cases").string() + ": holds " + input.string() +
                          ", an input of this run; lvlin never replaces a folder with its inputs (choose another "
                          "--out)";
  EXPECT_EQ(RefusalOf(root / "cases", {input}), why);
  // The same folder spelled through '..' and with a trailing separator.
  EXPECT_EQ(RefusalOf(root / "cases" / "data" / ".." / "", {input}),
            (root / "cases" / "data" / "..").string() + why.substr((root / "cases").string().size()));
  EXPECT_EQ(ReadText(input), "case");
  EXPECT_EQ(RefusalOf(root / "cases" / "data" / "out", {input}), "no InputError");  // beside the input is fine
}

TEST(AtomicOutputDir, RefusesTheCurrentFolderAndItsParents) {
  const fs::path root = ScratchDir("cwd");
  fs::create_directories(root / "work");
  const fs::path cwd = fs::current_path();
  fs::current_path(root / "work");
  const std::string dot = RefusalOf(".");
  const std::string parent = RefusalOf("..");
  fs::current_path(cwd);
  const std::string tail =
      ": is the current folder or one of its parents; lvlin will not replace it (choose a new folder for --out)";
  EXPECT_EQ(dot, "." + tail);
  EXPECT_EQ(parent, ".." + tail);
  EXPECT_TRUE(fs::is_directory(root / "work"));
}

}  // namespace
}  // namespace lvlin
