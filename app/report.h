#pragma once
// AnalysisReport: everything a linear analysis found, written two ways:
//
//   report.json  for scripts; stable keys (shape below), SI and named units
//   report.md    for engineers; tables with units, every crossing, and the
//                sign convention each loop used
//
// `lvlin analyze` fills model, eigen, bode and loops; `lvlin run` adds its own
// named sections (trim point, residuals, ...) through `sections`, which land
// in report.json under their name and in report.md under their title.
//
// report.json (keys always present; more may be added, none removed):
//
//   { "lvlin_version": "0.1.0", "title": "...",
//     "model": {"n": 4, "m": 2, "p": 5, "file": "path as given", "source": "...",
//               "states": [names], "inputs": [names], "outputs": [names],
//               "state_units": [..], "input_units": [..], "output_units": [..],
//               "provenance": {"source", "flight_time_s", "trim_residual_norm",
//                              "lvlin_version", "notes"}},
//     "frequency_grid": {"fmin_hz", "fmax_hz", "n", "spacing": "log"},
//     "conventions": {...text...},
//     "eigen":   [{"re", "im", "freq_hz", "damping", "time_constant_s",
//                  "stable", "side" (ToString(PoleSide)), "roundoff_radius",
//                  "dominant": [state names]}],
//     "bode":    [{"input", "output", "freq_hz": [..], "mag_db": [..], "phase_deg": [..]}],
//     "margins": [{"input", "output", "sign", "loop", "closed_loop_stable",
//                  "open_loop_unstable_poles", "closed_loop_unstable_poles",
//                  "open_loop_near_axis_poles", "closed_loop_near_axis_poles",
//                  "nyquist_consistent", "note",
//                  "gain_crossovers": [{"freq_hz", "phase_margin_deg", "delay_margin_s"}],
//                  "phase_crossovers": [{"freq_hz", "gain_margin_db"}],
//                  "disk_margin": {"skew", "status", "note", "peak_at_band_end",
//                                  DiskMarginJson fields} (when computed)}],
//     "plots": [file names relative to the report folder],
//     "warnings": [..], "notes": [..],
//     "<section name>": <section json>, ... }
//
// Units: eigenvalues (re, im) in rad/s, frequencies in Hz, magnitudes in dB
// (20 log10 |G|), phases and phase margins in degrees, delay margins and time
// constants in seconds. A number that is not finite (the -inf dB of a
// structurally zero response, the time constant of an undamped pair, an
// infinite delay margin) is written as JSON null.

#include <filesystem>
#include <optional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "analysis/disk_margins.h"
#include "analysis/eigen_table.h"
#include "analysis/frequency_response.h"
#include "analysis/margins.h"
#include "lib/linear_model.h"

