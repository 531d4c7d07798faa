#pragma once
// Helpers shared by the analysis tests: the shipped cases, a fresh temporary
// folder and running the built `lvlin` command.
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "tests/utilities/scratch.h"

namespace lvlin::testing {

/// The shipped cases/ folder and its lift-off case, absolute.
inline const std::string kCasesDir = std::string(LVLIN_SOURCE_DIR) + "/cases";
inline const std::string kLiftoffCase = kCasesDir + "/liftoff.toml";

/// A new empty folder `name` under the running test's own scratch root
/// (tests/utilities/scratch.h), so names cannot collide between tests.
inline std::filesystem::path FreshTempDir(const std::string& name) { return ScratchDir(name); }

struct RunResult {
  int status = -1;  ///< exit status of lvlin
  std::string out, err;
};

/// Runs `env_prefix LVLIN_EXE args` through the shell in `cwd`; args are
/// passed as written (quote them yourself).
inline RunResult RunLvlin(const std::string& args, const std::filesystem::path& cwd,
                          const std::string& env_prefix = "") {
  const std::filesystem::path out = cwd / ".run_stdout", err = cwd / ".run_stderr";
  const std::string cmd = "cd '" + cwd.string() + "' && " + env_prefix + " '" + LVLIN_EXE + "' " +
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
