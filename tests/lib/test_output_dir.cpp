#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "lib/errors.h"
#include "lib/output_dir.h"
#include "tests/utilities/scratch.h"

namespace lvlin {
namespace {
namespace fs = std::filesystem;

// A fresh, empty scratch folder for one test.
fs::path Scratch(const std::string& name) { return testing::ScratchDir(name); }

void Write(const fs::path& file, const std::string& text) { std::ofstream(file) << text; }

std::string Read(const fs::path& file) {
  std::ifstream in(file);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

int CountEntries(const fs::path& dir) {
  int n = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir)) ++n;
  return n;
}

TEST(AtomicOutputDir, CommitMovesStagingIntoPlace) {
  const fs::path root = Scratch("commit");
  const fs::path out = root / "out";
  {
    AtomicOutputDir dir(out);
    EXPECT_EQ(dir.staging().parent_path(), root);
    EXPECT_TRUE(fs::is_directory(dir.staging()));
    EXPECT_FALSE(fs::exists(out));  // nothing visible before Commit
    Write(dir.staging() / "report.json", "{}");
    dir.Commit();
    EXPECT_TRUE(dir.committed());
  }
  EXPECT_EQ(Read(out / "report.json"), "{}");
  EXPECT_EQ(CountEntries(root), 1);  // no staging or old folder left
}

TEST(AtomicOutputDir, FailedRunLeavesNothingAndKeepsPreviousOutput) {
  const fs::path root = Scratch("fail");
  const fs::path out = root / "out";
  fs::create_directories(out);
  Write(out / "report.json", "previous");
  Write(out / kOutputMarkerFile, "lvlin");
  try {
    AtomicOutputDir dir(out);
    Write(dir.staging() / "report.json", "half");
    throw InputError("bad input");
  } catch (const InputError&) {
  }
  EXPECT_EQ(Read(out / "report.json"), "previous");
  EXPECT_EQ(CountEntries(root), 1);
  // A fresh run without a previous output leaves no folder at all.
  const fs::path fresh = root / "fresh";
  { AtomicOutputDir dir(fresh); Write(dir.staging() / "x", "x"); }
  EXPECT_FALSE(fs::exists(fresh));
  EXPECT_EQ(CountEntries(root), 1);
}

TEST(AtomicOutputDir, CommitReplacesExistingOutputCompletely) {
  const fs::path root = Scratch("replace");
  const fs::path out = root / "out";
  fs::create_directories(out / "plots");
  Write(out / "stale.txt", "stale");
  Write(out / kOutputMarkerFile, "lvlin");
  AtomicOutputDir dir(out / "");  // a trailing separator names the same folder
  EXPECT_EQ(dir.staging().parent_path(), root);
  Write(dir.staging() / "report.md", "new");
  dir.Commit();
  EXPECT_EQ(Read(out / "report.md"), "new");
  EXPECT_TRUE(fs::exists(out / kOutputMarkerFile));
  EXPECT_FALSE(fs::exists(out / "stale.txt"));
  EXPECT_FALSE(fs::exists(out / "plots"));
  EXPECT_EQ(CountEntries(root), 1);
  EXPECT_THROW(dir.Commit(), std::logic_error);
}

TEST(AtomicOutputDir, CreatesMissingParentsAndRejectsAFile) {
  const fs::path root = Scratch("parents");
  {
    AtomicOutputDir dir(root / "a" / "b" / "out");
    dir.Commit();
  }
  EXPECT_TRUE(fs::is_directory(root / "a" / "b" / "out"));
  Write(root / "file", "x");
  try {
    AtomicOutputDir dir(root / "file");
    FAIL() << "no throw";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), (root / "file").string() + ": exists and is not a folder");
  }
}

TEST(AtomicOutputDir, TwoRunsSideBySideGetDistinctStaging) {
  const fs::path root = Scratch("two");
  AtomicOutputDir a(root / "out"), b(root / "out");
  EXPECT_NE(a.staging(), b.staging());
  Write(a.staging() / "who", "a");
  Write(b.staging() / "who", "b");
  a.Commit();
  b.Commit();  // the later run wins, the earlier output is replaced whole
  EXPECT_EQ(Read(root / "out" / "who"), "b");
  EXPECT_EQ(CountEntries(root), 1);
}

TEST(AtomicOutputDir, RelativePathWithoutParent) {
  const fs::path root = Scratch("relative");
  const fs::path cwd = fs::current_path();
  fs::current_path(root);
  {
    AtomicOutputDir dir("out");
    Write(dir.staging() / "f", "1");
    dir.Commit();
  }
  fs::current_path(cwd);
  EXPECT_EQ(Read(root / "out" / "f"), "1");
}

// What lvlin may replace: its own folders (the marker), empty ones and new
// ones; never a foreign folder, one with the run's inputs or the current one.
std::string RefusalOf(const fs::path& out, const std::vector<fs::path>& inputs = {}) {
  try {
    AtomicOutputDir dir(out, inputs);
    return "";
  } catch (const InputError& e) {
    return e.what();
  }
}

TEST(AtomicOutputDir, RefusesAFolderItDidNotWrite) {
  const fs::path root = Scratch("foreign");
  fs::create_directories(root / "mine");
  Write(root / "mine" / "thesis.tex", "years of work");
  EXPECT_EQ(RefusalOf(root / "mine"),
            (root / "mine").string() +
                ": exists and was not written by lvlin (it has no .lvlin-output marker); lvlin replaces only its "
                "own output folders: remove it or choose another --out");
  EXPECT_EQ(Read(root / "mine" / "thesis.tex"), "years of work");
  EXPECT_EQ(CountEntries(root), 1);  // no staging folder left either
  fs::create_directories(root / "empty");
  EXPECT_EQ(RefusalOf(root / "empty"), "");  // nothing to lose
}

TEST(AtomicOutputDir, RefusesAFolderHoldingAnInputEvenWithTheMarker) {
  const fs::path root = Scratch("inputs");
  fs::create_directories(root / "cases" / "data");
  Write(root / "cases" / "data" / "maxq.toml", "case");
  Write(root / "cases" / kOutputMarkerFile, "lvlin");
  const fs::path input = root / "cases" / "data" / "maxq.toml";
  const std::string why = (root / "cases").string() + ": holds " + input.string() +
                          ", an input of this run; lvlin never replaces a folder with its inputs (choose another "
                          "--out)";
  EXPECT_EQ(RefusalOf(root / "cases", {input}), why);
  // The same folder spelled through '..' and with a trailing separator.
  EXPECT_EQ(RefusalOf(root / "cases" / "data" / ".." / "", {input}),
            (root / "cases" / "data" / "..").string() + why.substr((root / "cases").string().size()));
  EXPECT_EQ(Read(input), "case");
  EXPECT_EQ(RefusalOf(root / "cases" / "data" / "out", {input}), "");  // beside the input is fine
}

TEST(AtomicOutputDir, RefusesTheCurrentFolderAndItsParents) {
  const fs::path root = Scratch("cwd");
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
