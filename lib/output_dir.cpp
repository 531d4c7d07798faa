#include "lib/output_dir.h"

#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cstdlib>
#include <fstream>
#include <mutex>
#include <random>
#include <set>
#include <stdexcept>
#include <string>
#include <system_error>
#include <thread>

#include "lib/errors.h"
#include "lib/version.h"

namespace lvlin {
namespace fs = std::filesystem;
namespace {

// A name unique among concurrent runs: process id, a per-process counter and
// a random number (against a pid reused after a crash left a folder behind).
std::string UniqueSuffix() {
  static std::atomic<unsigned> counter{0};
  static thread_local std::mt19937_64 rng{std::random_device{}()};
  return std::to_string(::getpid()) + "-" + std::to_string(counter++) + "-" + std::to_string(rng() % 1000000007);
}

fs::path Beside(const fs::path& final_dir, const std::string& kind) {
  return final_dir.parent_path() / ("." + final_dir.filename().string() + "." + kind + "-" + UniqueSuffix());
}

std::string Plain(const std::error_code& ec) { return ec.message(); }

// The live staging folders, for the signal thread.
std::mutex& StagingMutex() {
  static std::mutex m;
  return m;
}
std::set<fs::path>& LiveStaging() {
  static std::set<fs::path> s;
  return s;
}
void Register(const fs::path& p) {
  std::lock_guard lock(StagingMutex());
  LiveStaging().insert(fs::absolute(p));
}
void Unregister(const fs::path& p) {
  std::lock_guard lock(StagingMutex());
  LiveStaging().erase(fs::absolute(p));
}

// Absolute, with '.', '..' and links resolved as far as the path exists.
fs::path Resolved(const fs::path& p) {
  std::error_code ec;
  fs::path r = fs::weakly_canonical(fs::absolute(p), ec);
  return (ec ? fs::absolute(p) : r).lexically_normal();
}

// True when `inner` is `outer` or lies below it (both resolved).
bool IsWithin(const fs::path& inner, const fs::path& outer) {
  auto i = inner.begin();
  for (auto o = outer.begin(); o != outer.end(); ++o, ++i) {
    if (o->empty()) continue;  // a trailing separator
    if (i == inner.end() || *i != *o) return false;
  }
  return true;
}

}  // namespace

void CheckReplaceableOutputDir(const fs::path& dir, const std::vector<fs::path>& inputs) {
  const InputLocation where{dir.string(), std::nullopt, {}};
  const fs::path target = Resolved(dir);
  std::error_code ec;
  if (IsWithin(Resolved(fs::current_path(ec)), target))
    throw InputError(where, "is the current folder or one of its parents; lvlin will not replace it (choose a new "
                            "folder for --out)");
  for (const fs::path& input : inputs) {
    if (input.empty()) continue;
    if (IsWithin(Resolved(input), target))
      throw InputError(where, "holds " + input.string() +
                                  ", an input of this run; lvlin never replaces a folder with its inputs (choose "
                                  "another --out)");
  }
  const fs::file_status st = fs::status(target, ec);
  if (!fs::exists(st)) return;
  if (!fs::is_directory(st)) throw InputError(where, "exists and is not a folder");
  if (fs::exists(target / kOutputMarkerFile, ec)) return;
  if (fs::is_empty(target, ec) && !ec) return;
  throw InputError(where, std::string("exists and was not written by lvlin (it has no ") + kOutputMarkerFile +
                              " marker); lvlin replaces only its own output folders: remove it or choose another "
                              "--out");
}

void WriteOutputMarker(const fs::path& dir) {
  std::ofstream marker(dir / kOutputMarkerFile, std::ios::binary | std::ios::trunc);
  marker << "lvlin " << kVersion << " output folder: lvlin may replace or resume it.\n";
  if (!marker) throw std::runtime_error("cannot write " + (dir / kOutputMarkerFile).string());
}

AtomicOutputDir::AtomicOutputDir(fs::path final_dir, const std::vector<fs::path>& inputs) {
  // "out/" and "out" name the same folder; drop a trailing separator so the
  // staging folder sits beside the final one, not inside it.
  if (!final_dir.has_filename()) final_dir = final_dir.parent_path();
  if (final_dir.empty()) throw InputError("output folder: empty path");
  CheckReplaceableOutputDir(final_dir, inputs);
  final_ = final_dir.is_absolute() || final_dir.has_parent_path() ? final_dir : fs::path(".") / final_dir;
  const InputLocation where{final_dir.string(), std::nullopt, {}};
  std::error_code ec;
  fs::create_directories(final_.parent_path(), ec);
  if (ec) throw InputError(where, "cannot create parent folder: " + Plain(ec));
  for (int attempt = 0; attempt < 8; ++attempt) {
    staging_ = Beside(final_, "staging");
    if (fs::create_directory(staging_, ec)) {
      Register(staging_);
      return;
    }
    if (ec) break;  // a real error, not a name clash
  }
  const std::string why = ec ? Plain(ec) : "name clash";
  staging_.clear();
  throw InputError(where, "cannot create output folder: " + why);
}

AtomicOutputDir::~AtomicOutputDir() {
  if (committed_ || staging_.empty()) return;
  std::error_code ec;
  fs::remove_all(staging_, ec);  // best effort: a destructor must not throw
  Unregister(staging_);
}

void AtomicOutputDir::Commit() {
  if (committed_) throw std::logic_error("AtomicOutputDir::Commit called twice for " + final_.string());
  WriteOutputMarker(staging_);
  std::error_code ec;
  fs::path old;
  if (fs::exists(fs::symlink_status(final_, ec))) {
    old = Beside(final_, "old");
    fs::rename(final_, old);  // throws: nothing changed yet
  }
  fs::rename(staging_, final_, ec);
  if (ec) {
    if (!old.empty()) {
      std::error_code undo;
      fs::rename(old, final_, undo);
    }
    throw fs::filesystem_error("cannot move output folder into place", staging_, final_, ec);
  }
  committed_ = true;
  Unregister(staging_);
  if (!old.empty()) fs::remove_all(old, ec);  // the new output is in place; a leftover is harmless
}

// The handler only writes the signal number into a pipe (async-signal-safe);
// a thread reading the pipe does the clean-up. A handler, not sigwait: the
// BLAS library starts its threads before main(), so a blocked mask in main
// would not stop the signal from reaching one of them.
void InstallOutputCleanupOnSignals() {
  static std::once_flag once;
  std::call_once(once, [] {
    static int fds[2] = {-1, -1};
    if (pipe(fds) != 0) return;  // no clean-up on signals, the default stays
    std::thread([] {
      unsigned char sig = 0;
      while (read(fds[0], &sig, 1) != 1) {
      }
      {
        std::lock_guard lock(StagingMutex());
        std::error_code ec;
        for (const fs::path& p : LiveStaging()) fs::remove_all(p, ec);
      }
      std::_Exit(128 + sig);
    }).detach();
    struct sigaction action {};
    action.sa_handler = [](int sig) {
      const unsigned char byte = static_cast<unsigned char>(sig);
      [[maybe_unused]] const ssize_t n = write(fds[1], &byte, 1);
    };
    sigemptyset(&action.sa_mask);
    for (int sig : {SIGINT, SIGTERM, SIGHUP}) sigaction(sig, &action, nullptr);
  });
}

}  // namespace lvlin
