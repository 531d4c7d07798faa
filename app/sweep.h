#pragma once
// The flight-time sweep (`lvlin sweep`): every loop's margins and CSI
// verdicts at every flight time of the case's [sweep] section.
//
//   1. Nominal flight (NominalFlight): ONE simulation of the nominal vehicle
//      from initial.time_s through every sweep time, GNC closed with its
//      programmes (RK4 at RunCaseOptions::simulation_step, as `lvlin run`'s
//      reference = "simulation"), recording the state at each time; a time
//      equal to initial.time_s takes the initial state.
//   2. Points, in parallel (--jobs): each time's reference state is trimmed,
//      linearised and analysed exactly as `lvlin run` does (RunCaseFrom),
//      with the mass, thrust, aerodynamic and modal data of that time.
//   3. Verdicts (app/loop_verdict.h) and the tables: sweep.csv/json, a row
//      per flight time and loop; modes.csv/json, a row per flight time,
//      GNC loop and bending mode.
// A point whose trim or analysis fails is a row with its status (the
// message), never the end of the sweep. The results do not depend on the
// number of jobs.

#include <filesystem>
#include <string>
#include <vector>

#include "app/campaign_table.h"
#include "app/case_file.h"
#include "app/loop_verdict.h"
#include "app/run_case.h"

namespace lvlin {

struct SweepOptions {
  RunCaseOptions run;
  int jobs = 0;       ///< cores: points at a time, one on each; 0: every core
  bool plots = true;  ///< margins and modes against flight time (gnuplot)
  bool save_models = false;  ///< also each point's model_main and loop models
  /// "" or the first bad field (lib/option_check.h): jobs >= 0. `run` is
  /// checked where it is used.
  std::string Validate() const;
};

struct SweepPoint {
  double flight_time_s = 0.0;
  std::string status = "ok";  ///< "ok" or the failure's message
  std::vector<LoopVerdict> verdicts;
  RunCaseResult result;  ///< kept only with save_models (else cleared)
};

struct SweepResult {
  std::vector<SweepPoint> points;
  long nominal_flight_evaluations = 0;
  double nominal_flight_seconds = 0.0, points_seconds = 0.0;
  bool all_pass = false;  ///< every point ok and every verdict a pass
};

/// The states of the nominal flight at `times` (strictly increasing, the
/// first >= initial.time_s), from one simulation; `evaluations` receives
/// the plant evaluations it used.
std::vector<ReferencePoint> NominalFlight(const LaunchVehiclePlant& plant, const std::vector<double>& times,
                                          const RunCaseOptions& options, long* evaluations = nullptr);

/// Steps 1 to 3. Throws std::invalid_argument "RunSweep: <Validate()>" for
/// bad options, InputError when the case has no [sweep] section.
SweepResult RunSweep(const CaseFile& case_file, const SweepOptions& options);

/// The sweep's tables (sweep, modes).
CampaignTable SweepTable(const SweepResult& sweep);
CampaignTable SweepModesTable(const SweepResult& sweep);

/// Writes the tables, summary.md, plots and (save_models) models into `dir`
/// atomically; returns the warnings (plots).
std::vector<std::string> WriteSweepOutput(const SweepResult& sweep, const CaseFile& case_file,
                                          const std::filesystem::path& dir, const SweepOptions& options);

}  // namespace lvlin
