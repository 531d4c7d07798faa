#include "models/simulation.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <stdexcept>

#include "lib/errors.h"
#include "lib/format_number.h"
#include "lib/option_check.h"

namespace lvlin {
namespace {

// Dormand-Prince 5(4) tableau.
constexpr double c2 = 1.0 / 5, c3 = 3.0 / 10, c4 = 4.0 / 5, c5 = 8.0 / 9;
constexpr double a21 = 1.0 / 5;
constexpr double a31 = 3.0 / 40, a32 = 9.0 / 40;
constexpr double a41 = 44.0 / 45, a42 = -56.0 / 15, a43 = 32.0 / 9;
constexpr double a51 = 19372.0 / 6561, a52 = -25360.0 / 2187, a53 = 64448.0 / 6561, a54 = -212.0 / 729;
constexpr double a61 = 9017.0 / 3168, a62 = -355.0 / 33, a63 = 46732.0 / 5247, a64 = 49.0 / 176,
                 a65 = -5103.0 / 18656;
constexpr double b1 = 35.0 / 384, b3 = 500.0 / 1113, b4 = 125.0 / 192, b5 = -2187.0 / 6784, b6 = 11.0 / 84;
// b - b* (5th minus 4th order weights).
constexpr double e1 = 71.0 / 57600, e3 = -71.0 / 16695, e4 = 71.0 / 1920, e5 = -17253.0 / 339200,
                 e6 = 22.0 / 525, e7 = -1.0 / 40;

class Integrator {
 public:
  Integrator(const System& system, const SimulationOptions& options)
      : system_(system), options_(options) {}

  /// The state derivative at (t, x); the readout signals only when
  /// `readouts` (an evaluation at a log time, not a stage of a step).
  Eigen::VectorXd F(double t, const Eigen::VectorXd& x, bool readouts = false) {
    Eigen::VectorXd xdot(system_.num_states());
    values_.set_readouts_wanted(readouts);
    system_.Evaluate(t, x, options_.injection, &values_, &xdot);
    ++evaluations_;
    return xdot;
  }
  const SignalValues& values() const { return values_; }
  long evaluations() const { return evaluations_; }

