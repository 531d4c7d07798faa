#pragma once
// The analysis request: what `lvlin run` (and the sweep and Monte Carlo
// campaigns, point by point) computes on a case, from the case file's
// [analysis] section. The vehicle itself (models/vehicle_params.h,
// models/case_loader.h) knows nothing of it: the plant is built from the
// vehicle alone, and the pipelines (app/run_case.h) take the request beside
// it.
//
//   [analysis]
//   flight_time_s = 0.0            # default: initial.time_s
//   reference = "case"             # or "simulation": fly there first
//   inputs = ["piston1.cmd"]       # input points (signal names)
//   outputs = ["nozzle.yaw"]       # output points
//   openings = ["gnc.piston_cmd"]  # default: GNC open, TVC closed
//   freq_min_hz = 0.01             # the report's frequency grid
//   freq_max_hz = 1000.0
//   freq_points = 400
//   slow_pole_limit_hz = 0.002     # slower poles left out of the verdicts
//   frequency_response_method = "auto"  # dense, sparse, bordered
//   disk_margin_skew = 0.0         # in [-1, 1]
//   [analysis.closed_loop]         # the closed-loop step responses
//   inputs = ["gnc.pitch_ref"]
//   outputs = ["body.pitch"]
//   [[analysis.bode]]              # Bode pairs of the main model
//   input = "piston1.cmd"
//   output = "nozzle.yaw"
//   [[analysis.loop]]              # one SISO model per loop
//   name = "gnc.pitch"
//   input = "gnc.pitch_cmd"
//   output = "gnc.pitch_cmd"
//   openings = ["gnc.pitch_cmd"]
//   sign = -1.0
//
// The README ("Case file schema", [analysis]) gives every key with its
// meaning.

#include <string>
#include <string_view>
#include <vector>

#include "analysis/frequency_response.h"
#include "models/case_loader.h"

namespace lvlin {

class TomlTable;

/// A frequency response of the main model to report: from `input` to
/// `output` (signal names).
struct BodePair {
  std::string input, output;  ///< signal names
};

/// A loop broken at a point: input = the opened signal (perturbation), output
/// = the computed value of the same (or another) signal; L(s) = sign * G.
struct LoopSpec {
  std::string name;                   ///< e.g. "gnc.pitch"
  std::string input, output;          ///< signal names
  std::vector<std::string> openings;  ///< signals opened for this loop
  double sign = -1.0;  ///< -1: the plant's own closure is u = +y (an opening)
};

/// Where the trim starts (analysis.reference): the case's initial state as
/// given ("case"), or the state the nominal nonlinear flight from
/// initial.time_s reaches at the flight time ("simulation").
enum class ReferenceKind { kCase, kSimulation };

/// "case" or "simulation", as the case file and the report write it.
std::string_view ToString(ReferenceKind kind);

struct AnalysisRequest {
  double flight_time = 0;  ///< linearisation flight time (s); default the case's initial.time_s
  ReferenceKind reference = ReferenceKind::kCase;
  std::vector<std::string> inputs;      ///< input points
  std::vector<std::string> outputs;     ///< output points
  /// Loop openings of the main model; default GNC open, TVC closed.
  std::vector<std::string> openings = {"gnc.piston_cmd"};
  std::vector<BodePair> bode;
  std::vector<LoopSpec> loops;
  double freq_min_hz = 0.01;
  double freq_max_hz = 1000.0;
  int freq_points = 400;
  /// Poles slower than this (Hz) are slow trajectory dynamics (position,
  /// roll, the gravity-gradient altitude pole), kept in the model but left
  /// out of the loop verdicts (analysis/margins.h). 0: none.
  double slow_pole_limit_hz = 2e-3;
  /// How the frequency responses are evaluated: auto (by size and
  /// structure), dense (Hessenberg), sparse (KLU) or bordered (Schur
  /// complement of the border): analysis/frequency_response.h.
  FrequencyResponseMethod frequency_response_method = FrequencyResponseMethod::kAuto;
  /// Skew sigma of the disk margins' disk (analysis/disk_margins.h): 0
  /// balanced, +1 S-based, -1 T-based; in [-1, 1].
  double disk_margin_skew = 0.0;
  /// [analysis.closed_loop]: the inputs and outputs of the closed-loop step
  /// and impulse responses (app/closed_loop_response.h); an empty list keeps
  /// lvlin's default for it.
  std::vector<std::string> closed_loop_inputs, closed_loop_outputs;
};

/// Reads and checks the [analysis] table `analysis`: every key, default and
/// check above, errors as InputError "file:line: analysis.key: problem"
/// (e.g. "analysis.freq_points: must be in [2, 1000000], got 1").
/// `initial_time_s` is the flight time when flight_time_s is omitted. Signal
/// names are checked for their syntax (dotted lowercase) here; each is
/// appended to `names` with its location, for CheckSignalNames against the
/// plant's registry (models/case_loader.h; LoadCaseDocument takes them).
AnalysisRequest ReadAnalysisRequest(const TomlTable& analysis, double initial_time_s,
                                    std::vector<SignalNameUse>& names);

}  // namespace lvlin
