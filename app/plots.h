#pragma once
// Plots of a linear analysis, drawn by gnuplot through gnuplot-iostream:
//
//   Bode      gain (dB re 1 unit of the pair) and phase (deg) against
//             frequency (Hz, log axis); a report draws one figure per
//             input/output pair, so no dB axis mixes units.
//   Nichols   open-loop gain (dB) against open-loop phase (deg, unwrapped) of a
//             loop transfer L; the critical points (-180 + k*360 deg, 0 dB) in
//             the plotted phase range and every gain and phase crossover of
//             the loop (from LoopMargins) marked and labelled with its margin.
//             Labels are placed apart from each other, the marks and the
//             curve; a curve leaving the gain axis ends at its edge, labelled.
//   Pole map  eigenvalues in the complex plane, real and imaginary parts in
//             rad/s, unstable poles marked apart, lines of constant damping;
//             beside it the same poles on a log-radius scale (distance
//             log10 |s|, angle arg s), where poles at 1e-3 rad/s and at
//             500 rad/s are both readable.
//
// Each figure is written as <stem>.png (pngcairo) and <stem>.svg, as chosen in
// PlotOptions. The functions return only after gnuplot has exited, so the
// files are complete when they return (the pipe is closed with pclose, which
// waits for the gnuplot process).
//
// Plotting never decides the numbers: when gnuplot is not on PATH, or gnuplot
// reports an error, or a file was not written, the result carries a warning
// and no exception is thrown. Only a programming error (e.g. an empty stem)
// throws std::invalid_argument.

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "analysis/eigen_table.h"
#include "analysis/frequency_response.h"
#include "analysis/margins.h"
#include "app/report.h"

