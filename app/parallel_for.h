#pragma once
// ParallelFor: body(i) for i in [0, n) on `jobs` threads (0: every core),
// each thread taking the next index as it finishes one. Results must go to
// index i's own slot: the order in which indices finish varies, what they
// compute does not. body must not throw (a campaign records a failed item
// as a result); an escaping exception ends the program (std::terminate).

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <functional>
#include <string>
#include <thread>
#include <vector>

#include "lib/errors.h"

namespace lvlin {

/// Threads for `jobs` (0: std::thread::hardware_concurrency(), at least 1).
inline int ResolveJobs(int jobs) {
  if (jobs > 0) return jobs;
  return std::max(1u, std::thread::hardware_concurrency());
}

/// Checks a --jobs option: InputError unless jobs >= 0.
inline void CheckJobsOption(int jobs) {
  if (jobs < 0) throw InputError({"", std::nullopt, "--jobs"}, "must be >= 0 (0: every core), got " + std::to_string(jobs));
}

/// "1 thread", "2 threads".
inline std::string ResolveJobsText(int jobs) {
  const int n = ResolveJobs(jobs);
  return std::to_string(n) + (n == 1 ? " thread" : " threads");
}

inline void ParallelFor(std::size_t n, int jobs, const std::function<void(std::size_t)>& body) {
  const std::size_t threads = std::min<std::size_t>(static_cast<std::size_t>(ResolveJobs(jobs)), n);
  std::atomic<std::size_t> next{0};
  auto worker = [&] {
    for (std::size_t i = next++; i < n; i = next++) body(i);
  };
  if (threads <= 1) {
    worker();
    return;
  }
  std::vector<std::thread> pool;
  for (std::size_t t = 0; t < threads; ++t) pool.emplace_back(worker);
  for (auto& th : pool) th.join();
}

}  // namespace lvlin
