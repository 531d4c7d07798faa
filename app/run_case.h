#pragma once
// RunCase: the whole `lvlin run` job on a loaded case, without the command
// line: trim the nonlinear plant at the case's flight time, linearise the
// main request and one model per loop, analyse, and (WriteRunOutput) write
// the exports, report and plots atomically. The vehicle (the plant's
// parameters) and the analysis request (app/analysis_request.h, the case's
// [analysis]) come separately, as app/case_file.h LoadCaseFile reads them.
//
//   1. Reference state at analysis.flight_time_s: the case's initial state
//      (analysis.reference = "case"), or the state reached by the nominal
//      nonlinear flight from initial.time_s, GNC closed with its pitch
//      programme (analysis.reference = "simulation", ReferenceBySimulation).
//   2. Trim (linearize/trim.h), GNC and TVC loops closed, attitude as the
//      case gives it: free variables are the body rates, nozzle angles and
//      rates, motor-screw positions and rates, controller states and the
//      offsets of piston1.cmd / piston2.cmd (the trim command that holds the
//      nozzle deflection balancing the moments); residuals are the rates of
//      attitude, pitch and yaw body rates, nozzle, motor-screw and controller
//      states. The position and velocity rates (the vehicle accelerates) and
//      the roll acceleration (no roll authority) stay untrimmed and are
//      reported as the affine offset.
//   3. Main model: analysis.inputs / outputs / openings (default: TVC closed,
//      GNC open at gnc.piston_cmd, the piston commands in and the nozzle,
//      piston and attitude signals out).
//   4. One model per analysis loop (its input, output and openings), e.g.
//      the GNC pitch and yaw loops broken at gnc.pitch_cmd / gnc.yaw_cmd and
//      the actuator loops broken at pistonN.motor_cmd (one at a time, every
//      other loop closed, the GNC one included): margins at
//      every crossing of L = sign * G inside the case's band
//      (analysis.freq_min_hz .. freq_max_hz), plus the static one, L(0), when
//      no slow poles are set apart.
//      Disk margin of every loop (skew analysis.disk_margin_skew) on the
//      same search, and the simultaneous disk margin of each LoopSet (the
//      GNC channels, the actuator loops) from one multi-input model per set
//      with all its loops opened, beside the loop-at-a-time values.
//   5. Eigen table and Bode pairs on the main model, on the case's grid.
//   6. CSI check (analysis/csi.h) of every GNC loop (loop name gnc.<plane>):
//      the bending modes of that plane (eigenvalues whose dominant state is
//      mode.<plane>N), the rigid-body and aerodynamic margins, against the
//      optional [criteria] section (lvlin defaults otherwise); report
//      section "csi".
//   7. Closed-loop responses (RunCaseOptions::closed_loop_responses, on in
//      `lvlin run`): the model with every loop closed from the attitude
//      commands and the wind inputs, its step and impulse responses, and the
//      nonlinear model's small-step response from the trim point beside the
//      linear step (app/closed_loop_response.h); report section
//      "closed_loop", figures step_<input> and impulse_<input>.
//
// Errors: InputError for a bad case or request (unknown signal names with
// their location), a trim that does not converge (remaining residuals
// listed), or a simulation reference before the initial time; nothing is
// written then.

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "analysis/csi.h"
#include "analysis/eigen_decomposition.h"
#include "analysis/disk_margins.h"
#include "app/analysis_request.h"
#include "app/closed_loop_response.h"
#include "app/report.h"
#include "lib/linear_model.h"
#include "linearize/linearize.h"
#include "linearize/trim.h"
#include "models/simulation.h"
#include "models/vehicle_params.h"

