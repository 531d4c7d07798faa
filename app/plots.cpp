#include "app/plots.h"

#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <csignal>
#include <cstdlib>
#include <fstream>
#include <gnuplot-iostream.h>
#include <iomanip>
#include <limits>
#include <set>
#include <sstream>
#include <stdexcept>
#include <system_error>

namespace lvlin {

void PlotResult::Append(const PlotResult& other) {
  files.insert(files.end(), other.files.begin(), other.files.end());
  warnings.insert(warnings.end(), other.warnings.begin(), other.warnings.end());
}

std::optional<std::filesystem::path> FindGnuplot() {
  const char* path = std::getenv("PATH");
  if (!path) return std::nullopt;
  std::string_view rest(path);
  while (true) {
    const auto colon = rest.find(':');
    std::string dir(rest.substr(0, colon));
    if (dir.empty()) dir = ".";
    const std::filesystem::path candidate = std::filesystem::path(dir) / "gnuplot";
    std::error_code ec;
    if (std::filesystem::is_regular_file(candidate, ec) &&
        ::access(candidate.c_str(), X_OK) == 0)
      return candidate;
    if (colon == std::string_view::npos) break;
    rest.remove_prefix(colon + 1);
  }
  return std::nullopt;
}

std::string GnuplotMissingWarning() {
  return "gnuplot not found on PATH: plots skipped (the numbers in report.json and report.md "
         "are complete; install gnuplot-nox or pass --no-plots)";
}

namespace {

// ---- text helpers ---------------------------------------------------------

/// A POSIX shell word: 'text' with every ' written as '\''.
std::string ShellQuote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

/// A gnuplot single-quoted string: no escapes, '' stands for '.
std::string GpQuote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("''") : std::string(1, c);
  return out + "'";
}

std::string Fixed(double v, int digits) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(digits) << v;
  return s.str();
}

/// Frequencies in a label: 3 significant digits, no exponent above 0.001 Hz.
std::string FormatHz(double f) {
  std::ostringstream s;
  if (f == 0.0) return "0 Hz";
  s << std::setprecision(3) << f << " Hz";
  return s.str();
}

std::string CurveLabel(const BodeCurve& c) { return c.input + " -> " + c.output; }

/// Tick step for an angle axis spanning `range_deg`: 45 * 2^k, at most ~10 ticks.
double AngleTickStep(double range_deg) {
  double step = 45.0;
  while (range_deg / step > 10.0) step *= 2.0;
  return step;
}

/// Writes a gnuplot datablock "$name << EOD ... EOD" of rows.
void DataBlock(std::ostringstream& s, const std::string& name,
               const std::vector<std::vector<double>>& rows) {
  s << "$" << name << " << EOD\n";
  s << std::setprecision(10);
  for (const auto& row : rows) {
    if (row.empty()) {  // blank line: separates line segments
      s << "\n";
      continue;
    }
    for (std::size_t i = 0; i < row.size(); ++i) s << (i ? " " : "") << row[i];
    s << "\n";
  }
  s << "EOD\n";
}

/// Ignores SIGPIPE while alive, so a gnuplot that exits early (on an error in
/// the script) makes writes fail instead of killing lvlin.
class SigpipeGuard {
 public:
  SigpipeGuard() { previous_ = std::signal(SIGPIPE, SIG_IGN); }
  ~SigpipeGuard() { std::signal(SIGPIPE, previous_); }
  SigpipeGuard(const SigpipeGuard&) = delete;
  SigpipeGuard& operator=(const SigpipeGuard&) = delete;

 private:
  void (*previous_)(int);
};