namespace lvlin {

struct PlotOptions {
  bool png = true;  ///< write <stem>.png (pngcairo terminal)
  bool svg = true;  ///< write <stem>.svg (svg terminal)
  int width_px = 1200;   ///< canvas width of both formats
  int height_px = 900;   ///< canvas height of both formats
  /// gnuplot executable; empty: look for "gnuplot" on PATH (FindGnuplot).
  std::string gnuplot;
};

/// What a plot call produced.
struct PlotResult {
  std::vector<std::filesystem::path> files;  ///< files written, in order
  std::vector<std::string> warnings;         ///< plots skipped or incomplete, and why
  void Append(const PlotResult& other);
};

/// Runs a gnuplot script: `data` (datablocks, "$name << EOD ... EOD"), then
/// `body` (the plot commands, without terminal or output) once per format
/// of `options`, writing <stem>.png / <stem>.svg. For plots of other layers
/// of the application (campaign plots); never throws for gnuplot problems,
/// they come back as warnings.
PlotResult RunGnuplotScript(const std::string& data, const std::string& body, const std::filesystem::path& stem,
                            const PlotOptions& options = {});

/// The script RunGnuplotScript runs for `stem`, as text: for a script kept
/// beside the plots (stem and data file names relative to its folder, so
/// `cd DIR && gnuplot plots.gp` redraws them).
std::string GnuplotScriptText(const std::string& data, const std::string& body, const std::filesystem::path& stem,
                              const PlotOptions& options = {});

/// `name` as a file name: every character outside [A-Za-z0-9._-] becomes '_'
/// ("_" for an empty name). The one rule for every figure and model folder
/// named after a signal or loop.
std::string FileSafe(const std::string& name);

/// A gnuplot single-quoted string ('' stands for ').
std::string GnuplotQuote(const std::string& s);

/// The path of an executable "gnuplot" on PATH, or nothing.
std::optional<std::filesystem::path> FindGnuplot();

/// The warning given when gnuplot is absent (a single line, names PATH).
std::string GnuplotMissingWarning();

/// Bode diagram of `curves` (all on one figure; gain above, phase below,
/// shared log frequency axis in Hz). All curves must have the gain unit
/// `gain_unit` (e.g. "N/m"; the axis reads "Gain (dB re 1 N/m)"; empty:
/// "Gain (dB)"): curves of different units never share a dB axis.
/// Non-finite points (a structurally zero response has mag_db = -inf) are
/// left out; a curve with none left is listed in the legend as not drawn.
/// One curve: no legend (the title names the pair) and the panels take the
/// width; several: legends "input -> output" on the right.
PlotResult PlotBode(const std::vector<BodeCurve>& curves, const std::string& title,
                    const std::filesystem::path& stem, const PlotOptions& options = {},
                    const std::string& gain_unit = {});

/// The gain axis label of a Bode figure: "Gain (dB re 1 <unit>)", or
/// "Gain (dB)" for an empty unit.
std::string BodeGainLabel(const std::string& gain_unit);

/// The unit of a gain output/input: "N/m", "(rad/s)/m", "rad/(m/s)"; empty
/// if either unit is unknown (empty).
std::string GainUnit(const std::string& output_unit, const std::string& input_unit);

/// Nichols chart of the loop transfer L whose response is `loop` (its
/// freq_hz, mag_db, phase_deg), with the crossovers of `margins` marked:
/// a gain crossover at (phase of L, 0 dB) labelled "PM .. deg, DM .. s @ .. Hz",
/// a phase crossover at (-180 + k*360 deg, -GM dB) labelled "GM .. dB @ .. Hz".
/// The phase of a crossover is placed on the branch of the unwrapped curve
/// nearest to it, so marks sit on the curve.
/// `zones` are shaded around every critical point in the phase range and
/// `marks` (e.g. bending-mode peaks) labelled on the curve. The gain axis
/// spans [-80, 80] dB widened 10 dB beyond every mark (to multiples of 10);
/// an end of the curve beyond it is cut at the edge and labelled ("below
/// -80 dB above 48.3 Hz"). Labels go where they overlap nothing (estimated
/// from the font size); a warning says so if the chart is too crowded.
PlotResult PlotNichols(const BodeCurve& loop, const LoopMargins& margins, const std::string& title,
                       const std::filesystem::path& stem, const PlotOptions& options = {},
                       const std::vector<NicholsZone>& zones = {},
                       const std::vector<NicholsMark>& marks = {});

/// Pole map of the eigenvalues in `eigen` (real part against imaginary part,
/// both rad/s), with rays of constant damping ratio 0.1, 0.3, 0.5, 0.7, 0.9 in
/// the left half-plane and the unstable poles drawn in red; beside it the
/// log-radius map: s = r e^{j theta} at distance log10(r / r_c) and angle
/// theta, a ring per decade of |s| (labelled in rad/s), r_c the decade below
/// the smallest nonzero |s| but at most 8 decades below the largest; poles
/// with |s| < r_c are counted at the centre.
PlotResult PlotPoleMap(const std::vector<EigenEntry>& eigen, const std::string& title,
                       const std::filesystem::path& stem, const PlotOptions& options = {});

/// |S| and |T| of the loop whose L(j 2 pi f) is `loop` (analysis/sensitivity.h)
/// in dB against frequency in Hz, the peak Ms marked and labelled.
PlotResult PlotSensitivity(const BodeCurve& loop, const std::string& title, const std::filesystem::path& stem,
                           const PlotOptions& options = {});

/// The standard figures of a report, written into `dir` (which must exist):
///   bode_<input>_<output>      one Bode figure per pair of report.bode, gain in
///                              the pair's unit (from report.model's units);
///                              none for a pair below the round-off level
///                              (BelowRoundOff; report.md lists it as zero)
///   nichols_<input>_<output>   one Nichols chart per loop (report.loops)
///   sensitivity_<input>_<output>  |S| and |T| of each loop
///   poles                      the pole map of report.eigen
/// Signal names are kept in file names except characters outside
/// [A-Za-z0-9._-], which become '_'. When gnuplot is absent the result holds
/// the single GnuplotMissingWarning() and no file.
PlotResult PlotReport(const AnalysisReport& report, const std::filesystem::path& dir,
                      const PlotOptions& options = {});

}  // namespace lvlin
