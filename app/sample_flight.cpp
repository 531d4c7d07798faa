#include "app/sample_flight.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "lib/closest_names.h"
#include "lib/format_number.h"
#include "lib/toml_reader.h"
#include "models/launch_vehicle_plant.h"

namespace lvlin {
namespace {

constexpr double kLogInterval = 5e-3;  // s: the peaks' sampling
constexpr const char* kQAlpha = "q_alpha";

// "<p>pistonN.rate" -> "<p>pistonN.pos"; "" for any other name.
std::string StrokeOfRate(const std::string& name) {
  const std::string suffix = ".rate";
  if (name.size() <= suffix.size() || name.compare(name.size() - suffix.size(), suffix.size(), suffix) != 0) return {};
  const std::string base = name.substr(0, name.size() - suffix.size());
  const std::size_t dot = base.rfind('.');
  const std::string leaf = dot == std::string::npos ? base : base.substr(dot + 1);
  if (leaf.rfind("piston", 0) != 0 || leaf.size() == 6) return {};
  return base + ".pos";
}

bool Has(const SignalRegistry& r, const std::string& name) { return r.Find(name).has_value(); }

std::vector<std::string> DefaultPeaks(const LaunchVehiclePlant& plant) {
  const SignalRegistry& r = plant.signals();
  std::vector<std::string> out;
  auto add = [&](const std::string& name) {
    if (Has(r, name)) out.push_back(name);
  };
  add("aero.alpha");
  add("aero.beta");
  if (Has(r, "aero.dynamic_pressure") && Has(r, "aero.alpha") && Has(r, "aero.beta")) out.push_back(kQAlpha);
  for (int k = 0; k < plant.num_nozzles(); ++k) {
    const std::string p = plant.nozzle_prefix(k);
    add(p + "nozzle.pitch");
    add(p + "nozzle.yaw");
    for (const char* piston : {"piston1", "piston2"}) {
      add(p + piston + ".pos");
      if (Has(r, p + piston + ".pos")) out.push_back(p + piston + ".rate");
      add(p + piston + ".force");
    }
    for (const char* h : {"nozzle.hinge_force.y", "nozzle.hinge_force.z", "nozzle.hinge_torque.y",
                          "nozzle.hinge_torque.z"})
      add(p + h);
  }
  add("gnc.pitch_error");
  add("gnc.yaw_error");
  for (const SignalSpec& s : r.specs())
    if (s.name.rfind("load.", 0) == 0 && s.name.find(".bending_moment.") != std::string::npos) out.push_back(s.name);
  return out;
}

// "<p>pistonN.rate" when it is the derived stroke rate, not a signal.
std::string DerivedRateStroke(const SignalRegistry& r, const std::string& name) {
  const std::string stroke = StrokeOfRate(name);
  return !stroke.empty() && !Has(r, name) && Has(r, stroke) ? stroke : std::string();
}

// The logged signals a peak needs.
void NeededSignals(const SignalRegistry& r, const std::string& peak, std::vector<std::string>& log) {
  auto need = [&](const std::string& s) {
    if (std::find(log.begin(), log.end(), s) == log.end()) log.push_back(s);
  };
  if (peak == kQAlpha) {
    need("aero.dynamic_pressure");
    need("aero.alpha");
    need("aero.beta");
  } else if (const std::string stroke = DerivedRateStroke(r, peak); !stroke.empty()) {
    need(stroke);
  } else {
    need(peak);
  }
}

}  // namespace

std::optional<FlightRequest> ReadFlightRequest(const TomlTable& montecarlo) {
  const std::optional<TomlTable> t = montecarlo.OptionalTable("simulation");
  if (!t) return std::nullopt;
  FlightRequest r;
  r.where = t->Where();
  r.t1_where = t->Where("t1_s");
  r.window_where = t->Where("window_start_s");
  r.step_where = t->Where("step_s");
  r.t1_s = t->Number("t1_s");
  if (t->Has("window_start_s")) r.window_start_s = t->Number("window_start_s");
  r.method = t->Choice("method", {"dopri", "rk4"}, "dopri") == "rk4" ? SimulationOptions::Method::kRk4
                                                                     : SimulationOptions::Method::kDormandPrince;
  r.step_s = t->Number("step_s", 1e-3, NumberRule::kPositive);
  if (t->Has("peaks")) {
    r.peaks = t->StringArray("peaks");
    if (r.peaks.empty()) throw t->Error("peaks", "names no signal (leave the key out for the default set)");
    for (std::size_t i = 0; i < r.peaks.size(); ++i) r.peaks_where.push_back(t->WhereElement("peaks", i));
  }
  if (const std::optional<TomlTable> limits = t->OptionalTable("limits")) {
    for (const std::string& name : limits->Keys()) {
      r.limits.emplace_back(name, limits->Number(name, NumberRule::kPositive));
      r.limits_where.push_back(limits->Where(name));
    }
  }
  return r;
}

std::vector<std::string> ResolvePeaks(const FlightRequest& request, const LaunchVehiclePlant& plant,
                                      double initial_time_s) {
  if (!(request.t1_s > initial_time_s))
    throw InputError(request.t1_where, "must be after initial.time_s (" + FormatNumber(initial_time_s) +
                                           " s), got " + FormatNumber(request.t1_s) + " s");
  const double window = request.window_start_s.value_or(initial_time_s);
  if (request.window_start_s && !(window >= initial_time_s && window < request.t1_s))
    throw InputError(request.window_where, "must be in [initial.time_s, t1_s) = [" + FormatNumber(initial_time_s) +
                                               ", " + FormatNumber(request.t1_s) + ") s, got " +
                                               FormatNumber(window) + " s");
  // The simulation's own bounds (rows, steps, a step the time resolves), at
  // the key they are about.
  SimulationOptions o;
  o.t0 = initial_time_s;
  o.t1 = request.t1_s;
  o.step = request.step_s;
  o.log_interval = kLogInterval;
  try {
    CheckSimulationOptions(o, "initial.time_s", "t1_s", "step_s");
  } catch (const InputError& e) {
    throw InputError(e.where().key == "step_s" ? request.step_where : request.t1_where, e.problem());
  }

  const SignalRegistry& r = plant.signals();
  std::vector<std::string> out;
  auto add = [&](const std::string& name) {
    if (std::find(out.begin(), out.end(), name) == out.end()) out.push_back(name);
  };
  if (request.peaks.empty()) {
    for (const std::string& p : DefaultPeaks(plant)) add(p);
  }
  for (std::size_t i = 0; i < request.peaks.size(); ++i) {
    const std::string& name = request.peaks[i];
    if (name == kQAlpha) {
      for (const char* s : {"aero.dynamic_pressure", "aero.alpha", "aero.beta"})
        if (!Has(r, s)) throw InputError(request.peaks_where[i], "q_alpha needs the signal " + std::string(s));
      add(name);
    } else if (!DerivedRateStroke(r, name).empty()) {
      add(name);
    } else {
      try {
        for (int id : r.Resolve(name)) add(r.spec(id).name);
      } catch (const InputError& e) {
        throw InputError(request.peaks_where[i], e.problem());
      }
    }
  }
  for (std::size_t i = 0; i < request.limits.size(); ++i) {
    const std::string& name = request.limits[i].first;
    if (std::find(out.begin(), out.end(), name) != out.end()) continue;
    throw InputError(request.limits_where[i], "'" + name + "' is not one of the flight's peaks" + ClosestKnownHint(name, out));
  }
  return out;
}

FlightOutcome FlySample(const LaunchVehiclePlant& plant, const FlightRequest& request,
                        const std::vector<std::string>& peaks) {
  FlightOutcome out;
  out.peaks.assign(peaks.size(), std::numeric_limits<double>::quiet_NaN());
  const double t0 = plant.vehicle().initial.time;
  SimulationOptions o;
  o.method = request.method;
  o.t0 = t0;
  o.t1 = request.t1_s;
  o.step = request.step_s;
  o.log_interval = kLogInterval;
  for (const std::string& p : peaks) NeededSignals(plant.signals(), p, o.log_signals);
  SimulationResult sim;
  try {
    sim = Simulate(plant, plant.InitialState(), o);
  } catch (const std::runtime_error& e) {
    out.status = "diverged";
    out.message = e.what();
    return out;
  }
  // The window's rows: every logged time at or after its start.
  const double start = request.window_start_s.value_or(t0);
  const auto first = static_cast<Eigen::Index>(
      std::lower_bound(sim.time.begin(), sim.time.end(), start - 1e-9) - sim.time.begin());
  const Eigen::Index rows = static_cast<Eigen::Index>(sim.time.size());
  for (std::size_t k = 0; k < peaks.size(); ++k) {
    const std::string& name = peaks[k];
    double peak = 0.0;
    if (name == kQAlpha) {
      const Eigen::VectorXd q = sim.series("aero.dynamic_pressure"), a = sim.series("aero.alpha"),
                            b = sim.series("aero.beta");
      for (Eigen::Index i = first; i < rows; ++i) peak = std::max(peak, std::abs(q(i)) * std::hypot(a(i), b(i)));
    } else if (const std::string stroke = DerivedRateStroke(plant.signals(), name); !stroke.empty()) {
      const Eigen::VectorXd x = sim.series(stroke);
      for (Eigen::Index i = first; i < rows; ++i) {
        const Eigen::Index lo = std::max(first, i - 1), hi = std::min(rows - 1, i + 1);
        if (hi > lo) peak = std::max(peak, std::abs((x(hi) - x(lo)) / (sim.time[static_cast<std::size_t>(hi)] -
                                                                          sim.time[static_cast<std::size_t>(lo)])));
      }
    } else {
      const Eigen::VectorXd v = sim.series(name);
      for (Eigen::Index i = first; i < rows; ++i) peak = std::max(peak, std::abs(v(i)));
    }
    out.peaks[k] = peak;
  }
  out.pass = true;
  for (const auto& [name, limit] : request.limits) {
    const auto it = std::find(peaks.begin(), peaks.end(), name);
    const double v = out.peaks[static_cast<std::size_t>(it - peaks.begin())];
    if (!(v <= limit)) {
      out.pass = false;
      out.message += (out.message.empty() ? "" : "; ") + name + " peak " + FormatNumber(v, 4) + " above its limit " +
                     FormatNumber(limit, 4);
    }
  }
  return out;
}

std::string DescribeFlight(const FlightRequest& r) {
  std::string s = "t1 " + FormatNumber(r.t1_s) + " s, window from " +
                  (r.window_start_s ? FormatNumber(*r.window_start_s) + " s" : std::string("the initial time")) +
                  ", " + (r.method == SimulationOptions::Method::kRk4 ? "rk4" : "dopri") + " step " +
                  FormatNumber(r.step_s) + " s";
  for (const auto& [name, limit] : r.limits) s += ", limit " + name + " " + FormatNumber(limit);
  return s;
}

}  // namespace lvlin
