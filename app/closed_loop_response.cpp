#include "app/closed_loop_response.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "lib/format_number.h"
#include "models/launch_vehicle_plant.h"
#include "models/simulation.h"

namespace lvlin {
namespace {

bool HasSignal(const LaunchVehiclePlant& plant, const std::string& name) {
  return plant.signals().Find(name).has_value();
}

bool IsWind(const std::string& input) { return input.rfind("wind.", 0) == 0; }

double PeakAbs(const Eigen::VectorXd& v) { return v.size() ? v.cwiseAbs().maxCoeff() : 0.0; }

}  // namespace

void ClosedLoopResponseOptions::Validate() const {
  grid.Validate();
  auto positive = [](double v, const char* name) {
    if (!(std::isfinite(v) && v > 0))
      throw std::invalid_argument(std::string("ClosedLoopResponseOptions::") + name +
                                  " must be positive and finite, got " + FormatNumber(v));
  };
  positive(simulation_step_s, "simulation_step_s");
  positive(attitude_step_rad, "attitude_step_rad");
  positive(wind_step_m_s, "wind_step_m_s");
  if (simulation_step_s > grid.step_s)
    throw std::invalid_argument("ClosedLoopResponseOptions::simulation_step_s must not exceed grid.step_s");
}

LinearizationRequest ClosedLoopRequest(const LaunchVehiclePlant& plant, const AnalysisRequest& a,
                                       const OperatingPoint& point) {
  LinearizationRequest r = DefaultClosedLoopRequest(plant, point);
  if (!a.closed_loop_inputs.empty()) r.inputs = a.closed_loop_inputs;
  if (!a.closed_loop_outputs.empty()) r.outputs = a.closed_loop_outputs;
  if (!a.closed_loop_inputs.empty() || !a.closed_loop_outputs.empty())
    r.where = {plant.vehicle().source_file, std::nullopt, "analysis.closed_loop"};
  if (r.inputs.empty() || r.outputs.empty()) r.inputs.clear();
  return r;
}

LinearizationRequest DefaultClosedLoopRequest(const LaunchVehiclePlant& plant, const OperatingPoint& point) {
  LinearizationRequest r;
  r.where = {plant.vehicle().source_file, std::nullopt, "analysis"};
  if (!plant.vehicle().gnc.enabled) return r;
  r.inputs = {"gnc.pitch_ref", "gnc.yaw_ref"};
  if (plant.has_roll_authority()) r.inputs.push_back("gnc.roll_ref");
  const std::string& pre = plant.nozzle_prefix(0);
  r.outputs = {"body.pitch", "body.yaw", pre + "nozzle.pitch", pre + "nozzle.yaw"};
  SignalValues values;
  Eigen::VectorXd xdot;
  plant.Evaluate(point.t, point.x, point.injection.empty() ? nullptr : &point.injection, &values, &xdot);
  if (values.computed(plant.signal("aero.dynamic_pressure")) >= kClosedLoopMinDynamicPressure) {
    for (const char* w : {"wind.disturbance.y", "wind.disturbance.z"}) r.inputs.push_back(w);
    for (const char* a : {"aero.alpha", "aero.beta"}) r.outputs.push_back(a);
  }
  r.inputs.erase(std::remove_if(r.inputs.begin(), r.inputs.end(), [&](const std::string& s) { return !HasSignal(plant, s); }),
                 r.inputs.end());
  r.outputs.erase(
      std::remove_if(r.outputs.begin(), r.outputs.end(), [&](const std::string& s) { return !HasSignal(plant, s); }),
      r.outputs.end());
  return r;
}

ClosedLoopResponses ComputeClosedLoopResponses(const LaunchVehiclePlant& plant, const OperatingPoint& point,
                                               const LinearizationRequest& request,
                                               const ClosedLoopResponseOptions& options,
                                               const LinearizeOptions& linearize) {
  options.Validate();
  ClosedLoopResponses out;
  out.request = request;
  if (request.inputs.empty() || request.outputs.empty()) return out;
  out.taylor = FirstOrderTaylorApproximation(plant, point, request, linearize);
  out.evaluations += out.taylor.evaluations;
  const LinearModel& m = out.taylor.model;

  // The nonlinear runs: the same injection as the trim (its signal offsets),
  // then the step added to one input.
  SignalInjection base = point.injection.empty() ? SignalInjection::None(plant.signals()) : point.injection;
  SimulationOptions so;
  so.method = SimulationOptions::Method::kRk4;
  so.t0 = point.t;
  so.t1 = point.t + options.grid.step_s * (options.grid.num_samples() - 1);
  so.step = options.simulation_step_s;
  so.log_interval = options.grid.step_s;
  so.log_signals = request.outputs;
  so.injection = &base;
  const SimulationResult reference = Simulate(plant, point.x, so);
  out.evaluations += reference.evaluations;
  const int samples = std::min<int>(options.grid.num_samples(), static_cast<int>(reference.time.size()));

  for (int j = 0; j < m.num_inputs(); ++j) {
    ClosedLoopInputResponse r;
    r.input = m.input_names[static_cast<std::size_t>(j)];
    r.input_unit = m.input_units[static_cast<std::size_t>(j)];
    r.amplitude = IsWind(r.input) ? options.wind_step_m_s : options.attitude_step_rad;
    r.step = ComputeTimeResponse(m, TimeResponseKind::kStep, j, options.grid);
    r.impulse = ComputeTimeResponse(m, TimeResponseKind::kImpulse, j, options.grid);
    SignalInjection stepped = base;
    for (int id : plant.signals().Resolve(r.input)) stepped.delta(id) += r.amplitude;
    so.injection = &stepped;
    const SimulationResult run = Simulate(plant, point.x, so);
    out.evaluations += run.evaluations;
    r.nonlinear = Eigen::MatrixXd::Zero(r.step.outputs.rows(), m.num_outputs());
    for (int o = 0; o < m.num_outputs(); ++o) {
      const std::string& name = m.output_names[static_cast<std::size_t>(o)];
      const Eigen::VectorXd d = (run.series(name) - reference.series(name)) / r.amplitude;
      r.nonlinear.col(o).head(samples) = d.head(samples);
    }
    // Against the largest response of this input in the output's unit: a
    // cross-coupled output (body.yaw from the pitch command, 1e-4 of the
    // pitch response) is judged on the scale of the response it couples from.
    for (int o = 0; o < m.num_outputs(); ++o) {
      double scale = 0;
      for (int q = 0; q < m.num_outputs(); ++q)
        if (m.output_units[static_cast<std::size_t>(q)] == m.output_units[static_cast<std::size_t>(o)])
          scale = std::max(scale, PeakAbs(r.nonlinear.col(q)));
      const double diff = PeakAbs(r.step.outputs.col(o).head(samples) - r.nonlinear.col(o).head(samples));
      r.relative_difference.push_back(scale > 0 ? diff / scale : 0.0);
    }
    out.inputs.push_back(std::move(r));
  }
  return out;
}

nlohmann::json ClosedLoopJson(const ClosedLoopResponses& r) {
  nlohmann::json j;
  j["inputs"] = nlohmann::json::array();
  for (const ClosedLoopInputResponse& in : r.inputs) {
    if (!j.contains("window_s")) {
      j["window_s"] = in.step.time.empty() ? 0.0 : in.step.time.back();
      j["interval_s"] = in.step.time.size() > 1 ? in.step.time[1] - in.step.time[0] : 0.0;
    }
    nlohmann::json e = {{"input", in.input}, {"unit", in.input_unit}, {"amplitude", in.amplitude}};
    e["outputs"] = nlohmann::json::array();
    for (std::size_t o = 0; o < in.step.outputs_names.size(); ++o) {
      const auto col = static_cast<Eigen::Index>(o);
      e["outputs"].push_back({{"output", in.step.outputs_names[o]},
                              {"unit", in.step.output_units.size() > o ? in.step.output_units[o] : ""},
                              {"step_final", in.step.outputs(in.step.outputs.rows() - 1, col)},
                              {"step_peak", PeakAbs(in.step.outputs.col(col))},
                              {"nonlinear_peak", PeakAbs(in.nonlinear.col(col))},
                              {"relative_difference", in.relative_difference[o]}});
    }
    j["inputs"].push_back(std::move(e));
  }
  return j;
}

std::string ClosedLoopMarkdown(const ClosedLoopResponses& r) {
  std::ostringstream md;
  if (r.inputs.empty()) {
    md << "No closed-loop responses (the GNC is disabled: no loop to close).\n";
    return md.str();
  }
  const TimeResponse& s0 = r.inputs.front().step;
  md << "Closed-loop model (GNC and TVC loops closed, no openings): " << Counted(r.taylor.model.num_states(), "state")
     << ". Step and impulse responses of the linear model over " << FormatNumber(s0.time.back()) << " s, every "
     << FormatNumber(s0.time.size() > 1 ? s0.time[1] : 0.0)
     << " s (exact discretisation), per unit of the input; the nonlinear column is the nonlinear model's response "
        "to a small step of the input from the same trimmed state, less the unperturbed run, divided by the step. "
        "Difference: max |linear - nonlinear| over the window relative to the largest response of that input in the "
        "output's unit (linearisation error plus the flight time advancing, which the frozen-time model leaves "
        "out). Wind inputs and aerodynamic angles are included from a dynamic pressure of "
     << FormatNumber(kClosedLoopMinDynamicPressure) << " Pa.\n\n";
  md << "| input (step) | output | linear step final | linear step peak | nonlinear peak | difference |\n";
  md << "|---|---|---|---|---|---|\n";
  for (const ClosedLoopInputResponse& in : r.inputs) {
    for (std::size_t o = 0; o < in.step.outputs_names.size(); ++o) {
      const auto col = static_cast<Eigen::Index>(o);
      const std::string unit = (in.step.output_units.size() > o ? in.step.output_units[o] : std::string("1")) +
                               "/" + in.input_unit;
      md << "| `" << in.input << "` (" << FormatNumber(in.amplitude) << " " << in.input_unit << ") | `"
         << in.step.outputs_names[o] << "` | " << FormatNumber(in.step.outputs(in.step.outputs.rows() - 1, col))
         << " " << unit << " | " << FormatNumber(PeakAbs(in.step.outputs.col(col))) << " " << unit << " | "
         << FormatNumber(PeakAbs(in.nonlinear.col(col))) << " " << unit << " | "
         << FormatNumber(100.0 * in.relative_difference[o], 3) << " % |\n";
    }
  }
  return md.str();
}

}  // namespace lvlin
