#pragma once
// Scratch folders for tests: one root per test, so no two tests can ever
// share (and wipe) a folder, whatever names they choose and however CTest
// schedules them.
//
//   const std::filesystem::path dir = lvlin::testing::ScratchDir("slices");
//   // $LVLIN_TEST_TMP/<TestSuite>.<TestName>/slices, empty
//
// CTest sets LVLIN_TEST_TMP to the build's tests/tmp folder; outside CTest
// the system's temporary folder is used. Parameterised tests have a '/' in
// their names, which simply adds a folder level.

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace lvlin::testing {

/// $LVLIN_TEST_TMP/<suite>.<test> of the running test (created, not emptied);
/// outside a test body, $LVLIN_TEST_TMP/lvlin_no_test.
inline std::filesystem::path TestScratchRoot() {
  const char* env = std::getenv("LVLIN_TEST_TMP");
  const std::filesystem::path base = env && *env ? std::filesystem::path(env)
                                                 : std::filesystem::temp_directory_path() / "lvlin_tests";
  const ::testing::TestInfo* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const std::string leaf =
      info ? std::string(info->test_suite_name()) + "." + info->name() : std::string("lvlin_no_test");
  const std::filesystem::path root = base / leaf;
  std::filesystem::create_directories(root);
  return root;
}

/// A new, empty folder `name` under the running test's own scratch root.
inline std::filesystem::path ScratchDir(const std::string& name) {
  const std::filesystem::path dir = TestScratchRoot() / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

/// Writes `text` to `file` (replacing it) and returns `file`. One definition
/// for every test program: two inline functions of one name and different
/// bodies in one program is an ODR violation the linker resolves silently.
inline std::filesystem::path WriteText(const std::filesystem::path& file, const std::string& text) {
  std::ofstream(file, std::ios::binary) << text;  // the bytes given, on every platform
  return file;
}

/// The bytes of `file` ("" when it cannot be read).
inline std::string ReadText(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// The names of the entries of `dir`, sorted: what a run left behind.
inline std::vector<std::string> FilesIn(const std::filesystem::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : std::filesystem::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

}  // namespace lvlin::testing
