#pragma once
// AtomicOutputDir: an output folder that appears complete or not at all, and
// that never costs the user a file lvlin did not write.
//
// A run writes everything into a staging folder beside the final one (same
// parent, so the final rename never crosses a file system), named
// ".<final name>.staging-<pid>-<counter>-<random>". Commit() writes the
// marker file `.lvlin-output` into it and renames it into place; an existing
// output folder is replaced safely:
//     1. rename  final   -> .<name>.old-<...>   (old output kept aside)
//     2. rename  staging -> final               (on failure, 1 is undone)
//     3. remove  the old folder
// If the run fails (an exception unwinds past the object), the destructor
// removes the staging folder, so bad input leaves no half-written output and
// the previous output folder untouched. With InstallOutputCleanupOnSignals()
// (the `lvlin` command calls it first thing), SIGINT, SIGTERM and SIGHUP
// remove every live staging folder before the process exits.
//
// What may be replaced (checked in the constructor, InputError otherwise):
//   - a folder that does not exist yet, or an empty one;
//   - a folder lvlin wrote: it holds the marker `.lvlin-output`.
// Never: a folder that holds (at any depth) one of the run's inputs, the
// current folder or one of its parents, or any other non-empty folder.
//
//   AtomicOutputDir out(options.out_dir, {options.case_file});
//   WriteReportJson(report, out.staging() / "report.json");
//   out.Commit();
//
// Not thread-safe; one object per output folder.

#include <filesystem>
#include <vector>

namespace lvlin {

/// The marker file every committed lvlin output folder holds.
inline constexpr const char* kOutputMarkerFile = ".lvlin-output";

class AtomicOutputDir {
 public:
  /// Checks that `final_dir` may be (re)placed (see above), creates the
  /// parent folder if needed and the staging folder. `inputs` are the files
  /// and folders the run reads. Throws InputError "<final_dir>: ..." when the
  /// folder may not be replaced, exists and is not a folder, or the staging
  /// folder cannot be created (e.g. no permission).
  explicit AtomicOutputDir(std::filesystem::path final_dir, const std::vector<std::filesystem::path>& inputs = {});
  /// Removes the staging folder unless Commit() succeeded; never throws.
  ~AtomicOutputDir();

  AtomicOutputDir(const AtomicOutputDir&) = delete;
  AtomicOutputDir& operator=(const AtomicOutputDir&) = delete;

  /// The folder to write into until Commit().
  const std::filesystem::path& staging() const { return staging_; }
  /// The folder the output will have after Commit().
  const std::filesystem::path& final_dir() const { return final_; }
  bool committed() const { return committed_; }

  /// Writes the marker and moves the staging folder into place (see the
  /// steps above). Throws std::filesystem::filesystem_error if a rename fails
  /// (the previous output, if any, is restored first) and std::logic_error
  /// when called twice.
  void Commit();

 private:
  std::filesystem::path final_;
  std::filesystem::path staging_;
  bool committed_ = false;
};

/// Throws InputError "<dir>: ..." unless `dir` may be replaced by an lvlin
/// output (the rules above). AtomicOutputDir calls it; campaign folders,
/// which are written in place, call it too.
void CheckReplaceableOutputDir(const std::filesystem::path& dir, const std::vector<std::filesystem::path>& inputs);

/// Writes the `.lvlin-output` marker into `dir` (campaign folders written in
/// place mark themselves before their first sample).
void WriteOutputMarker(const std::filesystem::path& dir);

/// Handles SIGINT, SIGTERM and SIGHUP: on one, a clean-up thread removes
/// every live AtomicOutputDir staging folder and ends the process with
/// status 128 + signal. Call once, early in main().
void InstallOutputCleanupOnSignals();

}  // namespace lvlin