/// Runs `body` (a gnuplot script without terminal or output) once per chosen
/// format, writing <stem>.png / <stem>.svg. Returns after gnuplot has exited.
PlotResult RunGnuplot(const std::string& data, const std::string& body,
                      const std::filesystem::path& stem, const PlotOptions& opt) {
  if (stem.empty() || stem.filename().empty())
    throw std::invalid_argument("plot file stem must name a file");
  PlotResult result;
  std::filesystem::path exe;
  if (!opt.gnuplot.empty()) {
    exe = opt.gnuplot;
  } else if (auto found = FindGnuplot()) {
    exe = *found;
  } else {
    result.warnings.push_back(GnuplotMissingWarning());
    return result;
  }
  std::error_code ec;
  if (!std::filesystem::is_directory(stem.parent_path().empty() ? "." : stem.parent_path(), ec)) {
    result.warnings.push_back("plot folder " + stem.parent_path().string() +
                              " does not exist: " + stem.filename().string() + " skipped");
    return result;
  }

  struct Target {
    std::filesystem::path file;
    std::string terminal;
  };
  std::vector<Target> targets;
  const std::string size = " size " + std::to_string(opt.width_px) + "," +
                           std::to_string(opt.height_px);
  if (opt.png)
    targets.push_back({std::filesystem::path(stem.string() + ".png"),
                       "pngcairo" + size + " noenhanced font 'DejaVu Sans,11' linewidth 1"});
  if (opt.svg)
    targets.push_back({std::filesystem::path(stem.string() + ".svg"),
                       "svg" + size + " noenhanced font 'DejaVu Sans,11' background '#ffffff'"});
  if (targets.empty()) return result;

  std::ostringstream script;
  script << "set encoding utf8\n" << data;
  for (const auto& t : targets) {
    std::filesystem::remove(t.file, ec);
    script << "reset\nset terminal " << t.terminal << "\nset output "
           << GpQuote(t.file.string()) << "\n"
           << body << "unset output\n";
  }

  // gnuplot's messages go to a log next to the plots, read and removed after.
  const std::filesystem::path log(stem.string() + ".gnuplot.log");
  const std::string command = ShellQuote(exe.string()) + " 2>" + ShellQuote(log.string()) +
                              " || echo \"gnuplot exit status $?\" >>" + ShellQuote(log.string());
  try {
    SigpipeGuard guard;
    Gnuplot gp(command);
    gp << script.str();
    gp.flush();
    // ~Gnuplot flushes and pcloses: waits for gnuplot to finish the files.
  } catch (const std::exception& e) {
    result.warnings.push_back("gnuplot could not be run for " + stem.filename().string() + ": " +
                              e.what());
  }

  std::ifstream in(log);
  std::string line, messages;
  while (std::getline(in, line))
    if (!line.empty()) messages += (messages.empty() ? "" : "; ") + line;
  in.close();
  std::filesystem::remove(log, ec);
  if (!messages.empty())
    result.warnings.push_back("gnuplot, plotting " + stem.filename().string() + ": " + messages);

  for (const auto& t : targets) {
    if (std::filesystem::is_regular_file(t.file, ec) && std::filesystem::file_size(t.file, ec) > 0)
      result.files.push_back(t.file);
    else
      result.warnings.push_back("gnuplot did not write " + t.file.string());
  }
  return result;
}

bool Finite(double v) { return std::isfinite(v); }

/// Line k of a multi-curve figure: six dark, distinct colours, odd curves
/// dashed, so coinciding curves remain visible.
std::string LineStyle(std::size_t k) {
  static const char* kColours[] = {"#1f77b4", "#d62728", "#2ca02c",
                                   "#9467bd", "#ff7f0e", "#17becf"};
  return std::string("lw 2 lc rgb '") + kColours[k % 6] + "' dt " + (k % 2 ? "2" : "1");
}

