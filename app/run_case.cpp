#include "app/run_case.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <iomanip>
#include <numbers>
#include <sstream>

#include <Eigen/Eigenvalues>

#include "analysis/csi.h"
#include "analysis/disk_margins.h"
#include "app/case_criteria.h"
#include "app/closed_loop_plots.h"
#include "analysis/eigen_table.h"
#include "analysis/frequency_response.h"
#include "analysis/margins.h"
#include "analysis/modal_grid.h"
#include "app/plots.h"
#include "lib/errors.h"
#include "lib/format_number.h"
#include "lib/linear_model_ops.h"
#include "lib/model_io.h"
#include "lib/output_dir.h"
#include "lib/toml_reader.h"
#include "models/launch_vehicle_plant.h"

namespace lvlin {
namespace {


/// L = sign * G from G's curve.
BodeCurve Signed(BodeCurve g, double sign) {
  if (sign < 0) {
    for (auto& p : g.phase_deg) p += 180.0;
    for (auto& r : g.response) r = -r;
  }
  return g;
}

/// The report grid with `extra_hz` frequencies inside its range merged in,
/// so a curve drawn through the grid passes through its marks (crossings,
/// bending-mode peaks) instead of beside them.
std::vector<double> GridThrough(const std::vector<double>& grid_hz, const std::vector<double>& extra_hz) {
  std::vector<double> f = grid_hz;
  for (double e : extra_hz)
    if (e > grid_hz.front() && e < grid_hz.back()) f.push_back(e);
  std::sort(f.begin(), f.end());
  f.erase(std::unique(f.begin(), f.end()), f.end());
  return f;
}

/// L = sign * G(output 0, input 0) of a loop model for the Nichols chart:
/// on the report grid through `through_hz` (crossings, mode peaks), then
/// refined where the curve is undersampled (a lightly damped mode, or a
/// nearly cancelled pole-zero pair, turns the phase by 180 deg within
/// 2 zeta of its frequency): every interval whose phase turns by more than
/// 5 deg or whose gain changes by more than 1 dB is halved in log f, until
/// none is left or the curve has 6000 points. Only the new points are
/// evaluated.
BodeCurve NicholsLoopResponse(const LinearModel& model, double sign, const std::vector<double>& grid_hz,
                              const std::vector<double>& through_hz, const FrequencyResponseOptions& options) {
  const FrequencyResponseEvaluator ev(model, options);
  auto g = [&](double f_hz) { return ev.Evaluate({.input = 0, .output = 0}, 2.0 * std::numbers::pi * f_hz); };
  std::vector<double> f = GridThrough(grid_hz, through_hz);
  std::vector<std::complex<double>> r(f.size());
  for (std::size_t i = 0; i < f.size(); ++i) r[i] = g(f[i]);
  constexpr std::size_t kMaxPoints = 6000;
  constexpr double kMaxPhaseStepRad = 5.0 * std::numbers::pi / 180.0, kMaxGainStepDb = 1.0;
  for (;;) {
    std::vector<double> f2;
    std::vector<std::complex<double>> r2;
    f2.reserve(2 * f.size());
    r2.reserve(2 * f.size());
    for (std::size_t i = 0; i + 1 < f.size(); ++i) {
      f2.push_back(f[i]);
      r2.push_back(r[i]);
      const bool coarse = r[i] != 0.0 && r[i + 1] != 0.0 &&
                          (std::abs(std::arg(r[i + 1] / r[i])) > kMaxPhaseStepRad ||
                           std::abs(20.0 * std::log10(std::abs(r[i + 1] / r[i]))) > kMaxGainStepDb);
      if (coarse && f2.size() + (f.size() - i) < kMaxPoints) {
        f2.push_back(std::sqrt(f[i] * f[i + 1]));
        r2.push_back(g(f2.back()));
      }
    }
    f2.push_back(f.back());
    r2.push_back(r.back());
    const bool done = f2.size() == f.size();
    f = std::move(f2);
    r = std::move(r2);
    if (done || f.size() >= kMaxPoints) break;
  }
  BodeCurve c;
  c.input = model.input_names.at(0);
  c.output = model.output_names.at(0);
  c.freq_hz = f;
  c.response = r;
  for (const auto& z : r) c.mag_db.push_back(20.0 * std::log10(std::abs(z)));
  c.phase_deg = UnwrappedPhaseDeg(r);
  return Signed(std::move(c), sign);
}

/// The case's log grid merged with points around every lightly damped mode
/// of `model` (analysis/modal_grid.h), so the reported and plotted responses
/// resolve each peak to within 0.1 dB.
/// `eigen`, when given, is the model's decomposition (no second call).
std::vector<double> ResponseGridHz(const AnalysisRequest& a, const LinearModel& model,
                                   const EigenDecomposition* eigen = nullptr) {
  std::vector<std::complex<double>> eigenvalues;
  if (model.num_states() > 0) {
    const Eigen::VectorXcd l = eigen ? eigen->values : ComputeEigenvalues(model.A);
    eigenvalues.assign(l.data(), l.data() + l.size());
  }
  return ModalResponseGridHz({a.freq_min_hz, a.freq_max_hz, a.freq_points}, eigenvalues);
}

std::vector<double> CrossingFrequenciesHz(const LoopMargins& m) {
  std::vector<double> f;
  for (const GainCrossover& g : m.gain_crossovers) f.push_back(g.freq_hz);
  for (const PhaseCrossover& p : m.phase_crossovers) f.push_back(p.freq_hz);
  return f;
}

}  // namespace

SimulationResult ReferenceBySimulation(const LaunchVehiclePlant& plant, double flight_time,
                                       const RunCaseOptions& options) {
  const VehicleCase& vehicle = plant.vehicle();
  const double t0 = vehicle.initial.time;
  if (!(flight_time > t0)) {
    throw InputError({vehicle.source_file, std::nullopt, "analysis.flight_time_s"},
                     "with reference = \"simulation\" it must exceed initial.time_s (" +
                         FormatNumber(t0) + " s), got " + FormatNumber(flight_time) + " s");
  }
  SimulationOptions so;
  so.method = SimulationOptions::Method::kRk4;
  so.t0 = t0;
  so.t1 = flight_time;
  so.step = options.simulation_step;
  so.log_interval = std::max(flight_time - t0, so.step);
  so.log_signals = {"body.pitch", "body.yaw", "aero.alpha", "aero.beta"};
  return Simulate(plant, plant.InitialState(), so);
}

TrimProblem LauncherTrimProblem(const LaunchVehiclePlant& plant) {
  // Free: every state from the body rates on (rates, nozzle, motors,
  // controllers, and whatever the plant adds after them) plus the piston
  // command offsets. Trimmed: the rate of every state from the attitude on,
  // except the roll acceleration: a single gimballed nozzle has no roll
  // authority, so like the translational acceleration it is reported and
  // left as the affine offset (the roll torque of a deflected nozzle is of
  // second order in the deflection).
  //
  // With several nozzles every piston command is free (2K offsets: each
  // nozzle trimmed against its own loads, e.g. the lateral component of the
  // central gravity field on an off-axis booster nozzle, which the three
  // channel commands alone cannot balance), more free variables than
  // moments: Levenberg-Marquardt then takes the least-squares step of the
  // equilibrated system. Every nozzle's angles, rates and motor states are
  // free and their rates trimmed; when off-axis nozzles give roll authority
  // the roll acceleration is trimmed too.
  TrimProblem tp;
  const auto& specs = plant.tangent_specs();
  const bool several = !plant.vehicle().nozzles.empty();
  const bool trim_roll = several && plant.has_roll_authority();
  const int roll_acceleration = plant.body_rate().dx;
  //
  // Clamped nozzles have neither a free angle nor a free rate: their states
  // are held (the plant reads no rate), so they are neither free nor
  // trimmed. Nothing then steers the thrust, so no free variable balances
  // the moments on the LV: the body's angular acceleration is left, like the
  // translational one, as the affine offset of the linear model (the body
  // rates stay free and the attitude rates trimmed, which holds them at 0).
  const bool clamped = plant.nozzles_clamped();
  std::vector<bool> held(static_cast<std::size_t>(plant.num_tangent()), false);
  if (clamped)
    for (int k = 0; k < plant.num_nozzles(); ++k)
      for (const StateBlock& b : {plant.nozzle_angle(k), plant.nozzle_rate(k)})
        for (int j = 0; j < b.dx_size; ++j) held[static_cast<std::size_t>(b.dx + j)] = true;
  const StateBlock rate = plant.body_rate();
  for (int i = plant.attitude().dx; i < plant.num_tangent(); ++i) {
    if (held[static_cast<std::size_t>(i)]) continue;
    if (i >= rate.dx) tp.free_states.push_back(specs[i].name);
    const bool angular_acceleration = i >= rate.dx && i < rate.dx + rate.dx_size;
    if (clamped ? !angular_acceleration : (i != roll_acceleration || trim_roll)) tp.residuals.push_back(specs[i].name);
  }
  for (int k = 0; k < plant.num_nozzles(); ++k)
    for (const char* p : {"piston1.cmd", "piston2.cmd"}) tp.free_signals.push_back(plant.nozzle_prefix(k) + p);
  tp.where = {plant.vehicle().source_file, std::nullopt, "trim"};
  return tp;
}

// Name prefixes of the vehicle's nozzles: "" for the single nozzle,
// "<name>." for each of several (models/launch_vehicle_plant.h).
std::vector<std::string> NozzlePrefixes(const VehicleCase& vehicle) {
  if (vehicle.nozzles.empty()) return {""};
  std::vector<std::string> p;
  for (const NozzleAssemblyParams& n : vehicle.nozzles) p.push_back(n.name + ".");
  return p;
}

LinearizationRequest MainRequest(const VehicleCase& vehicle, const AnalysisRequest& a) {
  LinearizationRequest r;
  r.inputs = a.inputs;
  r.outputs = a.outputs;
  r.openings = a.openings;
  const std::vector<std::string> pre = NozzlePrefixes(vehicle);
  if (r.inputs.empty()) {
    for (const std::string& p : pre) r.inputs.insert(r.inputs.end(), {p + "piston1.cmd", p + "piston2.cmd"});
    r.inputs.insert(r.inputs.end(), {"wind.disturbance.y", "wind.disturbance.z", "wind.gust.amplitude"});
  }
  if (r.outputs.empty()) {
    for (const std::string& p : pre)
      r.outputs.insert(r.outputs.end(),
                       {p + "nozzle.pitch", p + "nozzle.yaw", p + "piston1.pos", p + "piston2.pos",
                        p + "piston1.force", p + "piston2.force", p + "nozzle.hinge_force.x",
                        p + "nozzle.hinge_force.y", p + "nozzle.hinge_force.z", p + "nozzle.hinge_torque.x",
                        p + "nozzle.hinge_torque.y", p + "nozzle.hinge_torque.z"});
    r.outputs.insert(r.outputs.end(),
                     {"body.pitch", "body.yaw", "body.rate.q", "body.rate.r", "imu.att.pitch", "imu.att.yaw",
                      "imu.rate.q", "imu.rate.r", "aero.alpha", "aero.beta", "gnc.pitch_cmd", "gnc.yaw_cmd",
                      "gnc.piston_cmd"});
  }
  r.where = {vehicle.source_file, std::nullopt, "analysis"};
  return r;
}

std::vector<LoopSpec> LoopSpecs(const VehicleCase& vehicle, const AnalysisRequest& analysis) {
  if (!analysis.loops.empty()) return analysis.loops;
  std::vector<LoopSpec> l;
  l.push_back({"gnc.pitch", "gnc.pitch_cmd", "gnc.pitch_cmd", {"gnc.pitch_cmd"}, -1.0});
  l.push_back({"gnc.yaw", "gnc.yaw_cmd", "gnc.yaw_cmd", {"gnc.yaw_cmd"}, -1.0});
  if (!vehicle.nozzles.empty()) l.push_back({"gnc.roll", "gnc.roll_cmd", "gnc.roll_cmd", {"gnc.roll_cmd"}, -1.0});
  for (const std::string& p : NozzlePrefixes(vehicle)) {
    l.push_back({p + "piston1.tvc", p + "piston1.motor_cmd", p + "piston1.motor_cmd", {p + "piston1.motor_cmd"}, -1.0});
    l.push_back({p + "piston2.tvc", p + "piston2.motor_cmd", p + "piston2.motor_cmd", {p + "piston2.motor_cmd"}, -1.0});
  }
  return l;
}

std::vector<LoopSet> LoopSets(const std::vector<LoopSpec>& loops) {
  std::vector<LoopSet> sets{{"gnc", {}}, {"actuators", {}}};
  for (const LoopSpec& l : loops) {
    const bool single_opening = l.input == l.output && l.openings.size() == 1 && l.openings.front() == l.input;
    if (single_opening) sets[l.name.rfind("gnc.", 0) == 0 ? 0 : 1].loops.push_back(l);
  }
  std::vector<LoopSet> out;
  for (LoopSet& s : sets) {
    if (s.loops.size() < 2) continue;
    const double sign = s.loops.front().sign;
    if (std::all_of(s.loops.begin(), s.loops.end(), [&](const LoopSpec& l) { return l.sign == sign; }))
      out.push_back(std::move(s));
  }
  return out;
}

ReferencePoint ReferenceState(const LaunchVehiclePlant& plant, const AnalysisRequest& a,
                              const RunCaseOptions& options) {
  ReferencePoint ref;
  ref.flight_time_s = a.flight_time;
  ref.kind = ToString(a.reference);
  if (a.reference == ReferenceKind::kSimulation) {
    ref.flight = ReferenceBySimulation(plant, a.flight_time, options);
    ref.state = ref.flight.final_state;
  } else {
    ref.state = plant.InitialState();
  }
  return ref;
}

namespace {

// Step 2: the trim, every loop closed, from the reference state. A trim
// that does not converge is the case's error, reported at its trim problem
// (the point is not one the analysis can stand on).
void TrimStep(const LaunchVehiclePlant& plant, const ReferencePoint& ref, const RunCaseOptions& options,
              RunCaseResult& out) {
  const TrimProblem problem = LauncherTrimProblem(plant);
  out.trim = Trim(plant, ref.flight_time_s, ref.state, problem, options.trim);
  out.model_evaluations += out.trim.evaluations;
  if (!out.trim.converged()) throw InputError(problem.where, out.trim.diagnosis);
}

LinearizeOptions CaseLinearizeOptions(const VehicleCase& vehicle, const RunCaseOptions& options) {
  LinearizeOptions lo = options.linearize;
  lo.source = vehicle.source_file;
  lo.threads = options.threads;
  return lo;
}

// Step 3: the main model and one SISO model per loop at the trim point.
void LinearizeStep(const LaunchVehiclePlant& plant, const AnalysisRequest& a, const RunCaseOptions& options,
                   RunCaseResult& out) {
  const VehicleCase& vehicle = plant.vehicle();
  const LinearizeOptions lo = CaseLinearizeOptions(vehicle, options);
  out.main_request = MainRequest(vehicle, a);
  out.main = FirstOrderTaylorApproximation(plant, out.trim.point, out.main_request, lo);
  out.model_evaluations += out.main.evaluations;
  for (const LoopSpec& spec : LoopSpecs(vehicle, a)) {
    LinearizedLoop loop;
    loop.spec = spec;
    loop.request.inputs = {spec.input};
    loop.request.outputs = {spec.output};
    loop.request.openings = spec.openings;
    loop.request.where = {vehicle.source_file, std::nullopt, "analysis.loop"};
    loop.taylor = FirstOrderTaylorApproximation(plant, out.trim.point, loop.request, lo);
    out.model_evaluations += loop.taylor.evaluations;
    out.loops.push_back(std::move(loop));
  }
  for (const LoopSet& set : options.simultaneous_disk_margins ? LoopSets(LoopSpecs(vehicle, a)) : std::vector<LoopSet>{}) {
    LinearizedLoopSet ls;
    ls.set = set;
    for (const LoopSpec& l : set.loops) {
      ls.request.inputs.push_back(l.input);
      ls.request.outputs.push_back(l.output);
      ls.request.openings.push_back(l.input);
    }
    ls.request.where = {vehicle.source_file, std::nullopt, "analysis.loop"};
    ls.taylor = FirstOrderTaylorApproximation(plant, out.trim.point, ls.request, lo);
    out.model_evaluations += ls.taylor.evaluations;
    out.loop_sets.push_back(std::move(ls));
  }
}

// The case's frequency-response method; an explicit method a model cannot
// use is reported at the case key.
FrequencyResponseOptions CaseResponseOptions(const VehicleCase& vehicle, const AnalysisRequest& a,
                                             const RunCaseResult& out) {
  FrequencyResponseOptions response_options;
  response_options.method = a.frequency_response_method;
  if (response_options.method == FrequencyResponseMethod::kAuto) return response_options;
  auto check = [&](const LinearModel& m, const std::string& name) {
    try {
      const FrequencyResponseEvaluator probe(m, response_options);
    } catch (const InputError& e) {
      throw InputError({vehicle.source_file, std::nullopt, "analysis.frequency_response_method"},
                       e.problem() + " (model " + name + ")");
    }
  };
  check(out.main.model, "main");
  for (const LinearizedLoop& loop : out.loops) check(loop.taylor.model, loop.spec.name);
  return response_options;
}

// One margin search for every loop and for the CSI check: the case's
// frequency range and slow-pole limit.
MarginOptions CaseMarginOptions(const AnalysisRequest& a, const FrequencyResponseOptions& response_options) {
  MarginOptions margin_options;
  margin_options.min_freq_rad_s = 2.0 * std::numbers::pi * a.freq_min_hz;
  margin_options.max_freq_rad_s = 2.0 * std::numbers::pi * a.freq_max_hz;
  margin_options.slow_pole_limit_rad_s = 2.0 * std::numbers::pi * a.slow_pole_limit_hz;
  margin_options.frequency_response_method = response_options.method;
  return margin_options;
}

DiskMarginOptions CaseDiskMarginOptions(const AnalysisRequest& a, const MarginOptions& margin_options) {
  DiskMarginOptions o;
  o.skew = a.disk_margin_skew;
  o.search = margin_options;
  return o;
}

// Step 4: eigen table and Bode pairs of the main model, margins of every loop.
void AnalyzeStep(const VehicleCase& vehicle, const AnalysisRequest& a, const FrequencyResponseOptions& response_options,
                 const MarginOptions& margin_options, const RunCaseOptions& options, RunCaseResult& out) {
  const DiskMarginOptions disk_options = CaseDiskMarginOptions(a, margin_options);
  AnalysisReport& rep = out.report;
  rep.title = "lvlin run: " + (vehicle.name.empty() ? vehicle.source_file : vehicle.name) + " at t = " +
              FormatNumber(out.trim.point.t) + " s";
  rep.model_file = "model_main";
  rep.model = out.main.model;
  rep.grid = {a.freq_min_hz, a.freq_max_hz, a.freq_points};
  rep.eigen = ComputeEigenTable(rep.model);
  std::vector<std::complex<double>> eigenvalues;
  for (const EigenEntry& e : rep.eigen) eigenvalues.push_back(e.value);
  const std::vector<double> f_hz = ModalResponseGridHz(rep.grid, eigenvalues);
  std::vector<BodePair> pairs = a.bode;
  if (pairs.empty()) {
    const std::string p = NozzlePrefixes(vehicle).front();
    pairs = {{p + "piston1.cmd", p + "nozzle.yaw"}, {p + "piston1.cmd", p + "piston2.force"}};
  }
  std::vector<IoPair> io;
  for (const BodePair& p : pairs)
    io.push_back({ResolveSignalIndex(rep.model.input_names, p.input, "input", vehicle.source_file),
                  ResolveSignalIndex(rep.model.output_names, p.output, "output", vehicle.source_file)});
  if (!io.empty() && options.report_curves) rep.bode = ComputeBodes(rep.model, io, f_hz, response_options);
  for (LinearizedLoop& loop : out.loops) {
    // One eigendecomposition per loop model where its vectors are used: the
    // CSI check's eigen table (GNC loops) and the modal scan (large models).
    const bool gnc = loop.spec.name.rfind("gnc.", 0) == 0;
    const int n = loop.taylor.model.num_states();
    if (gnc || (margin_options.modal_scan_min_states > 0 && n >= margin_options.modal_scan_min_states)) {
      loop.eigen = std::make_shared<const EigenDecomposition>(ComputeEigenDecomposition(loop.taylor.model.A));
    }
    MarginOptions loop_options = margin_options;
    loop_options.open_loop_eigen = loop.eigen;
    LoopAnalysis la;
    la.sign = loop.spec.sign;
    la.model_name = "model_" + FileSafe(loop.spec.name);
    la.margins = ComputeLoopMargins(loop.taylor.model, 0, 0, la.sign, loop_options);
    if (options.disk_margins) {
      DiskMarginOptions loop_disk = disk_options;
      loop_disk.search.open_loop_eigen = loop.eigen;
      la.disk = ComputeLoopDiskMargin(loop.taylor.model, 0, 0, la.sign, loop_disk);
    }
    // A GNC loop's curve is drawn by the CSI step, through its modes' peaks.
    if (options.report_curves && !gnc)
      la.loop_response = NicholsLoopResponse(loop.taylor.model, la.sign,
                                             ResponseGridHz(a, loop.taylor.model, loop.eigen.get()),
                                             CrossingFrequenciesHz(la.margins), response_options);
    rep.loops.push_back(std::move(la));
  }
  for (LinearizedLoopSet& ls : out.loop_sets) {
    std::vector<int> idx(ls.set.loops.size());
    for (std::size_t i = 0; i < idx.size(); ++i) idx[i] = static_cast<int>(i);
    ls.disk = ComputeMultiLoopDiskMargin(ls.taylor.model, idx, idx, ls.set.loops.front().sign, disk_options);
  }
  if (!out.loop_sets.empty()) {
    std::vector<DiskMarginSet> sets;
    for (const LinearizedLoopSet& ls : out.loop_sets) {
      DiskMarginSet set{ls.set.name, {}, ls.request.ToString(), ls.disk};
      for (const LoopSpec& l : ls.set.loops) set.loops.push_back(l.name);
      sets.push_back(std::move(set));
    }
    rep.sections.push_back(DiskMarginSetsSection(sets, a.disk_margin_skew, "analysis.disk_margin_skew",
                                                 "all the set's loops opened at once"));
  }
}

// Step 5: CSI check of the GNC loops.
void CsiStep(const AnalysisRequest& a, const FrequencyResponseOptions& response_options,
             const MarginOptions& margin_options, const RunCaseOptions& options, RunCaseResult& out) {
  AnalysisReport& rep = out.report;
  // CSI check of the GNC loops: bending modes of the loop's plane (the
  // eigenvalues whose dominant state is mode.<plane>N...) gain- or
  // phase-stabilised, rigid and aerodynamic margins, against [criteria].
  {
    const CsiCriteria& criteria = options.criteria;
    CsiOptions co;
    co.margins = margin_options;
    nlohmann::json csi_json = nlohmann::json::array();
    std::string csi_md;
    for (std::size_t loop_index = 0; loop_index < out.loops.size(); ++loop_index) {
      const LinearizedLoop& loop = out.loops[loop_index];
      if (loop.spec.name.rfind("gnc.", 0) != 0) continue;
      const std::string plane = loop.spec.name.substr(4);
      std::vector<CsiMode> modes;
      co.margins.open_loop_eigen = loop.eigen;
      const std::vector<EigenEntry> table =
          loop.eigen ? ComputeEigenTable(loop.taylor.model, *loop.eigen) : ComputeEigenTable(loop.taylor.model);
      for (const EigenEntry& e : table) {
        if (!(e.value.imag() > 0) || e.dominant.empty()) continue;
        const std::string& state = e.dominant.front();
        if (state.rfind("mode." + plane, 0) != 0) continue;
        const CsiMode mode{state.substr(0, state.find(".eta")), e.freq_hz, std::max(0.0, e.damping)};
        // A mode's shape also dominates coupled (nozzle, actuator) roots;
        // the bending root is the least damped of them.
        auto same = std::find_if(modes.begin(), modes.end(),
                                 [&](const CsiMode& m) { return m.name == mode.name; });
        if (same == modes.end()) {
          modes.push_back(mode);
        } else if (mode.damping_ratio < same->damping_ratio) {
          *same = mode;
        }
      }
      std::sort(modes.begin(), modes.end(),
                [](const CsiMode& x, const CsiMode& y) { return x.freq_hz < y.freq_hz; });
      // The loop step has the loop's margins with the same options: reused.
      const CsiReport csi =
          loop_index < rep.loops.size()
              ? AnalyzeCsi(loop.taylor.model, 0, 0, loop.spec.sign, modes, criteria, co, rep.loops[loop_index].margins)
              : AnalyzeCsi(loop.taylor.model, 0, 0, loop.spec.sign, modes, criteria, co);
      nlohmann::json j = CsiJson(csi);
      j["loop"] = loop.spec.name;
      csi_json.push_back(j);
      csi_md += "### " + loop.spec.name + "\n\n" + CsiMarkdown(csi) + "\n";
      // The Nichols chart of this loop shows the criteria's exclusion zones
      // and each bending mode's peak.
      if (loop_index < rep.loops.size()) {
        LoopAnalysis& la = rep.loops[loop_index];
        for (const NicholsExclusionZone& z : CsiExclusionZones(criteria))
          la.nichols_zones.push_back(
              {z.label, z.phase_min_deg, z.phase_max_deg, z.gain_min_db, z.gain_max_db});
        for (const CsiModeResult& m : csi.modes)
          la.nichols_marks.push_back({m.name.substr(m.name.find('.') + 1) + " " +
                                          std::string(m.pass ? "" : "FAIL ") +
                                          FormatNumber(std::round(m.mode_freq_hz * 100) / 100) + " Hz",
                                      m.peak_freq_hz, m.peak_phase_deg, m.peak_gain_db});
        // Draw the curve through the peaks as well as the crossings.
        std::vector<double> through = CrossingFrequenciesHz(la.margins);
        for (const NicholsMark& m : la.nichols_marks) through.push_back(m.freq_hz);
        if (options.report_curves)
          la.loop_response = NicholsLoopResponse(loop.taylor.model, loop.spec.sign,
                                ResponseGridHz(a, loop.taylor.model, loop.eigen.get()), through, response_options);
      }
      out.csi.push_back(csi);
    }
    if (!csi_json.empty()) {
      ReportSection s;
      s.name = "csi";
      s.title = "Control-structure interaction";
      s.json = csi_json;
      s.markdown = csi_md;
      rep.sections.push_back(std::move(s));
    }
  }

}

// Step 6: the closed-loop time responses (GNC and TVC closed), linear
// against the nonlinear small step.
void ClosedLoopStep(const LaunchVehiclePlant& plant, const AnalysisRequest& a, const RunCaseOptions& options,
                    RunCaseResult& out) {
  if (!options.closed_loop_responses) return;
  const LinearizationRequest request = ClosedLoopRequest(plant, a, out.trim.point);
  if (request.inputs.empty()) return;
  out.closed_loop = ComputeClosedLoopResponses(plant, out.trim.point, request, options.closed_loop,
                                               CaseLinearizeOptions(plant.vehicle(), options));
  out.model_evaluations += out.closed_loop.evaluations;
  ReportSection s;
  s.name = "closed_loop";
  s.title = "Closed-loop responses";
  s.json = ClosedLoopJson(out.closed_loop);
  s.markdown = ClosedLoopMarkdown(out.closed_loop);
  out.report.sections.push_back(std::move(s));
}

// Step 7: the report sections of the trim point, residuals and models.
void TrimAndLinearizationSections(const VehicleCase& vehicle, const AnalysisRequest& a, const ReferencePoint& ref,
                                  const RunCaseOptions& options, RunCaseResult& out) {
  AnalysisReport& rep = out.report;
  const double t = ref.flight_time_s;
  const LinearizeOptions lo = CaseLinearizeOptions(vehicle, options);
  // Trim point and residuals.
  const TrimResult& tr = out.trim;
  {
    ReportSection s;
    s.name = "trim";
    s.title = "Trim point";
    nlohmann::json vars = nlohmann::json::array();
    for (const TrimVariable& v : tr.variables) {
      vars.push_back({{"name", v.name}, {"unit", v.unit}, {"initial", v.initial}, {"final", v.final},
                      {"is_signal", v.is_signal}});
    }
    s.json = {{"flight_time_s", t},
              {"reference", ref.kind},
              {"reference_simulation_steps", out.reference.steps},
              {"reference_simulation_evaluations", out.reference.evaluations},
              {"method", "Levenberg-Marquardt"},
              {"iterations", tr.iterations},
              {"model_evaluations", tr.evaluations},
              {"tolerance_scaled", options.trim.tolerance},
              {"trimmed_residual_norm", tr.trimmed_residual_norm},
              {"untrimmed_residual_norm", tr.untrimmed_residual_norm},
              {"free_variables", vars}};
    rep.sections.push_back(std::move(s));
  }
  {
    ReportSection s;
    s.name = "residuals";
    s.title = "Residuals at the trim point (d(dx)/dt)";
    nlohmann::json res = nlohmann::json::array();
    std::string md =
        "Every component of the tangent-space state derivative at the trim point. Untrimmed "
        "components (position, velocity: the vehicle accelerates at a frozen flight time) are "
        "the affine offset f0 that the linear model drops.\n\n"
        "| state | rate | unit | scaled (1/s) | trimmed |\n|---|---|---|---|---|\n";
    // A rate at the round-off level of the largest (scaled) one prints as 0.
    double largest_scaled = 0;
    for (const TrimResidual& r : tr.residuals) largest_scaled = std::max(largest_scaled, std::abs(r.scaled));
    for (const TrimResidual& r : tr.residuals) {
      res.push_back({{"name", r.name}, {"unit", r.unit}, {"value", r.value}, {"scaled", r.scaled},
                     {"trimmed", r.trimmed}});
      const bool roundoff = std::abs(r.scaled) <= kRoundoff * largest_scaled;
      md += "| " + r.name + " | " + (roundoff ? "0" : FormatNumber(r.value, 4)) + " | " + r.unit + " | " +
            FormatNumber(r.scaled, 4, largest_scaled) + " | " + (r.trimmed ? "yes" : "no") + " |\n";
    }
    s.json = res;
    s.markdown = md;
    rep.sections.push_back(std::move(s));
  }
  {
    // The trim section's Markdown.
    const std::string from =
        ref.kind == "simulation"
            ? "the nominal flight from " + FormatNumber(vehicle.initial.time) + " s (GNC closed, RK4 " +
                  FormatNumber(options.simulation_step) + " s, " + std::to_string(out.reference.steps) +
                  " steps), attitude and velocity as flown"
            : std::string("the case's initial state, attitude as given");
    std::string md = "Flight time " + FormatNumber(t) + " s, reference: " + from +
                     "; the piston-command offsets are the trim command. " +
                     "Levenberg-Marquardt: " + std::to_string(tr.iterations) + " iterations, " +
                     std::to_string(tr.evaluations) + " model evaluations; trimmed residual norm " +
                     FormatNumber(tr.trimmed_residual_norm, 2) + " 1/s (each rate over its state's scale), "
                     "untrimmed " + FormatNumber(tr.untrimmed_residual_norm, 4) + " 1/s.\n\n"
                     "| free variable | unit | initial | trimmed |\n|---|---|---|---|\n";
    for (const TrimVariable& v : tr.variables)
      md += "| " + v.name + " | " + v.unit + " | " + FormatNumber(v.initial, 6) + " | " + FormatNumber(v.final, 6) +
            " |\n";
    for (ReportSection& sec : rep.sections)
      if (sec.name == "trim") sec.markdown = md;
  }
  {
    ReportSection s;
    s.name = "linearization";
    s.title = "Linearisations";
    nlohmann::json models = nlohmann::json::array();
    std::string md = "Central differences in the tangent space (quaternion attitude perturbed on "
                     "the manifold), relative step " + FormatNumber(lo.jacobian.relative_step) +
                     " of each variable's scale. Total model evaluations (trim + linearisations): " +
                     std::to_string(out.model_evaluations) + ".\n\n"
                     "| model | request | n | m | p | evaluations |\n|---|---|---|---|---|---|\n";
    auto add = [&](const std::string& name, const LinearizationRequest& r, const TaylorApproximation& ta) {
      models.push_back({{"name", name}, {"folder", "model_" + FileSafe(name)},
                        {"request", r.ToString()}, {"n", ta.model.num_states()},
                        {"m", ta.model.num_inputs()}, {"p", ta.model.num_outputs()},
                        {"model_evaluations", ta.evaluations}});
      md += "| model_" + FileSafe(name) + " | " + r.ToString() + " | " +
            std::to_string(ta.model.num_states()) + " | " + std::to_string(ta.model.num_inputs()) +
            " | " + std::to_string(ta.model.num_outputs()) + " | " + std::to_string(ta.evaluations) + " |\n";
    };
    add("main", out.main_request, out.main);
    for (const LinearizedLoop& l : out.loops) add(l.spec.name, l.request, l.taylor);
    s.json = {{"method", "central differences, tangent space"},
              {"relative_step", lo.jacobian.relative_step},
              {"model_evaluations_total", out.model_evaluations},
              {"models", models}};
    s.markdown = md;
    rep.sections.push_back(std::move(s));
  }
  rep.notes.push_back("Crossings are searched over the case's band, " + FormatNumber(a.freq_min_hz) + " to " +
                      FormatNumber(a.freq_max_hz) + " Hz (analysis.freq_min_hz, freq_max_hz); the static "
                      "crossover at 0 Hz is L(0) of the frozen-time model, which includes the "
                      "slow translational (drift, gravity) dynamics.");
  rep.notes.push_back("GNC and actuator loops: L = sign * G(output <- input) of each loop's own "
                      "model (model_<loop>), sign -1 because the plant closes an opened loop "
                      "with u = +y.");
}


}  // namespace

RunCaseResult RunCaseFrom(const LaunchVehiclePlant& plant, const AnalysisRequest& analysis, const ReferencePoint& ref,
                          const RunCaseOptions& options) {
  const VehicleCase& vehicle = plant.vehicle();
  RunCaseResult out;
  out.case_file = vehicle.source_file;
  out.reference = ref.flight;
  out.model_evaluations += ref.flight.evaluations;
  TrimStep(plant, ref, options, out);
  LinearizeStep(plant, analysis, options, out);
  FrequencyResponseOptions response_options = CaseResponseOptions(vehicle, analysis, out);
  response_options.threads = options.threads;
  MarginOptions margin_options = CaseMarginOptions(analysis, response_options);
  margin_options.threads = options.threads;
  AnalyzeStep(vehicle, analysis, response_options, margin_options, options, out);
  CsiStep(analysis, response_options, margin_options, options, out);
  ClosedLoopStep(plant, analysis, options, out);
  TrimAndLinearizationSections(vehicle, analysis, ref, options, out);
  return out;
}

RunCaseResult RunCase(const VehicleCase& vehicle, const AnalysisRequest& analysis, const RunCaseOptions& options) {
  const LaunchVehiclePlant plant(vehicle);
  return RunCaseFrom(plant, analysis, ReferenceState(plant, analysis, options), options);
}

std::vector<std::string> WriteRunOutput(RunCaseResult& result, const std::filesystem::path& dir,
                                        const RunCaseOptions& options) {
  AtomicOutputDir out(dir, {result.case_file});
  ExportLinearModel(result.main.model, out.staging() / "model_main");
  for (const LinearizedLoop& l : result.loops)
    ExportLinearModel(l.taylor.model, out.staging() / ("model_" + FileSafe(l.spec.name)));
  AnalysisReport& rep = result.report;
  if (options.plots) {
    PlotResult plots = PlotReport(rep, out.staging());
    if (plots.files.size() || plots.warnings.empty()) plots.Append(PlotClosedLoopResponses(result.closed_loop, out.staging()));
    for (const auto& f : plots.files) rep.plots.push_back(f.filename().string());
    rep.warnings.insert(rep.warnings.end(), plots.warnings.begin(), plots.warnings.end());
  }
  WriteReportJson(rep, out.staging() / "report.json");
  WriteReportMarkdown(rep, out.staging() / "report.md");
  out.Commit();
  return rep.warnings;
}

}  // namespace lvlin