namespace lvlin {

/// One SISO loop: L(s) = sign * G_{output,input}(s), closed by unity negative
/// feedback u = -y (sign = +1 when the model's output is the feedback signal;
/// sign = -1 when the plant's own closure is u = +y, as at a GNC loop opening).
/// A rectangle of the Nichols chart the loop must keep out of, repeated
/// around every critical point -180 + k 360 deg (e.g. the CSI criteria's
/// rigid and flexible zones, analysis/csi.h).
struct NicholsZone {
  std::string label;
  double phase_min_deg = 0, phase_max_deg = 0;  ///< about the branch k = 0 (-180 deg)
  double gain_min_db = 0, gain_max_db = 0;      ///< gain_max_db may be +inf
};

/// A labelled point of the loop on the Nichols chart, e.g. a bending mode's
/// peak; the phase is placed on the branch of the unwrapped curve at freq_hz.
struct NicholsMark {
  std::string label;
  double freq_hz = 0, phase_deg = 0, gain_db = 0;
};

struct LoopAnalysis {
  LoopMargins margins;
  double sign = 1.0;
  /// L(j 2 pi f) on the report grid with the crossing and mark frequencies
  /// merged in (so the chart passes through them) and refined where the
  /// curve turns fast (run_case.cpp NicholsLoopResponse), phase unwrapped.
  BodeCurve loop_response;
  std::vector<NicholsZone> nichols_zones;
  std::vector<NicholsMark> nichols_marks;
  /// The model the loop was computed on, for titles (e.g. "model_gnc.pitch",
  /// the folder `lvlin run` exports it to); empty: the report's model.
  std::string model_name;
  /// Disk margin of the loop (analysis/disk_margins.h), when computed:
  /// report.json "margins"[i]."disk_margin", a line of the loop's section.
  std::optional<LoopDiskMargin> disk;
};

/// |G| below which a computed response is round-off, not a transfer (-240
/// dB, as MarginOptions::magnitude_floor): a pair that is zero in exact
/// arithmetic comes out of the solve at 1e-15 to 1e-17 of its scale.
inline constexpr double kRoundOffGain = 1e-12;

/// True if |G| < kRoundOffGain at every point of `curve` (a structurally or
/// numerically zero pair: flagged in report.md, no Bode figure).
bool BelowRoundOff(const BodeCurve& curve);

/// An extra named section, e.g. "trim" or "residuals" from `lvlin run`.
struct ReportSection {
  std::string name;      ///< key in report.json; must not clash with a standard key
  std::string title;     ///< heading in report.md ("## title"); empty: name
  nlohmann::json json;   ///< contents in report.json
  std::string markdown;  ///< body in report.md (Markdown text, may be empty)
};

struct AnalysisReport {
  std::string title = "lvlin linear analysis";
  std::string model_file;  ///< the file analysed, as the user gave it (may be empty)
  LinearModel model;  ///< the analysed model (names, units, provenance, matrices)
  FrequencyGridSpec grid{0.0, 0.0, 0};  ///< the log grid the responses use
  std::vector<EigenEntry> eigen;
  std::vector<BodeCurve> bode;
  std::vector<LoopAnalysis> loops;
  std::vector<ReportSection> sections;  ///< after the standard sections, in order
  std::vector<std::string> plots;       ///< plot files, relative to the report folder
  std::vector<std::string> warnings;    ///< e.g. plots skipped because gnuplot is absent
  std::vector<std::string> notes;       ///< e.g. how default Bode pairs were chosen
};

/// "L(s) = +G(gnc.feedback <- actuator.cmd)(s), unity negative feedback u = -y".
std::string DescribeLoop(const LoopAnalysis& loop);

/// {"alpha", "peak", "freq_hz", "gain_margin_lower_db", "gain_margin_upper_db",
/// "phase_margin_deg"} (null where infinite).
nlohmann::json DiskMarginJson(const DiskMargin& margin);
/// "alpha 0.4606: gain -4.05 dB / +4.05 dB, phase 25.8 deg, at 0.3088 Hz".
std::string DiskMarginText(const DiskMargin& margin);

/// Loops broken together for their simultaneous disk margin.
struct DiskMarginSet {
  std::string name;                ///< "gnc", "actuators" (run); "loops" (analyze)
  std::vector<std::string> loops;  ///< the loops' names, in the margin's order
  std::string request;             ///< how the set's model was made (run: its linearisation request)
  MultiLoopDiskMargin margin;
};

/// The report section "disk_margins": each set's simultaneous margin beside
/// its loops' loop-at-a-time ones. `skew_source` names where the skew was
/// set ("analysis.disk_margin_skew", "--disk-skew"); `model_note` says which
/// model the loops were broken on.
ReportSection DiskMarginSetsSection(const std::vector<DiskMarginSet>& sets, double skew,
                                    const std::string& skew_source, const std::string& model_note);

/// report.json as a JSON value. Throws std::invalid_argument if a section
/// name is empty or clashes with a standard key.
nlohmann::json ReportJson(const AnalysisReport& report);

/// report.md as text.
std::string ReportMarkdown(const AnalysisReport& report);

/// Write report.json (2-space indented) / report.md. Throw std::runtime_error
/// naming the file when it cannot be written.
void WriteReportJson(const AnalysisReport& report, const std::filesystem::path& file);
void WriteReportMarkdown(const AnalysisReport& report, const std::filesystem::path& file);

}  // namespace lvlin
