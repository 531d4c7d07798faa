#include "app/closed_loop_plots.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>
#include <string>

#include "lib/format_number.h"

namespace lvlin {
namespace {

// The per-unit ratio's label and the factor drawing it.
std::pair<std::string, double> RatioUnit(const std::string& out, const std::string& in) {
  if (out == "rad" && in != "rad") return {"deg/(" + in + ")", 180.0 / std::numbers::pi};
  if (out == in) return {out + "/" + in, 1.0};
  return {out + "/(" + in + ")", 1.0};
}

std::string FormatStep(const ClosedLoopInputResponse& r) {
  return FormatNumber(r.amplitude, 3) + " " + r.input_unit + " step";
}

std::string FigureScript(const ClosedLoopInputResponse& r, bool step) {
  const TimeResponse& lin = step ? r.step : r.impulse;
  const int p = static_cast<int>(lin.outputs_names.size());
  std::ostringstream data;
  data << "$resp << EOD\n";
  data.precision(10);
  for (std::size_t k = 0; k < lin.time.size(); ++k) {
    data << lin.time[k];
    for (int o = 0; o < p; ++o) {
      const double f = RatioUnit(lin.output_units[static_cast<std::size_t>(o)], r.input_unit).second;
      data << " " << f * lin.outputs(static_cast<Eigen::Index>(k), o);
      if (step) data << " " << f * r.nonlinear(static_cast<Eigen::Index>(k), o);
    }
    data << "\n";
  }
  data << "EOD\n";
  std::ostringstream gp;
  gp << data.str() << "set grid\nset key top right noenhanced\nset xlabel 'time after the operating point (s)'\n";
  const int rows = (p + 1) / 2;
  gp << "set multiplot layout " << rows << ",2 title "
     << GnuplotQuote(std::string(step ? "unit step" : "unit impulse") + " of " + r.input +
                     (step ? " (closed loop): linear model, and the nonlinear model's " + FormatStep(r) : ""))
     << " noenhanced\n";
  for (int o = 0; o < p; ++o) {
    const std::string& name = lin.outputs_names[static_cast<std::size_t>(o)];
    const std::string unit = RatioUnit(lin.output_units[static_cast<std::size_t>(o)], r.input_unit).first;
    const int col = step ? 2 + 2 * o : 2 + o;
    gp << "set title " << GnuplotQuote(name) << " noenhanced\nset ylabel " << GnuplotQuote(name + " (" + unit + ")")
       << " noenhanced\nplot $resp using 1:" << col << " with lines lw 2 lc rgb '#1f77b4' title 'linear'";
    if (step) gp << ", $resp using 1:" << col + 1 << " with lines lw 2 dt 2 lc rgb '#d62728' title 'nonlinear'";
    gp << "\n";
  }
  gp << "unset multiplot\n";
  return gp.str();
}

}  // namespace

PlotResult PlotClosedLoopResponses(const ClosedLoopResponses& responses, const std::filesystem::path& dir,
                                   const PlotOptions& options) {
  PlotResult result;
  if (responses.inputs.empty()) return result;
  PlotOptions o = options;
  for (const ClosedLoopInputResponse& r : responses.inputs) {
    const int rows = (static_cast<int>(r.step.outputs_names.size()) + 1) / 2;
    o.height_px = std::max(options.height_px, 300 * rows);
    for (const bool step : {true, false}) {
      const std::filesystem::path stem = dir / ((step ? "step_" : "impulse_") + FileSafe(r.input));
      result.Append(RunGnuplotScript("", FigureScript(r, step), stem, o));
      if (!result.warnings.empty() && result.files.empty()) return result;  // no gnuplot: one warning
    }
  }
  return result;
}

}  // namespace lvlin
