#include "app/simulation_plots.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>
#include <stdexcept>

namespace lvlin {
namespace {

constexpr double kDeg = 180.0 / std::numbers::pi;

/// One curve: a logged signal times `scale`, with its legend and line style.
struct Curve {
  std::string signal;
  double scale = 1.0;
  std::string title;  ///< legend; empty: the signal name
  std::string style;  ///< gnuplot line style
};

struct Panel {
  std::string title, ylabel;
  std::vector<Curve> curves;
};

struct Figure {
  std::string stem, title;
  std::vector<Panel> panels;
};

const char* kColours[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#17becf", "#8c564b", "#e377c2"};

std::string Solid(std::size_t k) { return std::string("lw 2 lc rgb '") + kColours[k % 8] + "'"; }
std::string Dashed(std::size_t k) { return std::string("lw 2 lc rgb '") + kColours[k % 8] + "' dt 2"; }

bool HasSignal(const SimulationResult& r, const std::string& name) {
  return std::find(r.signal_names.begin(), r.signal_names.end(), name) != r.signal_names.end();
}

/// The panel without the curves whose signal was not logged.
Panel Logged(const SimulationResult& r, Panel p) {
  std::erase_if(p.curves, [&](const Curve& c) { return !HasSignal(r, c.signal); });
  return p;
}

/// Nozzle prefixes ("" for the single nozzle, "core." ...) of the logged
/// signals, in log order.
std::vector<std::string> LoggedNozzlePrefixes(const SimulationResult& r) {
  std::vector<std::string> prefixes;
  const std::string tail = "nozzle.hinge_force.x";
  for (const std::string& n : r.signal_names)
    if (n.size() >= tail.size() && n.compare(n.size() - tail.size(), tail.size(), tail) == 0)
      prefixes.push_back(n.substr(0, n.size() - tail.size()));
  return prefixes;
}

std::string Station(double s) {
  std::ostringstream o;
  o.precision(3);
  o << s << " m";
  return o.str();
}

std::vector<Figure> Figures(const SimulationResult& r, const SimulationPlotOptions& opt) {
  std::vector<Figure> figs;
  figs.push_back({"attitude",
                  "attitude: actual against desired",
                  {{"pitch", "angle (deg)",
                    {{"body.pitch", kDeg, "body.pitch (actual)", Solid(0)},
                     {"gnc.pitch_ref", kDeg, "gnc.pitch_ref (desired)", Dashed(1)}}},
                   {"yaw", "angle (deg)",
                    {{"body.yaw", kDeg, "body.yaw (actual)", Solid(0)},
                     {"gnc.yaw_ref", kDeg, "gnc.yaw_ref (desired)", Dashed(1)}}}}});

  const std::vector<std::string> nozzles = LoggedNozzlePrefixes(r);
  Figure pistons{"pistons", "piston stroke against command", {}};
  for (const std::string& pre : nozzles) {
    if (nozzles.size() == 1) {
      for (int i = 1; i <= 2; ++i) {
        const std::string p = pre + "piston" + std::to_string(i);
        pistons.panels.push_back(
            {p, "stroke (mm)", {{p + ".pos", 1e3, p + ".pos", Solid(0)}, {p + ".cmd", 1e3, p + ".cmd", Dashed(1)}}});
      }
    } else {
      Panel panel{pre.substr(0, pre.size() - 1), "stroke (mm)", {}};
      for (int i = 1; i <= 2; ++i) {
        const std::string p = pre + "piston" + std::to_string(i);
        panel.curves.push_back({p + ".pos", 1e3, p + ".pos", Solid(2 * (i - 1))});
        panel.curves.push_back({p + ".cmd", 1e3, p + ".cmd", Dashed(2 * (i - 1) + 1)});
      }
      pistons.panels.push_back(panel);
    }
  }
  figs.push_back(pistons);

  Panel alpha{"angle of attack", "angle (deg)", {{"aero.alpha", kDeg, "aero.alpha (whole vehicle)", "lw 3 lc rgb '#000000' dt 3"}}};
  Panel beta{"sideslip", "angle (deg)", {{"aero.beta", kDeg, "aero.beta (whole vehicle)", "lw 3 lc rgb '#000000' dt 3"}}};
  for (std::size_t k = 0; k < opt.slices.size(); ++k) {
    const PlottedSlice& s = opt.slices[k];
    alpha.curves.push_back({s.name + ".alpha_local", kDeg, s.name + ".alpha_local (station " + Station(s.station_m) + ")", Solid(k)});
    beta.curves.push_back({s.name + ".beta_local", kDeg, s.name + ".beta_local (station " + Station(s.station_m) + ")", Solid(k)});
  }
  figs.push_back({"alpha_local", "local angles of attack along the vehicle", {alpha, beta}});

  Panel axial{"hinge force of the LV on the nozzle at the pivot, axial (x_B)", "force (kN)", {}};
  Panel lateral{"hinge force, lateral (y_B, z_B)", "force (kN)", {}};
  Panel torque{"hinge torque of the LV on the nozzle about the pivot (B axes)", "torque (kN m)", {}};
  std::size_t k = 0;
  for (const std::string& pre : nozzles) {
    axial.curves.push_back({pre + "nozzle.hinge_force.x", 1e-3, "", Solid(k)});
    for (const char* axis : {"y", "z"}) {
      lateral.curves.push_back({pre + "nozzle.hinge_force." + axis, 1e-3, "", Solid(k + 1)});
      torque.curves.push_back({pre + "nozzle.hinge_torque." + axis, 1e-3, "", Solid(k + 1)});
      ++k;
    }
    torque.curves.push_back({pre + "nozzle.hinge_torque.x", 1e-3, "", Dashed(k + 1)});
    ++k;
  }
  figs.push_back({"hinge", "hinge constraint loads", {axial, lateral, torque}});

  Panel modes{"modal coordinates", "eta (sqrt(kg) m)", {}};
  for (const std::string& n : r.signal_names)
    if (n.rfind("mode.", 0) == 0 && n.size() > 4 && n.compare(n.size() - 4, 4, ".eta") == 0)
      modes.curves.push_back({n, 1.0, "", modes.curves.size() % 2 ? Dashed(modes.curves.size())
                                                                      : Solid(modes.curves.size())});
  figs.push_back({"modes", "bending modes", {modes}});

  for (Figure& f : figs) {
    for (Panel& p : f.panels) p = Logged(r, p);
    std::erase_if(f.panels, [](const Panel& p) { return p.curves.empty(); });
  }
  std::erase_if(figs, [](const Figure& f) { return f.panels.empty(); });
  return figs;
}

std::string Body(const SimulationResult& r, const Figure& f) {
  std::ostringstream gp;
  // Fixed margins (characters) so the panels of a figure share their x axis.
  gp << "set datafile separator ','\nset grid\nset key outside right top noenhanced\n"
        "set lmargin 12\nset rmargin 44\nset xlabel 'flight time (s)'\n";
  if (f.panels.size() > 1)
    gp << "set multiplot layout " << f.panels.size() << ",1 title " << GnuplotQuote(f.title) << "\n";
  for (const Panel& p : f.panels) {
    gp << "set title " << GnuplotQuote(f.panels.size() > 1 ? p.title : f.title + ": " + p.title) << "\n"
       << "set ylabel " << GnuplotQuote(p.ylabel) << "\nplot ";
    for (std::size_t i = 0; i < p.curves.size(); ++i) {
      const Curve& c = p.curves[i];
      const int col = r.column(c.signal) + 2;  // column 1 is the time
      gp << (i ? ", \\\n     " : "") << "datafile every ::1 using 1:($" << col << "*" << c.scale
         << ") with lines " << c.style << " title " << GnuplotQuote(c.title.empty() ? c.signal : c.title);
    }
    gp << "\n";
  }
  if (f.panels.size() > 1) gp << "unset multiplot\n";
  return gp.str();
}

}  // namespace

std::vector<PlottedSlice> SpreadSlices(const std::vector<PlottedSlice>& all, int count) {
  std::vector<PlottedSlice> sorted = all;
  std::stable_sort(sorted.begin(), sorted.end(),
                   [](const PlottedSlice& a, const PlottedSlice& b) { return a.station_m < b.station_m; });
  if (count <= 0) return {};
  if (static_cast<int>(sorted.size()) <= count) return sorted;
  std::vector<PlottedSlice> out;
  const double last = static_cast<double>(sorted.size() - 1);
  for (int k = 0; k < count; ++k) {
    const auto i = static_cast<std::size_t>(std::lround(last * k / (count - 1)));
    out.push_back(sorted[i]);
  }
  return out;
}

PlotResult PlotSimulation(const SimulationResult& r, const std::filesystem::path& dir,
                          const SimulationPlotOptions& options) {
  const std::filesystem::path abs = std::filesystem::absolute(dir);
  PlotResult result;
  // One warning, not one per figure, without gnuplot (the script is still written).
  const bool can_draw = !options.plot.gnuplot.empty() || FindGnuplot().has_value();
  if (!can_draw) result.warnings.push_back(GnuplotMissingWarning());
  std::string script = "# Redraws lvlin simulate's figures: cd into this folder, then gnuplot plots.gp\n"
                       "datafile = 'signals.csv'\n";
  for (const Figure& f : Figures(r, options)) {
    const std::string body = Body(r, f);
    if (can_draw)
      result.Append(RunGnuplotScript("datafile = " + GnuplotQuote((abs / "signals.csv").string()) + "\n", body,
                                     abs / f.stem, options.plot));
    script += GnuplotScriptText("", body, f.stem, options.plot);
  }
  std::ofstream out(dir / "plots.gp");
  out << script;
  if (!out) throw std::runtime_error((dir / "plots.gp").string() + ": write failed");
  return result;
}

}  // namespace lvlin