/// Phase of `c` at `freq_hz`, linear in log frequency between grid points,
/// clamped to the ends of the grid. NaN if the curve has no finite phase.
double PhaseAt(const BodeCurve& c, double freq_hz) {
  const auto& f = c.freq_hz;
  const auto& p = c.phase_deg;
  const std::size_t n = std::min(f.size(), p.size());
  if (n == 0) return std::numeric_limits<double>::quiet_NaN();
  if (!(freq_hz > f[0])) return p[0];
  if (freq_hz >= f[n - 1]) return p[n - 1];
  const auto it = std::upper_bound(f.begin(), f.begin() + static_cast<long>(n), freq_hz);
  const std::size_t hi = static_cast<std::size_t>(it - f.begin());
  const std::size_t lo = hi - 1;
  const double t = std::log(freq_hz / f[lo]) / std::log(f[hi] / f[lo]);
  return p[lo] + t * (p[hi] - p[lo]);
}

/// The angle congruent to `angle_deg` modulo 360 nearest to `near_deg`.
double NearestBranch(double angle_deg, double near_deg) {
  return angle_deg + 360.0 * std::round((near_deg - angle_deg) / 360.0);
}

}  // namespace

PlotResult RunGnuplotScript(const std::string& data, const std::string& body, const std::filesystem::path& stem,
                            const PlotOptions& options) {
  return RunGnuplot(data, body, stem, options);
}

std::string GnuplotQuote(const std::string& s) { return GpQuote(s); }

// ---- Bode -----------------------------------------------------------------

PlotResult PlotBode(const std::vector<BodeCurve>& curves, const std::string& title,
                    const std::filesystem::path& stem, const PlotOptions& options) {
  PlotResult result;
  std::ostringstream data;
  std::vector<std::pair<std::string, std::string>> drawn;  // (block, label)
  std::vector<std::string> zero_labels;
  double fmin = std::numeric_limits<double>::infinity(), fmax = 0.0;
  double pmin = std::numeric_limits<double>::infinity();
  double pmax = -std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < curves.size(); ++k) {
    const BodeCurve& c = curves[k];
    std::vector<std::vector<double>> rows;
    const std::size_t n = std::min({c.freq_hz.size(), c.mag_db.size(), c.phase_deg.size()});
    for (std::size_t i = 0; i < n; ++i) {
      if (!(Finite(c.freq_hz[i]) && c.freq_hz[i] > 0 && Finite(c.mag_db[i]) &&
            Finite(c.phase_deg[i])))
        continue;
      rows.push_back({c.freq_hz[i], c.mag_db[i], c.phase_deg[i]});
      fmin = std::min(fmin, c.freq_hz[i]);
      fmax = std::max(fmax, c.freq_hz[i]);
      pmin = std::min(pmin, c.phase_deg[i]);
      pmax = std::max(pmax, c.phase_deg[i]);
    }
    if (rows.empty()) {  // e.g. a structurally zero pair: -inf dB everywhere
      zero_labels.push_back(CurveLabel(c) + ": no finite gain (zero), not drawn");
      continue;
    }
    const std::string block = "bode" + std::to_string(k);
    DataBlock(data, block, rows);
    drawn.emplace_back(block, CurveLabel(c));
  }
  if (drawn.empty()) {
    result.warnings.push_back("Bode " + stem.filename().string() +
                              ": no curve with a finite point, not drawn");
    return result;
  }
  if (!(fmax > fmin)) fmax = fmin * 10.0;

  std::ostringstream body;
  body << "set multiplot title " << GpQuote(title) << " font ',13'\n"
       << "set logscale x\nset format x '%g'\n"
       << "set xrange [" << fmin << ":" << fmax << "]\n"
       << "set grid xtics mxtics ytics lc rgb '#c8c8c8'\n"
       << "set lmargin at screen 0.09\nset rmargin at screen 0.70\n"
       << "set key outside right top noenhanced box spacing 1.3\n"
       << "set tmargin at screen 0.91\nset bmargin at screen 0.53\n"
       << "set ylabel 'Magnitude (dB)'\nunset xlabel\n";
  auto plot = [&](int column) {
    body << "plot ";
    for (std::size_t k = 0; k < drawn.size(); ++k)
      body << (k ? ", \\\n     " : "") << "$" << drawn[k].first << " using 1:" << column
           << " with lines " << LineStyle(k) << " title "
           << (column == 2 ? GpQuote(drawn[k].second) : std::string("''"));
    if (column == 2)
      for (const auto& z : zero_labels)
        body << ", \\\n     keyentry with lines lw 2 dt 3 lc rgb '#b0b0b0' title " << GpQuote(z);
    body << "\n";
  };
  plot(2);
  body << "set tmargin at screen 0.47\nset bmargin at screen 0.08\n"
       << "set ylabel 'Phase (deg)'\nset xlabel 'Frequency (Hz)'\nunset key\n"
       << "set ytics " << AngleTickStep(pmax - pmin) << "\n";
  plot(3);
  body << "unset multiplot\n";
  result.Append(RunGnuplot(data.str(), body.str(), stem, options));
  return result;
}

