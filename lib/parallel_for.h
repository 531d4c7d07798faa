#pragma once
// ParallelFor: body(i) for i in [0, n) on up to `threads` std::threads
// (0: every core, std::thread::hardware_concurrency(); 1: serially on the
// calling thread), each thread taking the next index as it finishes one.
//
// Results must go to index i's own slot: the order in which indices finish
// varies, what they compute does not, so a body that only reads shared data
// and writes its own slot gives results bit-identical to the serial run
// whatever the thread count.
//
// An exception escaping body(i) stops the handing out of further indices;
// once every thread has finished, the exception of the smallest failed index
// is rethrown on the calling thread (the same one a serial run would throw
// when the failing indices do not depend on timing).
//
// Nesting: a loop that already runs on every core (a campaign's samples)
// passes threads = 1 to the work it calls, so the machine is not
// oversubscribed.

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace lvlin {

/// Threads for a `threads` option (0: std::thread::hardware_concurrency(), at least 1).
inline int ResolveThreads(int threads) {
  if (threads > 0) return threads;
  return static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
}

inline void ParallelFor(std::size_t n, int threads, const std::function<void(std::size_t)>& body) {
  const std::size_t count = std::min<std::size_t>(static_cast<std::size_t>(ResolveThreads(threads)), n);
  if (count <= 1) {
    for (std::size_t i = 0; i < n; ++i) body(i);
    return;
  }
  std::atomic<std::size_t> next{0};
  std::atomic<bool> failed{false};
  std::mutex error_mutex;
  std::exception_ptr error;
  std::size_t error_index = n;
  auto worker = [&] {
    for (std::size_t i = next++; i < n && !failed.load(); i = next++) {
      try {
        body(i);
      } catch (...) {
        const std::lock_guard<std::mutex> lock(error_mutex);
        if (i < error_index) {
          error_index = i;
          error = std::current_exception();
        }
        failed = true;
      }
    }
  };
  std::vector<std::thread> pool;
  pool.reserve(count - 1);
  for (std::size_t t = 1; t < count; ++t) pool.emplace_back(worker);
  worker();
  for (auto& th : pool) th.join();
  if (error) std::rethrow_exception(error);
}

}  // namespace lvlin
