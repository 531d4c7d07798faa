#pragma once
// Helpers shared by the analysis tests: a fresh temporary folder and running
// the built `lvlin` command.
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace lvlin::testing {

/// A new empty folder $LVLIN_TEST_TMP/lvlin_<name> (CTest sets LVLIN_TEST_TMP;
/// else /tmp), emptied first, so reruns do not pile up. Names must be unique
/// across tests that may run in parallel.
inline std::filesystem::path FreshTempDir(const std::string& name) {
  const char* root = std::getenv("LVLIN_TEST_TMP");
  const std::filesystem::path base = root && *root ? root : std::filesystem::temp_directory_path();
  const std::filesystem::path dir = base / ("lvlin_" + name);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

inline std::string ReadText(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

struct RunResult {
  int status = -1;  ///< exit status of lvlin
  std::string out, err;
};

/// Runs `env_prefix LVLIN_EXE args` through the shell in `cwd`; args are
/// passed as written (quote them yourself).
inline RunResult RunLvlin(const std::string& args, const std::filesystem::path& cwd,
                          const std::string& env_prefix = "") {
  const std::filesystem::path out = cwd / ".run_stdout", err = cwd / ".run_stderr";
  const std::string cmd = "cd '" + cwd.string() + "' && " + env_prefix + " '" LVLIN_EXE "' " +
                          args + " >'" + out.string() + "' 2>'" + err.string() + "'";
  const int raw = std::system(cmd.c_str());
  RunResult r;
  r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  r.out = ReadText(out);
  r.err = ReadText(err);
  std::filesystem::remove(out);
  std::filesystem::remove(err);
  return r;
}

}  // namespace lvlin::testing