// ---- Nichols --------------------------------------------------------------

PlotResult PlotNichols(const BodeCurve& loop, const LoopMargins& margins, const std::string& title,
                       const std::filesystem::path& stem, const PlotOptions& options,
                       const std::vector<NicholsZone>& zones,
                       const std::vector<NicholsMark>& marks_in) {
  PlotResult result;
  constexpr double kInf = std::numeric_limits<double>::infinity();
  std::vector<std::vector<double>> rows;
  double xmin = kInf, xmax = -kInf, ymin = kInf, ymax = -kInf;
  const std::size_t n =
      std::min({loop.freq_hz.size(), loop.mag_db.size(), loop.phase_deg.size()});
  for (std::size_t i = 0; i < n; ++i) {
    if (!(Finite(loop.mag_db[i]) && Finite(loop.phase_deg[i]))) continue;
    rows.push_back({loop.phase_deg[i], loop.mag_db[i], loop.freq_hz[i]});
  }
  if (rows.empty()) {
    result.warnings.push_back("Nichols " + stem.filename().string() + ": loop " +
                              CurveLabel(loop) + " has no finite point, not drawn");
    return result;
  }
  // Gain axis: the curve within [-80, 80] dB plus every crossing mark.
  for (const auto& r : rows) {
    ymin = std::min(ymin, r[1]);
    ymax = std::max(ymax, r[1]);
  }
  ymin = std::max(ymin, -80.0);
  ymax = std::min(ymax, 80.0);
  for (const auto& r : rows)
    if (r[1] >= ymin && r[1] <= ymax) {
      xmin = std::min(xmin, r[0]);
      xmax = std::max(xmax, r[0]);
    }
  if (!(xmax >= xmin)) xmin = xmax = rows.front()[0];
  const double mean_phase = 0.5 * (xmin + xmax);

  // Crossing marks.
  std::vector<std::vector<double>> gc_rows, pc_rows;
  // Gain-crossover labels below the 0 dB line, on three staggered rows (a
  // flexible loop has several crossings within a few tens of degrees);
  // phase-crossover labels alternately above and below their mark.
  struct Mark {
    std::string text;
    double x, y, dy_char;
  };
  std::vector<Mark> marks;
  int phase_marks = 0, gain_marks = 0;
  auto add_label = [&](const std::string& text, double x, double y, bool gain_crossover) {
    const double dy = gain_crossover ? -1.3 * (1 + gain_marks++ % 3) : (phase_marks++ % 2 ? -1.3 : 1.0);
    marks.push_back({text, x, y, dy});
  };
  for (const auto& g : margins.gain_crossovers) {
    double near = PhaseAt(loop, g.freq_hz);
    if (!Finite(near)) near = mean_phase;
    const double x = NearestBranch(g.phase_margin_deg - 180.0, near);
    gc_rows.push_back({x, 0.0});
    std::string text = "PM " + Fixed(g.phase_margin_deg, 1) + " deg";
    if (Finite(g.delay_margin_s)) text += ", DM " + Fixed(g.delay_margin_s, 3) + " s";
    add_label(text + " @ " + FormatHz(g.freq_hz), x, 0.0, true);
    xmin = std::min(xmin, x);
    xmax = std::max(xmax, x);
  }
  for (const auto& p : margins.phase_crossovers) {
    double near = p.freq_hz > 0 ? PhaseAt(loop, p.freq_hz) : loop.phase_deg.front();
    if (!Finite(near)) near = mean_phase;
    const double x = NearestBranch(-180.0, near);
    const double y = Finite(p.gain_margin_db) ? -p.gain_margin_db : 0.0;
    pc_rows.push_back({x, y});
    add_label("GM " + Fixed(p.gain_margin_db, 2) + " dB @ " + FormatHz(p.freq_hz), x, y, false);
    xmin = std::min(xmin, x);
    xmax = std::max(xmax, x);
    ymin = std::min(ymin, y);
    ymax = std::max(ymax, y);
  }
  std::vector<std::vector<double>> mode_rows;
  for (const auto& m : marks_in) {
    if (!(Finite(m.phase_deg) && Finite(m.gain_db))) continue;
    double near = PhaseAt(loop, m.freq_hz);
    if (!Finite(near)) near = mean_phase;
    const double x = NearestBranch(m.phase_deg, near);
    mode_rows.push_back({x, m.gain_db});
    marks.push_back({m.label, x, m.gain_db, 1.0});
    xmin = std::min(xmin, x);
    xmax = std::max(xmax, x);
    ymin = std::min(ymin, m.gain_db);
    ymax = std::max(ymax, m.gain_db);
  }
  ymin = std::min(ymin, 0.0);
  ymax = std::max(ymax, 0.0);
  // Critical points -180 + k*360 within the phase range (at least one).
  std::vector<std::vector<double>> crit_rows;
  for (double c = NearestBranch(-180.0, xmin); c <= xmax + 1e-9; c += 360.0)
    if (c >= xmin - 1e-9) crit_rows.push_back({c, 0.0});
  if (crit_rows.empty()) crit_rows.push_back({NearestBranch(-180.0, mean_phase), 0.0});
  for (const auto& c : crit_rows) {
    xmin = std::min(xmin, c[0]);
    xmax = std::max(xmax, c[0]);
  }
  const double xpad = std::max(20.0, 0.08 * (xmax - xmin));
  const double ypad = std::max(5.0, 0.08 * (ymax - ymin));
  // Labels beside their marks, towards the middle of the chart so they stay
  // inside it, alternately above and below the mark.
  std::ostringstream labels;
  int label_id = 1;
  for (std::size_t k = 0; k < marks.size(); ++k) {
    const bool right_half = marks[k].x > 0.5 * (xmin + xmax);
    labels << "set label " << label_id++ << " " << GpQuote(marks[k].text) << " at " << marks[k].x
           << "," << marks[k].y << (right_half ? " right offset char -1.2" : " left offset char 1.2")
           << ", char " << marks[k].dy_char << " front textcolor rgb '#202020'\n";
  }

  // Frequency marks at every decade inside the curve.
  std::vector<std::vector<double>> decade_rows;
  std::ostringstream decade_labels;
  if (!loop.freq_hz.empty()) {
    for (int e = -4; e <= 5; ++e) {
      const double f = std::pow(10.0, e);
      if (f < loop.freq_hz.front() || f > loop.freq_hz.back()) continue;
      const auto it = std::lower_bound(loop.freq_hz.begin(), loop.freq_hz.end(), f);
      const std::size_t i = static_cast<std::size_t>(it - loop.freq_hz.begin());
      if (i >= n || !Finite(loop.mag_db[i]) || !Finite(loop.phase_deg[i])) continue;
      if (loop.mag_db[i] < ymin || loop.mag_db[i] > ymax) continue;
      decade_rows.push_back({loop.phase_deg[i], loop.mag_db[i]});
      decade_labels << "set label " << label_id++ << " " << GpQuote(FormatHz(f)) << " at "
                    << loop.phase_deg[i] << "," << loop.mag_db[i]
                    << " right offset char -0.8, char 0 font ',9' textcolor rgb '#606060'\n";
    }
  }

  std::ostringstream data;
  DataBlock(data, "loop", rows);
  DataBlock(data, "crit", crit_rows);
  if (!gc_rows.empty()) DataBlock(data, "gc", gc_rows);
  if (!pc_rows.empty()) DataBlock(data, "pc", pc_rows);
  if (!decade_rows.empty()) DataBlock(data, "dec", decade_rows);
  if (!mode_rows.empty()) DataBlock(data, "modes", mode_rows);

  // Exclusion zones around every critical point on the chart, behind the curve.
  std::ostringstream zone_objects;
  {
    static const char* const kZoneColours[] = {"#fdae61", "#abd9e9", "#d9d9d9"};
    int object_id = 1;
    const double y_lo = ymin - ypad, y_hi = ymax + ypad;
    for (std::size_t z = 0; z < zones.size(); ++z) {
      const NicholsZone& zone = zones[z];
      const double g_lo = std::max(zone.gain_min_db, y_lo);
      const double g_hi = std::min(zone.gain_max_db, y_hi);
      if (!(g_hi > g_lo) || !(zone.phase_max_deg > zone.phase_min_deg)) continue;
      bool labelled = false;
      for (const auto& c : crit_rows) {
        const double shift = c[0] + 180.0;
        zone_objects << "set object " << object_id++ << " rect from " << zone.phase_min_deg + shift
                     << "," << g_lo << " to " << zone.phase_max_deg + shift << "," << g_hi
                     << " back fc rgb '" << kZoneColours[std::min<std::size_t>(z, 2)]
                     << "' fs transparent solid 0.35 border lc rgb '#808080'\n";
        if (!labelled) {
          zone_objects << "set label " << label_id++ << " " << GpQuote(zone.label + " zone")
                       << " at " << zone.phase_min_deg + shift << "," << g_hi
                       << " left offset char 0.3, char -0.8 front font ',9' textcolor rgb '#404040'\n";
          labelled = true;
        }
      }
    }
  }

  std::string verdict = margins.closed_loop_stable ? "closed loop stable" : "closed loop UNSTABLE";
  verdict += " (" + std::to_string(margins.closed_loop_unstable_poles) +
             " closed-loop and " + std::to_string(margins.open_loop_unstable_poles) +
             " open-loop unstable poles)";
  if (!margins.nyquist_consistent) verdict += "; Nyquist count INCONSISTENT";

  std::ostringstream body;
  body << "set title " << GpQuote(title) << " font ',13'\n"
       << "set xlabel 'Open-loop phase (deg)'\nset ylabel 'Open-loop gain (dB)'\n"
       << "set grid lc rgb '#c8c8c8'\n"
       << "set xrange [" << xmin - xpad << ":" << xmax + xpad << "]\n"
       << "set yrange [" << ymin - ypad << ":" << ymax + ypad << "]\n"
       << "set xtics " << AngleTickStep(xmax - xmin + 2 * xpad) << "\n"
       << "set xzeroaxis lt -1 lc rgb '#909090'\n"
       << "set key outside below horizontal noenhanced spacing 1.3\n"
       << "set label " << label_id++ << " " << GpQuote(verdict)
       << " at graph 0.01, graph 0.97 left front\n"
       << zone_objects.str() << labels.str() << decade_labels.str()
       << "plot $loop using 1:2 with lines lw 2 lt 1 title "
       << GpQuote("L: " + CurveLabel(loop));
  body << ", \\\n  $crit using 1:2 with points pt 1 ps 3 lw 3 lc rgb 'black' title "
       << GpQuote("critical point (-180 + k*360 deg, 0 dB)");
  if (!gc_rows.empty())
    body << ", \\\n  $gc using 1:2 with points pt 7 ps 1.6 lc rgb '#1a9641' title "
         << GpQuote("gain crossover (|L| = 1)");
  if (!pc_rows.empty())
    body << ", \\\n  $pc using 1:2 with points pt 5 ps 1.6 lc rgb '#d7191c' title "
         << GpQuote("phase crossover (phase = -180 + k*360 deg)");
  if (!decade_rows.empty())
    body << ", \\\n  $dec using 1:2 with points pt 6 ps 0.8 lc rgb '#606060' notitle";
  if (!mode_rows.empty())
    body << ", \\\n  $modes using 1:2 with points pt 9 ps 1.6 lc rgb '#7b3294' title "
         << GpQuote("bending-mode peak");
  body << "\n";
  result.Append(RunGnuplot(data.str(), body.str(), stem, options));
  return result;
}