 private:
  const System& system_;
  const SimulationOptions& options_;
  SignalValues values_;
  long evaluations_ = 0;
};

void CheckFiniteState(const Eigen::VectorXd& x, double t) {
  if (!x.allFinite())
    throw std::runtime_error("simulation: the state is no longer finite at t = " + std::to_string(t) + " s");
}

}  // namespace

int SimulationResult::column(std::string_view name) const {
  for (size_t i = 0; i < signal_names.size(); ++i)
    if (signal_names[i] == name) return static_cast<int>(i);
  throw InputError(InputLocation{"", std::nullopt, std::string(name)}, "signal not logged in this simulation");
}

std::string SimulationOptions::Validate() const {
  return OptionCheck()
      .InOpenClosed("rel_tol", rel_tol, 0, 1)
      .Positive("abs_tol", abs_tol)
      .Positive("min_step", min_step)
      .Positive("max_step", max_step)
      .Require(min_step <= max_step,
               [&] {
                 return "min_step (" + FormatNumber(min_step) + " s) must not exceed max_step (" +
                        FormatNumber(max_step) + " s)";
               })
      .message();
}

double SimulationRows(const SimulationOptions& o) {
  return std::floor((o.t1 - o.t0) / o.log_interval + 1e-9) + 1;
}

double SimulationSteps(const SimulationOptions& o) {
  // Each log interval is integrated on its own, its last step shortened.
  const double longest = o.method == SimulationOptions::Method::kRk4 ? o.step : o.max_step;
  return (SimulationRows(o) - 1) * std::max(1.0, std::ceil(o.log_interval / longest * (1 - 1e-12)));
}

void CheckSimulationOptions(const SimulationOptions& o, const std::string& t0_name, const std::string& t1_name,
                            const std::string& step_name) {
  auto error = [](const std::string& name, const std::string& message) {
    return InputError(InputLocation{"", std::nullopt, name}, message);
  };
  if (!std::isfinite(o.t0)) throw error(t0_name, "must be a finite number, got " + FormatNumber(o.t0));
  if (!std::isfinite(o.t1)) throw error(t1_name, "must be a finite number, got " + FormatNumber(o.t1));
  if (!(o.t1 > o.t0))
    throw error(t1_name, "must exceed " + t0_name + " (" + FormatNumber(o.t0) + " s), got " + FormatNumber(o.t1) +
                             " s");
  if (!(o.step > 0) || !std::isfinite(o.step))
    throw error(step_name, "must be a finite positive number, got " + FormatNumber(o.step));
  if (!(o.log_interval > 0) || !std::isfinite(o.log_interval))
    throw InputError("simulation: log interval must be a finite positive number, got " +
                     FormatNumber(o.log_interval));
  const std::string span = "from " + FormatNumber(o.t0) + " s to " + FormatNumber(o.t1) + " s";
  const double rows = SimulationRows(o);
  if (!(rows <= kMaxSimulationRows))
    throw error(t1_name, "a run " + span + " logs " + FormatNumber(rows) + " rows (one every " +
                             FormatNumber(o.log_interval) + " s), more than the limit of " +
                             FormatNumber(kMaxSimulationRows));
  const double steps = SimulationSteps(o);
  if (!(steps <= kMaxSimulationSteps))
    throw error(step_name, "a run " + span + " in steps of " + FormatNumber(o.step) + " s takes " +
                               FormatNumber(steps) + " integration steps, more than the limit of " +
                               FormatNumber(kMaxSimulationSteps));
  // A step the flight time cannot resolve would never advance it.
  const double t_max = std::max(std::abs(o.t0), std::abs(o.t1));
  if ((t_max + o.step) - t_max < 0.5 * o.step)
    throw error(step_name, FormatNumber(o.step) + " s is below the resolution of the flight time at " +
                               FormatNumber(t_max) + " s");
}

SimulationResult Simulate(const System& system, const Eigen::VectorXd& x0, const SimulationOptions& o) {
  if (const std::string problem = o.Validate(); !problem.empty()) throw std::invalid_argument("Simulate: " + problem);
  CheckSimulationOptions(o);
  if (x0.size() != system.num_states()) throw std::logic_error("simulation: initial state has the wrong size");

  SimulationResult r;
  const SignalRegistry& reg = system.signals();
  if (o.log_signals.empty()) {
    for (int id = 0; id < reg.size(); ++id) r.signal_ids.push_back(id);
  } else {
    for (const std::string& name : o.log_signals)
      for (int id : reg.Resolve(name)) r.signal_ids.push_back(id);
  }
  for (int id : r.signal_ids) {
    r.signal_names.push_back(reg.spec(id).name);
    r.signal_units.push_back(reg.spec(id).unit);
  }
  const long num_samples = static_cast<long>(std::floor((o.t1 - o.t0) / o.log_interval + 1e-9)) + 1;
  r.signals.resize(num_samples, static_cast<long>(r.signal_ids.size()));
  r.states.resize(num_samples, system.num_states());

  Integrator in(system, o);
  const Eigen::VectorXd no_step = Eigen::VectorXd::Zero(system.num_tangent());
  // A log row: the signals of an evaluation at (t, x) with readouts, from a
  // new one or, when `evaluated`, from the one just made at the step's end.
  // The derivative of a new one is kept: the next step starts there.
  Eigen::VectorXd log_xdot;
  auto log = [&](long k, double t, const Eigen::VectorXd& x, bool evaluated) {
    if (!evaluated) log_xdot = in.F(t, x, true);
    r.time.push_back(t);
    for (size_t j = 0; j < r.signal_ids.size(); ++j) r.signals(k, j) = in.values().computed(r.signal_ids[j]);
    r.states.row(k) = x.transpose();
  };

  Eigen::VectorXd x = system.Retract(x0, no_step);
  double t = o.t0;
  log(0, t, x, false);
  const Eigen::VectorXd x_scale_dx = system.tangent_scale(x);
  // Per nonlinear-state tolerance scale: tangent scale where the layouts
  // coincide, 1 for the extra (quaternion) components.
  Eigen::VectorXd scale = Eigen::VectorXd::Ones(system.num_states());
  if (system.num_states() == system.num_tangent()) scale = x_scale_dx;

  double h = std::min(o.step, o.max_step);
  Eigen::VectorXd k1 = log_xdot;  // the derivative at (t0, x0)
  // Whether the signals at the current (t, x) are in the integrator's
  // values already (an accepted Dormand-Prince step that landed on the log
  // time evaluated its end with readouts), and whether the derivative at
  // (t, x) is log_xdot (RK4 after a new log row: its first stage).
  bool signals_at_end = false;
  bool log_xdot_at_start = true;
  for (long k = 1; k < num_samples; ++k) {
    const double t_log = o.t0 + k * o.log_interval;
    const double snap = 1e-12 * std::max(1.0, std::abs(t_log));  // (s) "at the log time"
    while (t < t_log - snap) {
      if (o.method == SimulationOptions::Method::kRk4) {
        const double hs = std::min(o.step, t_log - t);
        const Eigen::VectorXd s1 = log_xdot_at_start ? log_xdot : in.F(t, x);
        log_xdot_at_start = false;
        const Eigen::VectorXd s2 = in.F(t + hs / 2, x + hs / 2 * s1);
        const Eigen::VectorXd s3 = in.F(t + hs / 2, x + hs / 2 * s2);
        const Eigen::VectorXd s4 = in.F(t + hs, x + hs * s3);
        x = system.Retract(x + hs / 6 * (s1 + 2 * s2 + 2 * s3 + s4), no_step);
        t += hs;
        ++r.steps;
        CheckFiniteState(x, t);
      } else {
        // The adaptive step count is not known up front: stop at the bound.
        if (static_cast<double>(r.steps + r.rejected_steps) >= kMaxSimulationSteps)
          throw std::runtime_error("simulation: reached the limit of " + FormatNumber(kMaxSimulationSteps) +
                                   " integration steps at t = " + std::to_string(t) + " s");
        const bool clipped = h >= t_log - t - snap;  // this step ends on the log time
        const double hs = clipped ? t_log - t : h;
        const Eigen::VectorXd s2 = in.F(t + c2 * hs, x + hs * (a21 * k1));
        const Eigen::VectorXd s3 = in.F(t + c3 * hs, x + hs * (a31 * k1 + a32 * s2));
        const Eigen::VectorXd s4 = in.F(t + c4 * hs, x + hs * (a41 * k1 + a42 * s2 + a43 * s3));
        const Eigen::VectorXd s5 = in.F(t + c5 * hs, x + hs * (a51 * k1 + a52 * s2 + a53 * s3 + a54 * s4));
        const double t_end = clipped ? t_log : t + hs;
        const Eigen::VectorXd s6 =
            in.F(t_end, x + hs * (a61 * k1 + a62 * s2 + a63 * s3 + a64 * s4 + a65 * s5));
        const Eigen::VectorXd x5 = x + hs * (b1 * k1 + b3 * s3 + b4 * s4 + b5 * s5 + b6 * s6);
        // A step that lands on the log time evaluates its end with the
        // readouts: the log row takes them (at x5, which the projection
        // below changes by round-off only).
        const Eigen::VectorXd s7 = in.F(t_end, x5, clipped);
        const Eigen::VectorXd err = hs * (e1 * k1 + e3 * s3 + e4 * s4 + e5 * s5 + e6 * s6 + e7 * s7);
        double e = 0;
        for (int i = 0; i < err.size(); ++i) {
          const double tol = o.abs_tol * scale(i) + o.rel_tol * std::max(std::abs(x(i)), std::abs(x5(i)));
          e = std::max(e, std::abs(err(i)) / tol);
        }
        if (!std::isfinite(e)) e = 1e10;
        const double factor = std::clamp(0.9 * std::pow(std::max(e, 1e-10), -0.2), 0.2, 5.0);
        if (e <= 1.0) {
          t = t_end;
          x = system.Retract(x5, no_step);
          CheckFiniteState(x, t);
          k1 = s7;  // FSAL (the projection changes x by round-off only)
          signals_at_end = clipped;
          ++r.steps;
          if (!clipped) h = std::min(hs * factor, o.max_step);
        } else {
          ++r.rejected_steps;
          h = hs * factor;
          if (h < o.min_step)
            throw std::runtime_error("simulation: step size fell below " + std::to_string(o.min_step) +
                                     " s at t = " + std::to_string(t) + " s");
        }
      }
    }
    t = t_log;
    log(k, t, x, signals_at_end);
    log_xdot_at_start = !signals_at_end;  // a new log evaluation: its derivative
    signals_at_end = false;
  }
  r.final_state = x;
  r.evaluations = in.evaluations();
  return r;
}

void WriteSimulationCsv(const SimulationResult& r, const std::filesystem::path& path) {
  std::ofstream out(path);
  if (!out) throw std::runtime_error("cannot write " + path.string());
  out << "time_s";
  for (size_t j = 0; j < r.signal_names.size(); ++j) out << ',' << r.signal_names[j] << '[' << r.signal_units[j] << ']';
  out << '\n';
  // 10 significant digits, as printf's %.10g (std::to_chars' general form
  // with a precision is specified to match it, and is much faster).
  std::string row;
  char buf[32];
  auto append = [&](double v) {
    const auto end = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::general, 10).ptr;
    row.append(buf, end);
  };
  for (size_t k = 0; k < r.time.size(); ++k) {
    row.clear();
    append(r.time[k]);
    for (Eigen::Index j = 0; j < r.signals.cols(); ++j) {
      row += ',';
      append(r.signals(k, j));
    }
    row += '\n';
    out << row;
  }
  if (!out) throw std::runtime_error("error writing " + path.string());
}

}  // namespace lvlin
