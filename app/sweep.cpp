#include "app/sweep.h"

#include <chrono>
#include <cmath>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>

#include "app/campaign_plots.h"
#include "app/parallel_for.h"
#include "app/progress.h"
#include "lib/atomic_file.h"
#include "lib/format_number.h"
#include "lib/model_io.h"
#include "lib/option_check.h"
#include "lib/output_dir.h"
#include "models/launch_vehicle_plant.h"

namespace lvlin {
namespace {

double SecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// Step 2 for one point: RunCaseFrom, the verdicts, or the failure.
SweepPoint AnalysePoint(const LaunchVehiclePlant& plant, const AnalysisRequest& analysis, const ReferencePoint& ref,
                        const SweepOptions& options) {
  SweepPoint p;
  p.flight_time_s = ref.flight_time_s;
  try {
    RunCaseOptions run = options.run;
    run.simultaneous_disk_margins = false;  // the tables hold the loops' own verdicts
    run.report_curves = false;  // nor any curve
    RunCaseResult r = RunCaseFrom(plant, analysis, ref, run);
    p.verdicts = LoopVerdicts(r);
    if (options.save_models) p.result = std::move(r);
  } catch (const std::exception& e) {
    p.status = e.what();
  }
  return p;
}

std::string ModesSummary(const LoopVerdict& v) {
  std::string s;
  for (const ModeVerdict& m : v.modes)
    s += (s.empty() ? "" : "; ") + m.mode + " " + FormatNumber(std::round(m.freq_hz * 100) / 100) + " Hz " +
         m.classification;
  return s;
}

}  // namespace

std::vector<ReferencePoint> NominalFlight(const LaunchVehiclePlant& plant, const std::vector<double>& times,
                                          const RunCaseOptions& options, long* evaluations) {
  std::vector<ReferencePoint> out;
  double t = plant.vehicle().initial.time;
  Eigen::VectorXd x = plant.InitialState();
  long evals = 0;
  for (double target : times) {
    if (target > t) {
      SimulationOptions so;
      so.method = SimulationOptions::Method::kRk4;
      so.t0 = t;
      so.t1 = target;
      so.step = options.simulation_step;
      so.log_interval = target - t;
      so.log_signals = {"body.pitch"};
      const SimulationResult seg = Simulate(plant, x, so);
      x = seg.final_state;
      evals += seg.evaluations;
      t = target;
    }
    ReferencePoint ref;
    ref.flight_time_s = target;
    ref.state = x;
    ref.kind = target > plant.vehicle().initial.time ? "simulation" : "case";
    out.push_back(std::move(ref));
  }
  if (evaluations) *evaluations = evals;
  return out;
}

std::string SweepOptions::Validate() const { return OptionCheck().AtLeast("jobs", jobs, 0).message(); }

SweepResult RunSweep(const CaseFile& case_file, const SweepOptions& options) {
  if (const std::string problem = options.Validate(); !problem.empty())
    throw std::invalid_argument("RunSweep: " + problem);
  if (!case_file.sweep)
    throw InputError({case_file.path.string(), std::nullopt, "sweep"},
                     "the case has no [sweep] section (flight_times_s, or start_s, stop_s and count)");
  const LaunchVehiclePlant plant(case_file.vehicle);
  SweepResult out;
  auto start = std::chrono::steady_clock::now();
  const std::vector<ReferencePoint> refs =
      NominalFlight(plant, case_file.sweep->flight_times_s, options.run, &out.nominal_flight_evaluations);
  out.nominal_flight_seconds = SecondsSince(start);
  start = std::chrono::steady_clock::now();
  out.points.resize(refs.size());
  Progress progress("sweep flight times", refs.size());
  // --jobs N is N cores: N points at a time, each point's own sweeps and
  // scans serial, so --jobs 1 is one core.
  SweepOptions point_options = options;
  point_options.run.threads = 1;
  ParallelFor(refs.size(), options.jobs, [&](std::size_t i) {
    const LaunchVehiclePlant own(case_file.vehicle);  // each thread its own plant and workspace
    out.points[i] = AnalysePoint(own, case_file.analysis, refs[i], point_options);
    progress.Step();
  });
  out.points_seconds = SecondsSince(start);
  out.all_pass = true;
  for (const SweepPoint& p : out.points) out.all_pass = out.all_pass && p.status == "ok" && AllPass(p.verdicts);
  return out;
}

CampaignTable SweepTable(const SweepResult& sweep) {
  CampaignTable t;
  t.columns = {"flight_time_s",      "loop",          "status",           "closed_loop_stable",
               "phase_margin_deg",   "phase_margin_freq_hz", "delay_margin_s", "gain_margin_hf_db",
               "gain_margin_hf_freq_hz", "gain_margin_lf_db", "gain_margin_lf_freq_hz", "disk_alpha",
               "disk_gain_margin_low_db", "disk_gain_margin_high_db", "disk_phase_margin_deg", "disk_freq_hz",
               "violations", "bending_modes", "verdict"};
  for (const SweepPoint& p : sweep.points) {
    if (p.status != "ok") {
      std::vector<TableCell> row(t.columns.size());
      row[0] = p.flight_time_s;
      row[2] = p.status;
      row.back() = std::string("fail");
      t.AddRow(std::move(row));
      continue;
    }
    for (const LoopVerdict& v : p.verdicts)
      t.AddRow({p.flight_time_s, v.loop, std::string("ok"), std::string(v.closed_loop_stable ? "yes" : "no"),
                v.phase_margin_deg, v.phase_margin_freq_hz, v.delay_margin_s, v.gain_margin_hf_db,
                v.gain_margin_hf_freq_hz, v.gain_margin_lf_db, v.gain_margin_lf_freq_hz, v.disk_alpha,
                v.disk_gain_margin_low_db, v.disk_gain_margin_high_db, v.disk_phase_margin_deg, v.disk_freq_hz,
                static_cast<double>(v.violations), ModesSummary(v), std::string(v.pass ? "pass" : "fail")});
  }
  return t;
}

CampaignTable SweepModesTable(const SweepResult& sweep) {
  CampaignTable t;
  t.columns = {"flight_time_s", "loop", "mode", "freq_hz", "peak_freq_hz", "peak_gain_db", "peak_phase_deg",
               "phase_distance_deg", "classification", "verdict"};
  for (const SweepPoint& p : sweep.points)
    for (const LoopVerdict& v : p.verdicts)
      for (const ModeVerdict& m : v.modes)
        t.AddRow({p.flight_time_s, v.loop, m.mode, m.freq_hz, m.peak_freq_hz, m.peak_gain_db, m.peak_phase_deg, m.phase_distance_deg,
                  m.classification, std::string(m.pass ? "pass" : "fail")});
  return t;
}

namespace {

std::string SweepSummaryMarkdown(const SweepResult& sweep, const CaseFile& c) {
  std::ostringstream md;
  md << "# lvlin sweep: " << (c.vehicle.name.empty() ? c.path.string() : c.vehicle.name) << "\n\n";
  md << sweep.points.size() << " flight time" << (sweep.points.size() == 1 ? "" : "s")
     << ", reference states from one nominal flight from " << FormatNumber(c.vehicle.initial.time) << " s ("
     << sweep.nominal_flight_evaluations << " plant evaluations). Verdict: "
     << (sweep.all_pass ? "every loop passes at every time" : "FAIL") << ".\n\n";
  md << "| t (s) | loop | stable | PM (deg) | GM high (dB) | GM low (dB) | disk GM (dB) | disk PM (deg) | verdict "
        "|\n|---|---|---|---|---|---|---|---|---|\n";
  auto num = [](double v) { return std::isinf(v) ? std::string("none") : FormatNumber(std::round(v * 100) / 100); };
  for (const SweepPoint& p : sweep.points) {
    if (p.status != "ok") {
      md << "| " << FormatNumber(p.flight_time_s) << " | (all) | | | | | | | FAILED: " << p.status << " |\n";
      continue;
    }
    for (const LoopVerdict& v : p.verdicts)
      md << "| " << FormatNumber(p.flight_time_s) << " | " << v.loop << " | " << (v.closed_loop_stable ? "yes" : "no")
         << " | " << num(v.phase_margin_deg) << " | " << num(v.gain_margin_hf_db) << " | " << num(v.gain_margin_lf_db)
         << " | " << num(v.disk_gain_margin_low_db) << " / +" << num(v.disk_gain_margin_high_db) << " | "
         << num(v.disk_phase_margin_deg) << " | " << (v.pass ? "pass" : "**fail**") << " |\n";
  }
  md << "\nMargins are the binding ones (app/loop_verdict.h): for GNC loops the rigid-body checks of the CSI step, "
        "for the other loops every crossing; \"none\" means no crossing. Disk margins (skew as the case sets it) are "
        "of each loop alone, beside the verdict: gain reduction / increase it guarantees together with the phase "
        "margin; 0 when the closed loop is unstable.\n";
  return md.str();
}

}  // namespace

std::vector<std::string> WriteSweepOutput(const SweepResult& sweep, const CaseFile& case_file,
                                          const std::filesystem::path& dir, const SweepOptions& options) {
  if (const std::string problem = options.Validate(); !problem.empty())
    throw std::invalid_argument("WriteSweepOutput: " + problem);
  AtomicOutputDir out(dir, {case_file.path});
  const CampaignTable table = SweepTable(sweep);
  table.Write(out.staging(), "sweep");
  SweepModesTable(sweep).Write(out.staging(), "modes");
  WriteFileAtomically(out.staging() / "summary.md", SweepSummaryMarkdown(sweep, case_file));
  if (options.save_models) {
    for (const SweepPoint& p : sweep.points) {
      if (p.status != "ok") continue;
      const std::filesystem::path pd = out.staging() / "models" / ("t" + FormatNumber(p.flight_time_s));
      ExportLinearModel(p.result.main.model, pd / "model_main");
      for (const LinearizedLoop& l : p.result.loops) ExportLinearModel(l.taylor.model, pd / ("model_" + l.spec.name));
    }
  }
  std::vector<std::string> warnings;
  if (options.plots) {
    const PlotResult plots = PlotSweep(sweep, case_file, out.staging());
    warnings = plots.warnings;
  }
  out.Commit();
  return warnings;
}

}  // namespace lvlin
