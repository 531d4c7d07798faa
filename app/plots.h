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

#include <complex>
#include <filesystem>
#include <optional>
#include <string>
#include <utility>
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

// ---- The steps of PlotNichols and PlotPoleMap ------------------------------
//
// Each figure is drawn in named steps (app/plots.cpp); the steps below have a
// contract of their own (where a mark sits, how far an axis reaches, which
// grid curves are drawn) and are tested alone in tests/app/test_plot_steps.cpp.
// Rows are gnuplot data rows: {phase deg, gain dB, frequency Hz} for the
// Nichols curve, {x, y} for points and grid curves, {} a break between lines.
namespace plot_steps {

/// A labelled point of a Nichols chart: phase in deg (on the branch of the
/// unwrapped curve), gain in dB.
struct NicholsPoint {
  std::string text;
  double phase_deg = 0.0, gain_db = 0.0;
};

/// The marks of a Nichols chart, in drawing order: every gain crossover, then
/// every phase crossover, then every caller's mark with a finite point.
struct NicholsMarkSet {
  std::vector<NicholsPoint> labels;                  ///< all of them, in that order
  std::vector<std::vector<double>> gain_crossovers;  ///< {phase deg, 0 dB}
  std::vector<std::vector<double>> phase_crossovers; ///< {-180 + k*360 deg, -GM dB}
  std::vector<std::vector<double>> modes;            ///< {phase deg, gain dB} of `marks`
};

/// Places the marks of PlotNichols. A gain crossover sits at phase
/// PM - 180 deg, a phase crossover at -180 deg (at -GM dB; 0 dB for an
/// infinite GM), a caller's mark at its own phase, each moved by a multiple
/// of 360 deg to the branch nearest the curve's phase at its frequency
/// (interpolated in log frequency, clamped to the curve's ends; a phase
/// crossover at f <= 0 takes the curve's first phase); where the curve has no
/// finite phase, nearest `mean_phase_deg`. Labels: "PM 36.7 deg, DM 0.194 s
/// @ 0.526 Hz" (DM left out when infinite), "GM 22.99 dB @ 3.86 Hz", the
/// mark's own label.
NicholsMarkSet PlaceNicholsMarks(const BodeCurve& loop, const LoopMargins& margins,
                                 const std::vector<NicholsMark>& marks, double mean_phase_deg);

/// The gain axis of a Nichols chart (dB): [-80, 80] widened to 10 dB beyond
/// every mark, rounded outwards to a multiple of 10 dB.
struct NicholsGainAxis {
  double floor_db = -80.0, ceil_db = 80.0;
};
NicholsGainAxis NicholsGainAxisFor(const std::vector<NicholsPoint>& marks);

/// The Nichols curve cut to the gain axis: leading rows above the ceiling and
/// trailing rows below the floor are dropped, keeping the first row beyond the
/// axis next to the ones inside (so the line reaches the edge); dips in
/// between are kept whole.
struct NicholsCutCurve {
  std::vector<std::vector<double>> rows;  ///< {phase deg, gain dB, frequency Hz}
  bool cut_low_f = false;   ///< the low-frequency end left through the ceiling
  bool cut_high_f = false;  ///< the high-frequency end left through the floor
};
NicholsCutCurve CutNicholsCurve(const std::vector<std::vector<double>>& rows, const NicholsGainAxis& axis);

/// The plotted ranges of a Nichols chart and its critical points.
struct NicholsFrame {
  std::vector<std::vector<double>> critical_points;  ///< {-180 + k*360 deg, 0 dB}, ascending
  double x_lo = 0.0, x_hi = 0.0;  ///< phase axis, deg
  double y_lo = 0.0, y_hi = 0.0;  ///< gain axis, dB
};
/// The phase range holds the curve, every mark and the critical points
/// -180 + k*360 deg inside it (the one nearest `mean_phase_deg` if none is),
/// padded by max(20 deg, 8 %); the gain range holds the curve (clamped to
/// `axis`), every mark and 0 dB, padded by max(5 dB, 8 %), and ends exactly on
/// the axis limit where the curve was cut.
NicholsFrame NicholsFrameFor(const NicholsCutCurve& curve, const std::vector<NicholsPoint>& marks,
                             const NicholsGainAxis& axis, double mean_phase_deg);

/// The stability verdict written above a Nichols chart, e.g. "closed loop
/// stable (0 closed-loop and 1 open-loop unstable poles)".
std::string NicholsVerdict(const LoopMargins& margins);

/// The axes of the linear panel of a pole map (rad/s): real part [x0, x1],
/// imaginary part [-y1, y1]. The span is the largest of the real extent, twice
/// the largest |imaginary part| and 1e-3 rad/s, padded by 8 % of it on
/// each side; the real extent always holds 0, and y1 >= (x1 - x0) / 4.
struct PoleMapLinearAxes {
  double x0 = 0.0, x1 = 0.0, y1 = 0.0;
};
PoleMapLinearAxes PoleMapLinearAxesFor(const std::vector<std::complex<double>>& poles);

/// The rays of constant damping ratio: for each zeta, the two line segments
/// from 0 to radius * (-zeta +- j sqrt(1 - zeta^2)), each followed by a break.
std::vector<std::vector<double>> DampingRayRows(const std::vector<double>& zetas, double radius);

/// Where the linear panel labels the ray of damping ratio `zeta`: 85 % of the
/// way to where its upper half leaves the box [x0, ..] x [.., y1]
/// (`far_radius` when it leaves through neither the left edge nor the top).
std::pair<double, double> DampingLabelPoint(double zeta, const PoleMapLinearAxes& axes, double far_radius);

/// The log-radius panel's scale: the centre is |s| = 10^centre_decade rad/s,
/// the outer ring 10^top_decade. top_decade is the decade at or above the
/// largest |s|; centre_decade the decade at or below the smallest nonzero |s|
/// (|s| > 1e-12 of the largest), but at most 8 decades below top_decade; at
/// least one ring.
struct LogRadiusScale {
  int centre_decade = 0, top_decade = 1;
};
LogRadiusScale LogRadiusScaleFor(const std::vector<std::complex<double>>& poles);

/// `poles` on the log-radius panel: s = r e^{j theta} at distance
/// log10(r / r_centre_rad_s) and angle theta; a pole with r <= r_centre at
/// the centre, counted in *at_centre.
std::vector<std::vector<double>> LogRadiusRows(const std::vector<std::complex<double>>& poles,
                                               double r_centre_rad_s, int* at_centre);

/// Rings of radius 1 .. `count` (one per decade), 181 points each from angle
/// 0 to 2 pi, each followed by a break.
std::vector<std::vector<double>> DecadeRingRows(int count);

}  // namespace plot_steps

}  // namespace lvlin
