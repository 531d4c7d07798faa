#include "lib/output_dir.h"

#include <unistd.h>

#include <atomic>
#include <random>
#include <stdexcept>
#include <string>
#include <system_error>

#include "lib/errors.h"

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

}  // namespace

AtomicOutputDir::AtomicOutputDir(fs::path final_dir) {
  // "out/" and "out" name the same folder; drop a trailing separator so the
  // staging folder sits beside the final one, not inside it.
  if (!final_dir.has_filename()) final_dir = final_dir.parent_path();
  if (final_dir.empty()) throw InputError("output folder: empty path");
  final_ = final_dir.is_absolute() || final_dir.has_parent_path() ? final_dir : fs::path(".") / final_dir;
  const std::string where = final_dir.string();
  std::error_code ec;
  const fs::file_status st = fs::symlink_status(final_, ec);
  if (fs::exists(st) && !fs::is_directory(fs::status(final_, ec)))
    throw InputError(InputLocation{where, std::nullopt, {}}, "exists and is not a folder");
  fs::create_directories(final_.parent_path(), ec);
  if (ec) throw InputError(InputLocation{where, std::nullopt, {}}, "cannot create parent folder: " + Plain(ec));
  for (int attempt = 0; attempt < 8; ++attempt) {
    staging_ = Beside(final_, "staging");
    if (fs::create_directory(staging_, ec)) return;
    if (ec) break;  // a real error, not a name clash
  }
  const std::string why = ec ? Plain(ec) : "name clash";
  staging_.clear();
  throw InputError(InputLocation{where, std::nullopt, {}}, "cannot create output folder: " + why);
}

AtomicOutputDir::~AtomicOutputDir() {
  if (committed_ || staging_.empty()) return;
  std::error_code ec;
  fs::remove_all(staging_, ec);  // best effort: a destructor must not throw
}

void AtomicOutputDir::Commit() {
  if (committed_) throw std::logic_error("AtomicOutputDir::Commit called twice for " + final_.string());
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
  if (!old.empty()) fs::remove_all(old, ec);  // the new output is in place; a leftover is harmless
}

}  // namespace lvlin