// ---- Pole map -------------------------------------------------------------

PlotResult PlotPoleMap(const std::vector<EigenEntry>& eigen, const std::string& title,
                       const std::filesystem::path& stem, const PlotOptions& options) {
  PlotResult result;
  std::vector<std::vector<double>> stable, unstable;
  double re_min = 0.0, re_max = 0.0, im_max = 0.0;
  for (const auto& e : eigen) {
    const double re = e.value.real(), im = e.value.imag();
    if (!(Finite(re) && Finite(im))) continue;
    (e.stable ? stable : unstable).push_back({re, im});
    re_min = std::min(re_min, re);
    re_max = std::max(re_max, re);
    im_max = std::max(im_max, std::abs(im));
  }
  if (stable.empty() && unstable.empty()) {
    result.warnings.push_back("pole map " + stem.filename().string() + ": no finite eigenvalue");
    return result;
  }
  double span = std::max({re_max - re_min, 2.0 * im_max, 1e-3});
  const double pad = 0.08 * span;
  const double x0 = re_min - pad, x1 = re_max + pad;
  const double y1 = std::max(im_max + pad, 0.25 * (x1 - x0));

  // Rays of constant damping ratio zeta: s = r(-zeta +- j sqrt(1 - zeta^2)).
  std::vector<std::vector<double>> rays;
  std::ostringstream labels;
  int label_id = 1;
  const double r_far = 4.0 * std::hypot(std::max(-x0, x1), y1);
  for (double zeta : {0.1, 0.3, 0.5, 0.7, 0.9}) {
    const double c = -zeta, s = std::sqrt(1.0 - zeta * zeta);
    rays.push_back({0.0, 0.0});
    rays.push_back({r_far * c, r_far * s});
    rays.push_back({});
    rays.push_back({0.0, 0.0});
    rays.push_back({r_far * c, -r_far * s});
    rays.push_back({});
    // Label where the upper ray leaves the plotted box, pulled slightly in.
    const double r_box = std::min(x0 < 0 ? x0 / c : r_far, y1 / s);
    labels << "set label " << label_id++ << " " << GpQuote("ζ = " + Fixed(zeta, 1)) << " at "
           << 0.85 * r_box * c << "," << 0.85 * r_box * s
           << " center font ',9' textcolor rgb '#808080' front\n";
  }
  std::ostringstream data;
  DataBlock(data, "rays", rays);
  if (!stable.empty()) DataBlock(data, "stable", stable);
  if (!unstable.empty()) DataBlock(data, "unstable", unstable);

  std::ostringstream body;
  body << "set title " << GpQuote(title) << " font ',13'\n"
       << "set xlabel 'Real part (rad/s)'\nset ylabel 'Imaginary part (rad/s)'\n"
       << "set grid lc rgb '#e0e0e0'\n"
       << "set xrange [" << x0 << ":" << x1 << "]\nset yrange [" << -y1 << ":" << y1 << "]\n"
       << "set xzeroaxis lt -1 lc rgb '#404040'\nset yzeroaxis lt -1 lc rgb '#404040'\n"
       << "set key outside below horizontal spacing 1.3\n"
       << labels.str()
       << "plot $rays using 1:2 with lines dt 2 lc rgb '#a0a0a0' title "
       << GpQuote("constant damping ratio ζ");
  if (!stable.empty())
    body << ", \\\n  $stable using 1:2 with points pt 2 ps 2 lw 2 lc rgb '#2c7bb6' title "
         << GpQuote("stable poles (" + std::to_string(stable.size()) + ")");
  if (!unstable.empty())
    body << ", \\\n  $unstable using 1:2 with points pt 2 ps 2.5 lw 3 lc rgb '#d7191c' title "
         << GpQuote("unstable poles (" + std::to_string(unstable.size()) + ")");
  body << "\n";
  result.Append(RunGnuplot(data.str(), body.str(), stem, options));
  return result;
}

