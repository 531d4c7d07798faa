#pragma once
// Time simulation of any lvlin::System with signal logging.
//
// Integrators:
//   kRk4            classical fixed-step Runge-Kutta 4 (step `step`);
//   kDormandPrince  adaptive embedded Runge-Kutta 5(4) of Dormand & Prince
//                   (J. Comput. Appl. Math. 6(1), 1980), FSAL, local error
//                   controlled per component by
//                   |err_i| <= abs_tol * scale_i + rel_tol * |x_i|,
//                   scale_i the System's tangent_scale (so the tolerance has
//                   the units of each state), standard step-size controller
//                   h_new = h * clamp(0.9 err^-1/5, 0.2, 5).
// After every step the state is projected back onto its manifold with
// Retract(x, 0) (for the launcher: the attitude quaternion renormalised).
//
// Logging: at t0 and every `log_interval` seconds (steps are shortened to
// land on each log time) the computed value of every logged signal and the
// whole state are recorded, from a System::Evaluate at that (t, x).
//
// The same SignalInjection applies through the whole run (e.g. a GNC opening
// with a constant perturbation: a step input applied at t0).
//
// Throws InputError for an unknown logged signal name, std::runtime_error
// when the adaptive step falls below `min_step` or the state stops being
// finite (with the time).

#include <Eigen/Dense>
#include <filesystem>
#include <string>
#include <vector>

#include "lib/signals.h"
#include "lib/system.h"

namespace lvlin {

struct SimulationOptions {
  enum class Method { kRk4, kDormandPrince };
  Method method = Method::kRk4;
  double t0 = 0;               ///< start time (s)
  double t1 = 1;               ///< end time (s), > t0
  double step = 1e-3;          ///< RK4 step, initial step for Dormand-Prince (s)
  double log_interval = 1e-2;  ///< time between logged samples (s)
  /// Dormand-Prince tolerances: relative (1) and absolute in units of the
  /// tangent scale (1). Defaults resolve the TVC loop to ~1e-6 of a stroke.
  double rel_tol = 1e-7;
  double abs_tol = 1e-6;
  double min_step = 1e-9;      ///< (s)
  double max_step = 1e-2;      ///< (s)
  /// Signals to log by name (groups expand); empty: every signal.
  std::vector<std::string> log_signals;
  /// Applied throughout; null: none.
  const SignalInjection* injection = nullptr;
};

struct SimulationResult {
  std::vector<double> time;                ///< logged times (s)
  std::vector<std::string> signal_names;   ///< logged signals
  std::vector<std::string> signal_units;
  std::vector<int> signal_ids;             ///< ids in the System's registry
  Eigen::MatrixXd signals;                 ///< samples x signals, computed values
  Eigen::MatrixXd states;                  ///< samples x num_states
  Eigen::VectorXd final_state;
  long evaluations = 0;                    ///< System::Evaluate calls
  long steps = 0, rejected_steps = 0;

  /// Column of a logged signal; throws InputError if it was not logged.
  int column(std::string_view name) const;
  /// The logged time series of one signal.
  Eigen::VectorXd series(std::string_view name) const { return signals.col(column(name)); }
};

SimulationResult Simulate(const System& system, const Eigen::VectorXd& x0, const SimulationOptions& options);

/// Writes `time` and every logged signal, one row per sample, with a header
/// `time_s,<name>[unit],...`, to `path`.
void WriteSimulationCsv(const SimulationResult& result, const std::filesystem::path& path);

}  // namespace lvlin
