#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "lib/errors.h"
#include "lib/output_dir.h"

namespace lvlin {
namespace {
namespace fs = std::filesystem;

// A fresh, empty scratch folder for one test.
fs::path Scratch(const std::string& name) {
  const char* base = std::getenv("LVLIN_TEST_TMP");
  fs::path dir = fs::path(base ? base : fs::temp_directory_path().string()) / ("output_dir_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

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
  AtomicOutputDir dir(out / "");  // a trailing separator names the same folder
  EXPECT_EQ(dir.staging().parent_path(), root);
  Write(dir.staging() / "report.md", "new");
  dir.Commit();
  EXPECT_EQ(Read(out / "report.md"), "new");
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

}  // namespace
}  // namespace lvlin
