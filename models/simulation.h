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
// whole state are recorded. The signals come from a System::Evaluate at
// that (t, x) with readouts; a Dormand-Prince step that lands on the log
// time makes that evaluation as its last stage (at the step's end before
// the projection, which changes x by round-off only), and RK4 starts its
// next step from the log's derivative, so logging costs no evaluation of
// its own. Stages between log times skip the readouts
// (SignalValues::set_readouts_wanted).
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
  /// "" or the first bad field (lib/option_check.h) of the Dormand-Prince
  /// controls: rel_tol in (0, 1], abs_tol, min_step and max_step positive,
  /// min_step <= max_step. The run's span and steps (t0, t1, step,
  /// log_interval) are a command's input: CheckSimulationOptions words them.
  std::string Validate() const;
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

/// Work bounds of one run: Simulate refuses (InputError) a run that needs
/// more integration steps or logged rows than these, before allocating.
inline constexpr double kMaxSimulationSteps = 1e8;
inline constexpr double kMaxSimulationRows = 1e7;

/// Logged rows of a run: t0, then every log_interval up to t1 (as a double:
/// it may not fit an integer). Needs finite t0 < t1 and log_interval > 0.
double SimulationRows(const SimulationOptions& options);
/// Integration steps of a run: exact for RK4; for Dormand-Prince the least
/// it can take (no step longer than max_step or than a log interval).
double SimulationSteps(const SimulationOptions& options);

/// Throws InputError unless t0 and t1 are finite, t1 > t0, step and
/// log_interval positive, the step advances the time at t1, and the run
/// keeps within kMaxSimulationRows and kMaxSimulationSteps. `t0_name`,
/// `t1_name` and `step_name` are the names messages give the three (a
/// command's options, e.g. "--t1"); the defaults are the option fields.
void CheckSimulationOptions(const SimulationOptions& options, const std::string& t0_name = "t0",
                            const std::string& t1_name = "t1", const std::string& step_name = "step");

/// Throws std::invalid_argument "Simulate: <Validate()>" for bad options,
/// then runs CheckSimulationOptions. A Dormand-Prince run that shrinks its
/// steps until it would exceed kMaxSimulationSteps stops with
/// std::runtime_error.
SimulationResult Simulate(const System& system, const Eigen::VectorXd& x0, const SimulationOptions& options);

/// Writes `time` and every logged signal, one row per sample, with a header
/// `time_s,<name>[unit],...`, to `path`.
void WriteSimulationCsv(const SimulationResult& result, const std::filesystem::path& path);

}  // namespace lvlin
