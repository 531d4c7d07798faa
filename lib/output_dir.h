#pragma once
// AtomicOutputDir: an output folder that appears complete or not at all.
//
// A run writes everything into a staging folder beside the final one (same
// parent, so the final rename never crosses a file system), named
// ".<final name>.staging-<pid>-<counter>-<random>". Commit() renames it into
// place; an existing output folder is replaced safely:
//     1. rename  final   -> .<name>.old-<...>   (old output kept aside)
//     2. rename  staging -> final               (on failure, 1 is undone)
//     3. remove  the old folder
// If the run fails (an exception unwinds past the object), the destructor
// removes the staging folder, so bad input leaves no half-written output and
// the previous output folder untouched.
//
//   AtomicOutputDir out(options.out_dir);        // throws InputError early
//   WriteReportJson(report, out.staging() / "report.json");
//   out.Commit();
//
// Not thread-safe; one object per output folder.

#include <filesystem>

namespace lvlin {

class AtomicOutputDir {
 public:
  /// Creates the parent folder if needed and the staging folder. Throws
  /// InputError "<final_dir>: ..." when `final_dir` exists and is not a
  /// folder, or the staging folder cannot be created (e.g. no permission).
  explicit AtomicOutputDir(std::filesystem::path final_dir);
  /// Removes the staging folder unless Commit() succeeded; never throws.
  ~AtomicOutputDir();

  AtomicOutputDir(const AtomicOutputDir&) = delete;
  AtomicOutputDir& operator=(const AtomicOutputDir&) = delete;

  /// The folder to write into until Commit().
  const std::filesystem::path& staging() const { return staging_; }
  /// The folder the output will have after Commit().
  const std::filesystem::path& final_dir() const { return final_; }
  bool committed() const { return committed_; }

  /// Moves the staging folder into place (see the steps above). Throws
  /// std::filesystem::filesystem_error if a rename fails (the previous
  /// output, if any, is restored first) and std::logic_error when called
  /// twice.
  void Commit();

 private:
  std::filesystem::path final_;
  std::filesystem::path staging_;
  bool committed_ = false;
};

}  // namespace lvlin
