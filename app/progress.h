#pragma once
// Progress of long work on standard error, only when it is a terminal
// ("lvlin: montecarlo 412/1000 samples"); nothing when it is a file or a
// pipe, so logs and tests see no control characters. Thread-safe.

#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <mutex>
#include <string>

namespace lvlin {

class Progress {
 public:
  Progress(std::string what, std::size_t total) : what_(std::move(what)), total_(total), tty_(isatty(STDERR_FILENO) == 1) {}
  ~Progress() {
    if (tty_ && shown_) std::fputs("\n", stderr);
  }
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  /// One more item done.
  void Step() {
    const std::size_t done = ++done_;
    if (!tty_) return;
    std::lock_guard lock(mutex_);
    std::fprintf(stderr, "\rlvlin: %s %zu/%zu", what_.c_str(), done, total_);
    std::fflush(stderr);
    shown_ = true;
  }

 private:
  std::string what_;
  std::size_t total_;
  bool tty_;
  bool shown_ = false;
  std::atomic<std::size_t> done_{0};
  std::mutex mutex_;
};

}  // namespace lvlin