namespace lvlin {

struct RunCaseOptions {
  LinearizeOptions linearize;
  TrimOptions trim;
  /// What every verdict is judged against: the case file's [criteria]
  /// (app/case_file.h reads them), lvlin's defaults otherwise.
  CsiCriteria criteria;
  /// RK4 step of the reference simulation (analysis.reference = "simulation") [s].
  double simulation_step = 1e-3;
  bool plots = true;
  /// Threads for the linearisations' Jacobian columns, the frequency sweeps
  /// and the margin scans of the case (lib/parallel_for.h): 0 every core, 1
  /// serial; the results do not depend on it. Campaigns that run cases in
  /// parallel set 1. It overrides linearize.threads.
  int threads = 0;
  /// Step 4's disk margin of every loop alone (in the campaigns' tables too).
  bool disk_margins = true;
  /// The loop sets' simultaneous disk margins, with their extra
  /// linearisations (report section "disk_margins"; most of the disk-margin
  /// cost). The campaigns, whose tables hold the loop verdicts, turn them off.
  bool simultaneous_disk_margins = true;
  /// The curves of the report and its plots: the main model's Bode pairs and
  /// every loop's Nichols curve. The campaigns turn them off (their tables
  /// hold verdicts, which do not depend on the curves).
  bool report_curves = true;
  /// Step 6's closed-loop step and impulse responses, linear against the
  /// nonlinear small step (app/closed_loop_response.h; a few seconds of
  /// simulation per input). Off by default; `lvlin run` turns it on, the
  /// campaigns leave it off.
  bool closed_loop_responses = false;
  ClosedLoopResponseOptions closed_loop;
};

class LaunchVehiclePlant;

struct LinearizedLoop {
  LoopSpec spec;
  LinearizationRequest request;
  TaylorApproximation taylor;  ///< SISO model: the loop's input and output
  /// Eigendecomposition of taylor.model.A, computed once and shared by the
  /// loop's margins, its eigen table and its CSI check (GNC loops and large
  /// loop models; null otherwise: the margins need eigenvalues only).
  std::shared_ptr<const EigenDecomposition> eigen;
};

/// Loops analysed together for their simultaneous disk margin
/// (analysis/disk_margins.h): the GNC channels (loops named gnc.*) and the
/// actuator loops (the others), each set with two loops or more broken at
/// one signal each (input = output = the loop's only opening) and one sign.
/// The set's model has those signals as inputs and outputs and every one of
/// them opened, so L = sign * G is the k x k loop matrix at the openings.
struct LoopSet {
  std::string name;  ///< "gnc" or "actuators"
  std::vector<LoopSpec> loops;
};
std::vector<LoopSet> LoopSets(const std::vector<LoopSpec>& loops);

struct LinearizedLoopSet {
  LoopSet set;
  LinearizationRequest request;
  TaylorApproximation taylor;  ///< k inputs, k outputs (the opened signals)
  MultiLoopDiskMargin disk;
};

struct RunCaseResult {
  std::string case_file;
  /// The reference flight (analysis.reference = "simulation"; empty for "case").
  SimulationResult reference;
  TrimResult trim;
  LinearizationRequest main_request;
  TaylorApproximation main;  ///< main model and its affine offset
  std::vector<LinearizedLoop> loops;
  std::vector<LinearizedLoopSet> loop_sets;  ///< simultaneous disk margins (report section "disk_margins")
  std::vector<CsiReport> csi;  ///< CSI check of each GNC loop (gnc.*), criteria from [criteria]
  /// Closed-loop time responses (RunCaseOptions::closed_loop_responses;
  /// empty otherwise or with the GNC disabled).
  ClosedLoopResponses closed_loop;
  AnalysisReport report;     ///< everything but plots
  long model_evaluations = 0;  ///< trim + every linearisation
};

/// The trim of step 2 (header comment): free body rates and every state
/// after them plus the piston1.cmd / piston2.cmd offsets; residuals the rates
/// of the attitude and every state after it except the roll acceleration.
/// With several nozzles (VehicleCase::nozzles) every nozzle's piston
/// commands are free (2K offsets, more than the moments: the least-squares
/// step) and every nozzle's angles, rates and motor states are free and
/// trimmed; with off-axis nozzles (roll authority) the roll acceleration too.
/// With clamped nozzles (LaunchVehiclePlant::nozzles_clamped) no nozzle angle
/// or rate is free or trimmed, and nothing steers the thrust, so the angular
/// accelerations are left untrimmed (the affine offset).
TrimProblem LauncherTrimProblem(const LaunchVehiclePlant& plant);

/// The main request and loops of `analysis`, with the defaults of lvlin for
/// `vehicle` (its nozzles' signals) where the case gives none (the loops
/// above).
LinearizationRequest MainRequest(const VehicleCase& vehicle, const AnalysisRequest& analysis);
std::vector<LoopSpec> LoopSpecs(const VehicleCase& vehicle, const AnalysisRequest& analysis);

/// The nominal flight from the case's initial state (initial.time_s) to
/// `flight_time` [s], GNC closed with its programmes, RK4 at
/// options.simulation_step; the final state is the trim's starting point.
/// Throws InputError (key analysis.flight_time_s) unless flight_time exceeds
/// initial.time_s.
SimulationResult ReferenceBySimulation(const LaunchVehiclePlant& plant, double flight_time,
                                       const RunCaseOptions& options = {});

/// Where the trim starts: the flight time and the state there.
struct ReferencePoint {
  double flight_time_s = 0.0;
  Eigen::VectorXd state;     ///< the plant's state vector
  std::string kind = "case";  ///< "case" (initial state as given) or "simulation" (the nominal flight)
  SimulationResult flight;   ///< the flight that reached it (empty for "case")
};

/// Step 1: the reference state of analysis.reference at analysis.flight_time_s.
ReferencePoint ReferenceState(const LaunchVehiclePlant& plant, const AnalysisRequest& analysis,
                              const RunCaseOptions& options = {});

/// Steps 2 to 6 from a given reference point (a sweep point, a sample).
RunCaseResult RunCaseFrom(const LaunchVehiclePlant& plant, const AnalysisRequest& analysis,
                          const ReferencePoint& reference, const RunCaseOptions& options = {});

/// The whole job: ReferenceState() then RunCaseFrom() on the plant of `vehicle`.
RunCaseResult RunCase(const VehicleCase& vehicle, const AnalysisRequest& analysis,
                      const RunCaseOptions& options = {});

/// Writes into `dir` (replaced atomically): model_main/ and model_<loop>/
/// (lib/model_io.h exports), report.json, report.md and, if options.plots,
/// the plots. Returns the warnings (e.g. gnuplot absent).
std::vector<std::string> WriteRunOutput(RunCaseResult& result, const std::filesystem::path& dir,
                                        const RunCaseOptions& options = {});

}  // namespace lvlin
