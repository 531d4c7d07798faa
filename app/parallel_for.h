#pragma once
// The --jobs option of the campaigns (sweep, montecarlo) on top of
// lib/parallel_for.h: ParallelFor(n, jobs, body) runs body(i) for i in
// [0, n) on `jobs` threads (0: every core). A campaign's body records a
// failed item as a result; it must not throw.

#include <string>

#include "lib/errors.h"
#include "lib/parallel_for.h"

namespace lvlin {

/// Threads for `jobs` (0: std::thread::hardware_concurrency(), at least 1).
inline int ResolveJobs(int jobs) { return ResolveThreads(jobs); }

/// Checks a --jobs option: InputError unless jobs >= 0.
inline void CheckJobsOption(int jobs) {
  if (jobs < 0) throw InputError({"", std::nullopt, "--jobs"}, "must be >= 0 (0: every core), got " + std::to_string(jobs));
}

/// "1 thread", "2 threads".
inline std::string ResolveJobsText(int jobs) {
  const int n = ResolveJobs(jobs);
  return std::to_string(n) + (n == 1 ? " thread" : " threads");
}

}  // namespace lvlin
