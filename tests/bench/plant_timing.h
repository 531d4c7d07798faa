#pragma once
// Plain wall-clock timing shared by the plant benchmarks (bench_flexible,
// bench_nozzles): seconds per plant evaluation and the log-log slope of a
// cost against a size.
#include <Eigen/Dense>
#include <chrono>
#include <cmath>
#include <vector>

#include "models/launch_vehicle_plant.h"

namespace lvlin::bench {

using Clock = std::chrono::steady_clock;

inline double Seconds(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

struct EvalTiming {
  double seconds = 0;    ///< wall-clock time of one evaluation (s)
  Eigen::VectorXd xdot;  ///< the derivative it computed
};

/// Mean time of plant.Evaluate(0, x) over repetitions lasting at least
/// min_seconds, after one warm-up evaluation.
inline EvalTiming TimeEvaluations(const LaunchVehiclePlant& plant, const Eigen::VectorXd& x, double min_seconds) {
  SignalValues v;
  EvalTiming r;
  plant.Evaluate(0.0, x, nullptr, &v, &r.xdot);  // warm-up
  int reps = 0;
  const auto t0 = Clock::now();
  auto t1 = t0;
  do {
    plant.Evaluate(0.0, x, nullptr, &v, &r.xdot);
    ++reps;
    t1 = Clock::now();
  } while (Seconds(t0, t1) < min_seconds);
  r.seconds = Seconds(t0, t1) / reps;
  return r;
}

/// Least-squares slope b of log t = a + b log n.
inline double Slope(const std::vector<double>& n, const std::vector<double>& t) {
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  const double k = static_cast<double>(n.size());
  for (std::size_t i = 0; i < n.size(); ++i) {
    const double x = std::log(n[i]), y = std::log(t[i]);
    sx += x, sy += y, sxx += x * x, sxy += x * y;
  }
  return (k * sxy - sx * sy) / (k * sxx - sx * sx);
}

}  // namespace lvlin::bench