// ---- The figures of a report -----------------------------------------------

namespace {
std::string FileSafe(const std::string& name) {
  std::string out;
  for (char c : name)
    out += (std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '_' || c == '-') ? c
                                                                                            : '_';
  return out.empty() ? std::string("_") : out;
}
}  // namespace

PlotResult PlotReport(const AnalysisReport& report, const std::filesystem::path& dir,
                      const PlotOptions& options) {
  PlotResult result;
  PlotOptions opt = options;
  if (opt.gnuplot.empty()) {
    const auto found = FindGnuplot();
    if (!found) {
      result.warnings.push_back(GnuplotMissingWarning());
      return result;
    }
    opt.gnuplot = found->string();
  }
  const std::string& named = report.model_file.empty() ? report.model.provenance.source
                                                       : report.model_file;
  const std::string model = std::filesystem::path(named).filename().string();
  const std::string suffix = model.empty() ? "" : " (" + model + ")";
  std::set<std::string> used;
  auto unique_stem = [&](std::string stem) {
    std::string s = stem;
    for (int k = 2; used.count(s); ++k) s = stem + "_" + std::to_string(k);
    used.insert(s);
    return dir / s;
  };

  // Bode: one figure per input, in order of first appearance, <= 6 curves.
  constexpr std::size_t kCurvesPerFigure = 6;
  std::vector<std::string> inputs;
  for (const auto& c : report.bode)
    if (std::find(inputs.begin(), inputs.end(), c.input) == inputs.end()) inputs.push_back(c.input);
  for (const auto& in : inputs) {
    std::vector<BodeCurve> group;
    for (const auto& c : report.bode)
      if (c.input == in) group.push_back(c);
    const std::size_t figures = (group.size() + kCurvesPerFigure - 1) / kCurvesPerFigure;
    for (std::size_t f = 0; f < figures; ++f) {
      const auto first = group.begin() + static_cast<long>(f * kCurvesPerFigure);
      const auto last = group.begin() + static_cast<long>(std::min(group.size(), (f + 1) * kCurvesPerFigure));
      std::string title = "Bode: from " + in + suffix;
      if (figures > 1) title += ", part " + std::to_string(f + 1) + " of " + std::to_string(figures);
      result.Append(PlotBode(std::vector<BodeCurve>(first, last), title,
                             unique_stem("bode_" + FileSafe(in) +
                                         (figures > 1 ? "_" + std::to_string(f + 1) : "")),
                             opt));
    }
  }
  for (const auto& loop : report.loops) {
    const std::string title = "Nichols: " + DescribeLoop(loop) + suffix;
    result.Append(PlotNichols(loop.loop_response, loop.margins, title,
                              unique_stem("nichols_" + FileSafe(loop.margins.input) + "_" +
                                          FileSafe(loop.margins.output)),
                              opt, loop.nichols_zones, loop.nichols_marks));
  }
  if (!report.eigen.empty())
    result.Append(PlotPoleMap(report.eigen, "Poles" + suffix, unique_stem("poles"), opt));
  return result;
}

}  // namespace lvlin
