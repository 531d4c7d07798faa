#pragma once
// Plots of a linear analysis, drawn by gnuplot through gnuplot-iostream:
//
//   Bode      magnitude (dB) and phase (deg) against frequency (Hz, log axis),
//             one curve per input/output pair, legend "input -> output".
//   Nichols   open-loop gain (dB) against open-loop phase (deg, unwrapped) of a
//             loop transfer L; the critical points (-180 + k*360 deg, 0 dB) in
//             the plotted phase range and every gain and phase crossover of
//             the loop (from LoopMargins) marked and labelled with its margin.
//   Pole map  eigenvalues in the complex plane, real and imaginary parts in
//             rad/s, unstable poles marked apart, lines of constant damping.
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

/// A gnuplot single-quoted string ('' stands for ').
std::string GnuplotQuote(const std::string& s);

/// The path of an executable "gnuplot" on PATH, or nothing.
std::optional<std::filesystem::path> FindGnuplot();

/// The warning given when gnuplot is absent (a single line, names PATH).
std::string GnuplotMissingWarning();

/// Bode diagram of `curves` (all on one figure; magnitude above, phase below,
/// shared log frequency axis in Hz). Non-finite points (a structurally zero
/// response has mag_db = -inf) are left out; a curve with none left is
/// omitted with a warning. Legends read "input -> output".
PlotResult PlotBode(const std::vector<BodeCurve>& curves, const std::string& title,
                    const std::filesystem::path& stem, const PlotOptions& options = {});

/// Nichols chart of the loop transfer L whose response is `loop` (its
/// freq_hz, mag_db, phase_deg), with the crossovers of `margins` marked:
/// a gain crossover at (phase of L, 0 dB) labelled "PM .. deg, DM .. s @ .. Hz",
/// a phase crossover at (-180 + k*360 deg, -GM dB) labelled "GM .. dB @ .. Hz".
/// The phase of a crossover is placed on the branch of the unwrapped curve
/// nearest to it, so marks sit on the curve.
/// `zones` are shaded around every critical point in the phase range and
/// `marks` (e.g. bending-mode peaks) labelled on the curve.
PlotResult PlotNichols(const BodeCurve& loop, const LoopMargins& margins, const std::string& title,
                       const std::filesystem::path& stem, const PlotOptions& options = {},
                       const std::vector<NicholsZone>& zones = {},
                       const std::vector<NicholsMark>& marks = {});

/// Pole map of the eigenvalues in `eigen` (real part against imaginary part,
/// both rad/s), with rays of constant damping ratio 0.1, 0.3, 0.5, 0.7, 0.9 in
/// the left half-plane and the unstable poles drawn in red.
PlotResult PlotPoleMap(const std::vector<EigenEntry>& eigen, const std::string& title,
                       const std::filesystem::path& stem, const PlotOptions& options = {});

/// The standard figures of a report, written into `dir` (which must exist):
///   bode_<input>[_k].png/.svg  one Bode figure per input, at most 6 curves each
///   nichols_<input>_<output>   one Nichols chart per loop (report.loops)
///   poles                      the pole map of report.eigen
/// Signal names are kept in file names except characters outside
/// [A-Za-z0-9._-], which become '_'. When gnuplot is absent the result holds
/// the single GnuplotMissingWarning() and no file.
PlotResult PlotReport(const AnalysisReport& report, const std::filesystem::path& dir,
                      const PlotOptions& options = {});

}  // namespace lvlin
