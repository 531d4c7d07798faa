#include "app/plots.h"

#include "analysis/sensitivity.h"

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
#include <numbers>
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
  if (f >= 1000.0) s << std::fixed << std::setprecision(0);  // "1000 Hz", not "1e+03 Hz"
  else s << std::setprecision(3);
  s << f << " Hz";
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

/// One output of a figure: the file and the gnuplot terminal that writes it.
struct PlotTarget {
  std::filesystem::path file;
  std::string terminal;
};

/// <stem>.png and <stem>.svg as `opt` chooses them.
std::vector<PlotTarget> PlotTargets(const std::filesystem::path& stem, const PlotOptions& opt) {
  std::vector<PlotTarget> targets;
  const std::string size = " size " + std::to_string(opt.width_px) + "," +
                           std::to_string(opt.height_px);
  if (opt.png)
    targets.push_back({std::filesystem::path(stem.string() + ".png"),
                       "pngcairo" + size + " noenhanced font 'DejaVu Sans,11' linewidth 1"});
  if (opt.svg)
    targets.push_back({std::filesystem::path(stem.string() + ".svg"),
                       "svg" + size + " noenhanced font 'DejaVu Sans,11' background '#ffffff'"});
  return targets;
}

/// The whole script: `data`, then `body` once per target.
std::string GnuplotScriptFor(const std::string& data, const std::string& body,
                             const std::vector<PlotTarget>& targets) {
  std::ostringstream script;
  script << "set encoding utf8\n" << data;
  for (const auto& t : targets)
    script << "reset\nset terminal " << t.terminal << "\nset output "
           << GpQuote(t.file.string()) << "\n"
           << body << "unset output\n";
  return script.str();
}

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

  const std::vector<PlotTarget> targets = PlotTargets(stem, opt);
  if (targets.empty()) return result;
  for (const auto& t : targets) std::filesystem::remove(t.file, ec);
  const std::string script = GnuplotScriptFor(data, body, targets);

  // gnuplot's messages go to a log next to the plots, read and removed after.
  const std::filesystem::path log(stem.string() + ".gnuplot.log");
  const std::string command = ShellQuote(exe.string()) + " 2>" + ShellQuote(log.string()) +
                              " || echo \"gnuplot exit status $?\" >>" + ShellQuote(log.string());
  try {
    SigpipeGuard guard;
    Gnuplot gp(command);
    gp << script;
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

std::string GnuplotScriptText(const std::string& data, const std::string& body, const std::filesystem::path& stem,
                              const PlotOptions& options) {
  return GnuplotScriptFor(data, body, PlotTargets(stem, options));
}

// ---- Bode -----------------------------------------------------------------

PlotResult PlotBode(const std::vector<BodeCurve>& curves, const std::string& title,
                    const std::filesystem::path& stem, const PlotOptions& options,
                    const std::string& gain_unit) {
  PlotResult result;
  std::ostringstream data;
  std::vector<std::pair<std::string, std::string>> drawn;  // (block, label)
  std::vector<std::string> zero_labels;
  double fmin = std::numeric_limits<double>::infinity(), fmax = 0.0;
  double pmin = std::numeric_limits<double>::infinity();
  double pmax = -std::numeric_limits<double>::infinity();
  double gmin = std::numeric_limits<double>::infinity(), gmax = -gmin;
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
      gmin = std::min(gmin, c.mag_db[i]);
      gmax = std::max(gmax, c.mag_db[i]);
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
  // One pair: the title names it and the panels take the whole width; several
  // (all in `gain_unit`): a legend on the right.
  const bool legend = drawn.size() > 1 || !zero_labels.empty();

  std::ostringstream body;
  body << "set multiplot title " << GpQuote(title) << " font ',13'\n"
       << "set logscale x\nset format x '%g'\n"
       << "set xrange [" << fmin << ":" << fmax << "]\n"
       << "set grid xtics mxtics ytics lc rgb '#c8c8c8'\n"
       << "set lmargin at screen 0.09\nset rmargin at screen " << (legend ? "0.70" : "0.96") << "\n"
       << (legend ? "set key outside right top noenhanced box spacing 1.3\n" : "unset key\n")
       << "set tmargin at screen 0.91\nset bmargin at screen 0.53\n"
       << "set ylabel " << GpQuote(BodeGainLabel(gain_unit)) << "\nunset xlabel\n";
  if (gmax - gmin < 1e-6) body << "set yrange [" << gmin - 10.0 << ":" << gmax + 10.0 << "]\n";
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
  if (pmax - pmin < 1e-6)  // a constant phase (a static gain): a range gnuplot accepts
    body << "set yrange [" << pmin - 45.0 << ":" << pmax + 45.0 << "]\n";
  plot(3);
  body << "unset multiplot\n";
  result.Append(RunGnuplot(data.str(), body.str(), stem, options));
  return result;
}

std::string BodeGainLabel(const std::string& gain_unit) {
  return gain_unit.empty() ? std::string("Gain (dB)") : "Gain (dB re 1 " + gain_unit + ")";
}

std::string GainUnit(const std::string& output_unit, const std::string& input_unit) {
  if (output_unit.empty() || input_unit.empty()) return "";
  auto compound = [](const std::string& u) {
    return u.find_first_of("/*^ ") != std::string::npos ? "(" + u + ")" : u;
  };
  return (output_unit.find('/') != std::string::npos ? "(" + output_unit + ")" : output_unit) +
         "/" + compound(input_unit);
}


// ---- Nichols --------------------------------------------------------------

namespace {

/// Places text labels on a chart without overlaps: each label is tried at
/// candidate positions around its point (right, left, above, below, then
/// further out) and takes the one with the least overlap with labels
/// already placed, fixed obstacles, the curve and the chart's edge. Sizes
/// are estimated from the font (DejaVu Sans: about 0.62 em per character).
class LabelPlacer {
 public:
  struct Box {
    double x0, y0, x1, y1;  // pixels, y up
  };
  LabelPlacer(double width_px, double height_px, double l, double r, double b, double t,
              double x_lo, double x_hi, double y_lo, double y_hi)
      : w_(width_px), h_(height_px), l_(l), r_(r), b_(b), t_(t), x_lo_(x_lo), x_hi_(x_hi),
        y_lo_(y_lo), y_hi_(y_hi) {}
  double Px(double x) const { return w_ * (l_ + (x - x_lo_) / (x_hi_ - x_lo_) * (r_ - l_)); }
  double Py(double y) const { return h_ * (b_ + (y - y_lo_) / (y_hi_ - y_lo_) * (t_ - b_)); }
  double X(double px) const { return x_lo_ + (px / w_ - l_) / (r_ - l_) * (x_hi_ - x_lo_); }
  double Y(double py) const { return y_lo_ + (py / h_ - b_) / (t_ - b_) * (y_hi_ - y_lo_); }
  static double TextWidth(const std::string& text, double font_pt) {
    std::size_t chars = 0;
    for (unsigned char c : text) chars += (c & 0xC0) != 0x80;  // UTF-8 code points
    return 0.62 * font_pt * 4.0 / 3.0 * static_cast<double>(chars);
  }
  static double TextHeight(double font_pt) { return 1.25 * font_pt * 4.0 / 3.0; }
  /// A text placed by the caller (fixed position).
  void AddText(Box b) {
    placed_.push_back(b);
    texts_.push_back(b);
  }
  void AddCurve(const std::vector<std::vector<double>>& rows) {
    for (const auto& r : rows) curve_.push_back({Px(r[0]), Py(r[1])});
  }
  void AddPointObstacle(double x, double y, double radius_px) {
    placed_.push_back({Px(x) - radius_px, Py(y) - radius_px, Px(x) + radius_px, Py(y) + radius_px});
  }
  /// The box chosen for `text` near (x, y) (data units); the label goes at
  /// its left end, vertically centred.
  Box Place(const std::string& text, double x, double y, double font_pt) {
    const double tw = TextWidth(text, font_pt), th = TextHeight(font_pt);
    const double px = Px(x), py = Py(y), gap = 0.8 * th;
    std::vector<Box> candidates;
    for (int ring = 0; ring < 5; ++ring) {
      const double d = ring * 1.1 * th;
      for (double dy : {d, -d}) {
        candidates.push_back({px + gap, py + dy - th / 2, px + gap + tw, py + dy + th / 2});
        candidates.push_back({px - gap - tw, py + dy - th / 2, px - gap, py + dy + th / 2});
        if (ring == 0) break;
      }
      const double v = gap + d;
      candidates.push_back({px - tw / 2, py + v, px + tw / 2, py + v + th});
      candidates.push_back({px - tw / 2, py - v - th, px + tw / 2, py - v});
    }
    double best = std::numeric_limits<double>::infinity();
    Box chosen = candidates.front();
    for (std::size_t k = 0; k < candidates.size(); ++k) {
      const Box& c = candidates[k];
      double cost = 0.05 * static_cast<double>(k);  // prefer near, in order
      const double inside_x0 = w_ * l_ + 2, inside_x1 = w_ * r_ - 2;
      const double inside_y0 = h_ * b_ + 2, inside_y1 = h_ * t_ - 2;
      if (c.x0 < inside_x0 || c.x1 > inside_x1 || c.y0 < inside_y0 || c.y1 > inside_y1) cost += 1e6;
      const Box padded{c.x0 - 3, c.y0 - 2, c.x1 + 3, c.y1 + 2};  // keep a gap between texts
      for (const Box& o : placed_) cost += 100.0 * Overlap(padded, o);
      for (const auto& q : curve_)
        if (q.first > c.x0 && q.first < c.x1 && q.second > c.y0 && q.second < c.y1) cost += 20.0;
      if (cost < best) {
        best = cost;
        chosen = c;
      }
    }
    placed_.push_back(chosen);
    texts_.push_back(chosen);
    return chosen;
  }
  /// True if no two texts overlap.
  bool NoOverlaps() const {
    for (std::size_t i = 0; i < texts_.size(); ++i)
      for (std::size_t j = i + 1; j < texts_.size(); ++j)
        if (Overlap(texts_[i], texts_[j]) > 0.0) return false;
    return true;
  }

 private:
  static double Overlap(const Box& a, const Box& b) {
    const double dx = std::min(a.x1, b.x1) - std::max(a.x0, b.x0);
    const double dy = std::min(a.y1, b.y1) - std::max(a.y0, b.y0);
    return dx > 0 && dy > 0 ? dx * dy : 0.0;
  }
  double w_, h_, l_, r_, b_, t_, x_lo_, x_hi_, y_lo_, y_hi_;
  std::vector<Box> placed_, texts_;
  std::vector<std::pair<double, double>> curve_;
};

}  // namespace

// The steps of PlotNichols: its curve and marks (plot_steps), the ranges,
// then the script's parts (labels, zones, decade marks) in the order their
// labels are placed, each label kept clear of those placed before it.

namespace plot_steps {

NicholsMarkSet PlaceNicholsMarks(const BodeCurve& loop, const LoopMargins& margins,
                                 const std::vector<NicholsMark>& marks, double mean_phase_deg) {
  NicholsMarkSet set;
  for (const auto& g : margins.gain_crossovers) {
    double near = PhaseAt(loop, g.freq_hz);
    if (!Finite(near)) near = mean_phase_deg;
    const double x = NearestBranch(g.phase_margin_deg - 180.0, near);
    set.gain_crossovers.push_back({x, 0.0});
    std::string text = "PM " + Fixed(g.phase_margin_deg, 1) + " deg";
    if (Finite(g.delay_margin_s)) text += ", DM " + Fixed(g.delay_margin_s, 3) + " s";
    set.labels.push_back({text + " @ " + FormatHz(g.freq_hz), x, 0.0});
  }
  for (const auto& p : margins.phase_crossovers) {
    // The static crossover (f = 0) sits on the branch of the curve's first point.
    double near = p.freq_hz > 0 || loop.phase_deg.empty() ? PhaseAt(loop, p.freq_hz) : loop.phase_deg.front();
    if (!Finite(near)) near = mean_phase_deg;
    const double x = NearestBranch(-180.0, near);
    const double y = Finite(p.gain_margin_db) ? -p.gain_margin_db : 0.0;
    set.phase_crossovers.push_back({x, y});
    set.labels.push_back({"GM " + Fixed(p.gain_margin_db, 2) + " dB @ " + FormatHz(p.freq_hz), x, y});
  }
  for (const auto& m : marks) {
    if (!(Finite(m.phase_deg) && Finite(m.gain_db))) continue;
    double near = PhaseAt(loop, m.freq_hz);
    if (!Finite(near)) near = mean_phase_deg;
    const double x = NearestBranch(m.phase_deg, near);
    set.modes.push_back({x, m.gain_db});
    set.labels.push_back({m.label, x, m.gain_db});
  }
  return set;
}

NicholsGainAxis NicholsGainAxisFor(const std::vector<NicholsPoint>& marks) {
  double mark_lo = 0.0, mark_hi = 0.0;
  for (const auto& m : marks) {
    mark_lo = std::min(mark_lo, m.gain_db);
    mark_hi = std::max(mark_hi, m.gain_db);
  }
  NicholsGainAxis axis;
  axis.floor_db = std::min(-80.0, 10.0 * std::floor((mark_lo - 10.0) / 10.0));
  axis.ceil_db = std::max(80.0, 10.0 * std::ceil((mark_hi + 10.0) / 10.0));
  return axis;
}

NicholsCutCurve CutNicholsCurve(const std::vector<std::vector<double>>& rows, const NicholsGainAxis& axis) {
  NicholsCutCurve curve;
  if (rows.empty()) return curve;
  std::size_t first = 0, last = rows.size() - 1;
  while (first < last && rows[first][1] > axis.ceil_db && rows[first + 1][1] > axis.ceil_db) ++first;
  while (last > first && rows[last][1] < axis.floor_db && rows[last - 1][1] < axis.floor_db) --last;
  curve.cut_low_f = first > 0;
  curve.cut_high_f = last + 1 < rows.size();
  curve.rows.assign(rows.begin() + static_cast<long>(first), rows.begin() + static_cast<long>(last) + 1);
  return curve;
}

NicholsFrame NicholsFrameFor(const NicholsCutCurve& curve, const std::vector<NicholsPoint>& marks,
                             const NicholsGainAxis& axis, double mean_phase_deg) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  double xmin = kInf, xmax = -kInf, ymin = kInf, ymax = -kInf;
  for (const auto& r : curve.rows) {
    ymin = std::min(ymin, std::max(r[1], axis.floor_db));
    ymax = std::max(ymax, std::min(r[1], axis.ceil_db));
    xmin = std::min(xmin, r[0]);
    xmax = std::max(xmax, r[0]);
  }
  if (curve.cut_high_f) ymin = axis.floor_db;
  if (curve.cut_low_f) ymax = axis.ceil_db;
  for (const auto& m : marks) {
    xmin = std::min(xmin, m.phase_deg);
    xmax = std::max(xmax, m.phase_deg);
    ymin = std::min(ymin, m.gain_db);
    ymax = std::max(ymax, m.gain_db);
  }
  ymin = std::min(ymin, 0.0);
  ymax = std::max(ymax, 0.0);
  // Critical points -180 + k*360 within the phase range (at least one).
  NicholsFrame frame;
  for (double c = NearestBranch(-180.0, xmin); c <= xmax + 1e-9; c += 360.0)
    if (c >= xmin - 1e-9) frame.critical_points.push_back({c, 0.0});
  if (frame.critical_points.empty()) frame.critical_points.push_back({NearestBranch(-180.0, mean_phase_deg), 0.0});
  for (const auto& c : frame.critical_points) {
    xmin = std::min(xmin, c[0]);
    xmax = std::max(xmax, c[0]);
  }
  const double xpad = std::max(20.0, 0.08 * (xmax - xmin));
  const double ypad = std::max(5.0, 0.08 * (ymax - ymin));
  frame.x_lo = xmin - xpad;
  frame.x_hi = xmax + xpad;
  frame.y_lo = curve.cut_high_f ? axis.floor_db : ymin - ypad;
  frame.y_hi = curve.cut_low_f ? axis.ceil_db : ymax + ypad;
  return frame;
}

std::string NicholsVerdict(const LoopMargins& margins) {
  std::string verdict = margins.closed_loop_stable               ? "closed loop stable"
                        : margins.closed_loop_unstable_poles > 0 ? "closed loop UNSTABLE"
                                                                 : "closed loop marginal";
  verdict += " (" + std::to_string(margins.closed_loop_unstable_poles) + " closed-loop and " +
             std::to_string(margins.open_loop_unstable_poles) + " open-loop unstable poles";
  if (margins.closed_loop_imaginary_axis_poles > 0)
    verdict += "; " + std::to_string(margins.closed_loop_imaginary_axis_poles) +
               " closed-loop within round-off of the axis";
  verdict += ")";
  if (!margins.nyquist_consistent) verdict += "; Nyquist count INCONSISTENT";
  return verdict;
}

}  // namespace plot_steps

namespace {

using plot_steps::NicholsCutCurve;
using plot_steps::NicholsFrame;
using plot_steps::NicholsGainAxis;
using plot_steps::NicholsMarkSet;
using plot_steps::NicholsPoint;

/// The chart's box on the canvas (fractions of width and height), fixed so
/// labels can be placed in pixels.
struct ScreenBox {
  double l, r, b, t;
};
constexpr ScreenBox kNicholsBox{0.08, 0.97, 0.2, 0.89};

/// The loop's finite points as rows {phase deg, gain dB, frequency Hz}.
std::vector<std::vector<double>> NicholsRows(const BodeCurve& loop) {
  std::vector<std::vector<double>> rows;
  const std::size_t n = std::min({loop.freq_hz.size(), loop.mag_db.size(), loop.phase_deg.size()});
  for (std::size_t i = 0; i < n; ++i) {
    if (!(Finite(loop.mag_db[i]) && Finite(loop.phase_deg[i]))) continue;
    rows.push_back({loop.phase_deg[i], loop.mag_db[i], loop.freq_hz[i]});
  }
  return rows;
}

/// The mean phase of `rows` (deg): the branch for marks where the curve has
/// no phase of its own.
double MeanPhaseDeg(const std::vector<std::vector<double>>& rows) {
  double mean_phase = 0.0;
  for (const auto& r : rows) mean_phase += r[0] / static_cast<double>(rows.size());
  return mean_phase;
}

/// The label placer over the chart's box and ranges, with the curve and every
/// point mark (crossovers, modes, critical points; 9 px round) as obstacles.
LabelPlacer NicholsPlacer(const PlotOptions& options, const NicholsCutCurve& curve, const NicholsFrame& frame,
                          const NicholsMarkSet& marks) {
  LabelPlacer placer(options.width_px, options.height_px, kNicholsBox.l, kNicholsBox.r, kNicholsBox.b,
                     kNicholsBox.t, frame.x_lo, frame.x_hi, frame.y_lo, frame.y_hi);
  placer.AddCurve(curve.rows);
  for (const auto* set : {&marks.gain_crossovers, &marks.phase_crossovers, &marks.modes, &frame.critical_points})
    for (const auto& p : *set) placer.AddPointObstacle(p[0], p[1], 9.0);
  return placer;
}

/// The title, centred above the chart, and the verdict between the title and
/// the chart (never on it), as gnuplot labels numbered from `label_id`.
std::string NicholsHeaderLabels(const std::string& title, const std::string& verdict, int& label_id) {
  std::ostringstream labels;
  labels << "set label " << label_id++ << " " << GpQuote(title) << " at screen 0.5, screen 0.965 "
         << "center front font ',13'\n";
  labels << "set label " << label_id++ << " " << GpQuote(verdict) << " at screen " << kNicholsBox.l
         << ", screen " << kNicholsBox.t + 0.025 << " left front\n";
  return labels.str();
}

/// Exclusion zones around every critical point on the chart, behind the
/// curve (gnuplot rectangles clipped to the gain range; a zone empty there is
/// left out); the zone's name inside the top left corner of its first copy
/// that starts inside the phase range, its box kept clear of later labels.
std::string NicholsZoneObjects(const std::vector<NicholsZone>& zones, const NicholsFrame& frame, double height_px,
                               LabelPlacer& placer, int& label_id) {
  static const char* const kZoneColours[] = {"#fdae61", "#abd9e9", "#d9d9d9"};
  std::ostringstream zone_objects;
  int object_id = 1;
  for (std::size_t z = 0; z < zones.size(); ++z) {
    const NicholsZone& zone = zones[z];
    const double g_lo = std::max(zone.gain_min_db, frame.y_lo);
    const double g_hi = std::min(zone.gain_max_db, frame.y_hi);
    if (!(g_hi > g_lo) || !(zone.phase_max_deg > zone.phase_min_deg)) continue;
    bool labelled = false;
    for (const auto& c : frame.critical_points) {
      const double shift = c[0] + 180.0;
      zone_objects << "set object " << object_id++ << " rect from " << zone.phase_min_deg + shift << "," << g_lo
                   << " to " << zone.phase_max_deg + shift << "," << g_hi << " back fc rgb '"
                   << kZoneColours[std::min<std::size_t>(z, 2)]
                   << "' fs transparent solid 0.35 border lc rgb '#808080'\n";
      if (!labelled && zone.phase_min_deg + shift > frame.x_lo) {
        const std::string text = zone.label + " zone";
        const double px = placer.Px(zone.phase_min_deg + shift) + 3.0;
        const double py = std::min(placer.Py(g_hi), height_px * kNicholsBox.t) - 10.0;
        placer.AddText({px, py - 8.0, px + LabelPlacer::TextWidth(text, 9), py + 8.0});
        zone_objects << "set label " << label_id++ << " " << GpQuote(text) << " at " << placer.X(px) << ","
                     << placer.Y(py) << " left front font ',9' textcolor rgb '#404040'\n";
        labelled = true;
      }
    }
  }
  return zone_objects.str();
}

/// The margin and mode labels, placed one by one clear of each other; a thin
/// leader line joins a label pushed more than 22 px from its mark.
std::string NicholsMarkLabels(const std::vector<NicholsPoint>& marks, LabelPlacer& placer, int& label_id) {
  std::ostringstream labels;
  for (const auto& m : marks) {
    const LabelPlacer::Box box = placer.Place(m.text, m.phase_deg, m.gain_db, 11);
    labels << "set label " << label_id++ << " " << GpQuote(m.text) << " at " << placer.X(box.x0) << ","
           << placer.Y(0.5 * (box.y0 + box.y1)) << " left front textcolor rgb '#202020'\n";
    const double px = placer.Px(m.phase_deg), py = placer.Py(m.gain_db);
    const double qx = std::clamp(px, box.x0, box.x1), qy = std::clamp(py, box.y0, box.y1);
    if (std::hypot(qx - px, qy - py) > 22.0)
      labels << "set arrow from " << m.phase_deg << "," << m.gain_db << " to " << placer.X(qx) << ","
             << placer.Y(qy) << " nohead lw 0.8 lc rgb '#707070' front\n";
  }
  return labels.str();
}

/// A small grey label (font 9) placed near (x, y).
std::string SmallLabel(const std::string& text, double x, double y, LabelPlacer& placer, int& label_id) {
  const LabelPlacer::Box box = placer.Place(text, x, y, 9);
  std::ostringstream label;
  label << "set label " << label_id++ << " " << GpQuote(text) << " at " << placer.X(box.x0) << ","
        << placer.Y(0.5 * (box.y0 + box.y1)) << " left front font ',9' textcolor rgb '#606060'\n";
  return label.str();
}

struct NicholsDecades {
  std::vector<std::vector<double>> rows;  ///< {phase deg, gain dB} of each mark
  std::string labels;                     ///< their gnuplot labels
};

/// Frequency marks at every decade from 1e-4 to 1e5 Hz: on the first point
/// of the curve at or above the decade (none before the curve's start or past
/// its end, none outside the gain range), each labelled where there is room.
NicholsDecades NicholsDecadeMarks(const NicholsCutCurve& curve, const NicholsFrame& frame, LabelPlacer& placer,
                                  int& label_id) {
  NicholsDecades decades;
  const auto& rows = curve.rows;
  for (int e = -4; e <= 5; ++e) {
    const double f = std::pow(10.0, e);
    const auto it = std::find_if(rows.begin(), rows.end(), [f](const auto& q) { return q[2] >= f; });
    if (it == rows.end() || (it == rows.begin() && it->at(2) > f * 1.0001)) continue;
    const auto& q = *it;
    if (q[1] < frame.y_lo || q[1] > frame.y_hi) continue;
    decades.rows.push_back({q[0], q[1]});
    decades.labels += SmallLabel(FormatHz(f), q[0], q[1], placer, label_id);
  }
  return decades;
}

/// Where the curve leaves the gain axis, a label says so ("below -80 dB above
/// 48.3 Hz" at the high-frequency end, "above 80 dB below .." at the low one).
std::string NicholsCutLabels(const NicholsCutCurve& curve, const NicholsFrame& frame, const NicholsGainAxis& axis,
                             LabelPlacer& placer, int& label_id) {
  auto cut_label = [&](const std::vector<double>& at, const std::string& text) {
    return SmallLabel(text, at[0], std::clamp(at[1], frame.y_lo, frame.y_hi), placer, label_id);
  };
  std::string labels;
  if (curve.cut_high_f)
    labels += cut_label(curve.rows.back(),
                        "below " + Fixed(axis.floor_db, 0) + " dB above " + FormatHz(curve.rows.back()[2]));
  if (curve.cut_low_f)
    labels += cut_label(curve.rows.front(),
                        "above " + Fixed(axis.ceil_db, 0) + " dB below " + FormatHz(curve.rows.front()[2]));
  return labels;
}

/// The datablocks of the chart: the curve, the critical points, then the
/// crossovers, decade marks and modes where there are any.
std::string NicholsData(const NicholsCutCurve& curve, const NicholsFrame& frame, const NicholsMarkSet& marks,
                        const std::vector<std::vector<double>>& decade_rows) {
  std::ostringstream data;
  DataBlock(data, "loop", curve.rows);
  DataBlock(data, "crit", frame.critical_points);
  if (!marks.gain_crossovers.empty()) DataBlock(data, "gc", marks.gain_crossovers);
  if (!marks.phase_crossovers.empty()) DataBlock(data, "pc", marks.phase_crossovers);
  if (!decade_rows.empty()) DataBlock(data, "dec", decade_rows);
  if (!marks.modes.empty()) DataBlock(data, "modes", marks.modes);
  return data.str();
}

/// The plot commands: the box, axes and key, the labels and zones
/// (`decorations`), then the curve and one point series per datablock.
std::string NicholsBody(const BodeCurve& loop, const NicholsFrame& frame, const NicholsMarkSet& marks,
                        bool decade_marks, const std::string& decorations) {
  const ScreenBox& box = kNicholsBox;
  std::ostringstream body;
  body << "set lmargin at screen " << box.l << "\nset rmargin at screen " << box.r << "\n"
       << "set bmargin at screen " << box.b << "\nset tmargin at screen " << box.t << "\n"
       << "set xlabel 'Open-loop phase (deg)'\nset ylabel 'Open-loop gain (dB)'\n"
       << "set grid lc rgb '#c8c8c8'\n"
       << "set xrange [" << frame.x_lo << ":" << frame.x_hi << "]\n"
       << "set yrange [" << frame.y_lo << ":" << frame.y_hi << "]\n"
       << "set xtics " << AngleTickStep(frame.x_hi - frame.x_lo) << "\n"
       << "set xzeroaxis lt -1 lc rgb '#909090'\n"
       << "set key at screen 0.5, screen " << box.b - 0.07 << " center top horizontal noenhanced spacing 1.3\n"
       << decorations << "plot $loop using 1:2 with lines lw 2 lt 1 title " << GpQuote("L: " + CurveLabel(loop));
  body << ", \\\n  $crit using 1:2 with points pt 1 ps 3 lw 3 lc rgb 'black' title "
       << GpQuote("critical point (-180 + k*360 deg, 0 dB)");
  if (!marks.gain_crossovers.empty())
    body << ", \\\n  $gc using 1:2 with points pt 7 ps 1.6 lc rgb '#1a9641' title "
         << GpQuote("gain crossover (|L| = 1)");
  if (!marks.phase_crossovers.empty())
    body << ", \\\n  $pc using 1:2 with points pt 5 ps 1.6 lc rgb '#d7191c' title "
         << GpQuote("phase crossover (phase = -180 + k*360 deg)");
  if (decade_marks) body << ", \\\n  $dec using 1:2 with points pt 6 ps 0.8 lc rgb '#606060' notitle";
  if (!marks.modes.empty())
    body << ", \\\n  $modes using 1:2 with points pt 9 ps 1.6 lc rgb '#7b3294' title "
         << GpQuote("bending-mode peak");
  body << "\n";
  return body.str();
}

}  // namespace

PlotResult PlotNichols(const BodeCurve& loop, const LoopMargins& margins, const std::string& title,
                       const std::filesystem::path& stem, const PlotOptions& options,
                       const std::vector<NicholsZone>& zones,
                       const std::vector<NicholsMark>& marks_in) {
  PlotResult result;
  const std::vector<std::vector<double>> all_rows = NicholsRows(loop);
  if (all_rows.empty()) {
    result.warnings.push_back("Nichols " + stem.filename().string() + ": loop " + CurveLabel(loop) +
                              " has no finite point, not drawn");
    return result;
  }
  const double mean_phase = MeanPhaseDeg(all_rows);
  // The marks first: the gain axis must hold all of them. The curve's ends
  // beyond it (a high-frequency roll-off towards -300 dB, integrators at low
  // frequency) are cut where they leave the axis.
  const NicholsMarkSet marks = plot_steps::PlaceNicholsMarks(loop, margins, marks_in, mean_phase);
  const NicholsGainAxis axis = plot_steps::NicholsGainAxisFor(marks.labels);
  const NicholsCutCurve curve = plot_steps::CutNicholsCurve(all_rows, axis);
  const NicholsFrame frame = plot_steps::NicholsFrameFor(curve, marks.labels, axis, mean_phase);

  // Labels in the order they claim room: zone names, margins and modes,
  // decade marks, the cut ends.
  LabelPlacer placer = NicholsPlacer(options, curve, frame, marks);
  int label_id = 1;
  const std::string header = NicholsHeaderLabels(title, plot_steps::NicholsVerdict(margins), label_id);
  const std::string zone_objects = NicholsZoneObjects(zones, frame, options.height_px, placer, label_id);
  const std::string mark_labels = NicholsMarkLabels(marks.labels, placer, label_id);
  NicholsDecades decades = NicholsDecadeMarks(curve, frame, placer, label_id);
  decades.labels += NicholsCutLabels(curve, frame, axis, placer, label_id);
  if (!placer.NoOverlaps())
    result.warnings.push_back("Nichols " + stem.filename().string() +
                              ": the chart is too crowded to keep every label apart");

  result.Append(RunGnuplot(NicholsData(curve, frame, marks, decades.rows),
                           NicholsBody(loop, frame, marks, !decades.rows.empty(),
                                       zone_objects + header + mark_labels + decades.labels),
                           stem, options));
  return result;
}

// ---- Pole map -------------------------------------------------------------

namespace plot_steps {

PoleMapLinearAxes PoleMapLinearAxesFor(const std::vector<std::complex<double>>& poles) {
  double re_min = 0.0, re_max = 0.0, im_max = 0.0;
  for (const auto& z : poles) {
    re_min = std::min(re_min, z.real());
    re_max = std::max(re_max, z.real());
    im_max = std::max(im_max, std::abs(z.imag()));
  }
  const double span = std::max({re_max - re_min, 2.0 * im_max, 1e-3});
  const double pad = 0.08 * span;
  PoleMapLinearAxes axes;
  axes.x0 = re_min - pad;
  axes.x1 = re_max + pad;
  axes.y1 = std::max(im_max + pad, 0.25 * (axes.x1 - axes.x0));
  return axes;
}

std::vector<std::vector<double>> DampingRayRows(const std::vector<double>& zetas, double radius) {
  // s = r(-zeta +- j sqrt(1 - zeta^2)).
  std::vector<std::vector<double>> rays;
  for (double zeta : zetas) {
    const double c = -zeta, sn = std::sqrt(1.0 - zeta * zeta);
    rays.push_back({0.0, 0.0});
    rays.push_back({radius * c, radius * sn});
    rays.push_back({});
    rays.push_back({0.0, 0.0});
    rays.push_back({radius * c, -radius * sn});
    rays.push_back({});
  }
  return rays;
}

std::pair<double, double> DampingLabelPoint(double zeta, const PoleMapLinearAxes& axes, double far_radius) {
  const double c = -zeta, sn = std::sqrt(1.0 - zeta * zeta);
  const double r_box = std::min(axes.x0 < 0 ? axes.x0 / c : far_radius, axes.y1 / sn);
  return {0.85 * r_box * c, 0.85 * r_box * sn};
}

LogRadiusScale LogRadiusScaleFor(const std::vector<std::complex<double>>& poles) {
  double r_max = 0.0;
  for (const auto& z : poles) r_max = std::max(r_max, std::abs(z));
  int top_decade = static_cast<int>(std::ceil(std::log10(std::max(r_max, 1e-300))));
  double r_min = std::numeric_limits<double>::infinity();
  for (const auto& z : poles)
    if (std::abs(z) > 1e-12 * r_max) r_min = std::min(r_min, std::abs(z));
  if (!Finite(r_min)) r_min = r_max;
  constexpr int kMaxDecades = 8;
  const int centre_decade =
      std::max(top_decade - kMaxDecades, static_cast<int>(std::floor(std::log10(std::max(r_min, 1e-300)))));
  if (top_decade <= centre_decade) top_decade = centre_decade + 1;
  return {centre_decade, top_decade};
}

std::vector<std::vector<double>> LogRadiusRows(const std::vector<std::complex<double>>& poles,
                                               double r_centre_rad_s, int* at_centre) {
  std::vector<std::vector<double>> rows;
  for (const auto& z : poles) {
    const double r = std::abs(z);
    if (!(r > r_centre_rad_s)) {
      ++*at_centre;
      rows.push_back({0.0, 0.0});
      continue;
    }
    const double rho = std::log10(r / r_centre_rad_s), th = std::arg(z);
    rows.push_back({rho * std::cos(th), rho * std::sin(th)});
  }
  return rows;
}

std::vector<std::vector<double>> DecadeRingRows(int count) {
  std::vector<std::vector<double>> rings;
  for (int k = 1; k <= count; ++k) {
    for (int i = 0; i <= 180; ++i) {
      const double th = 2.0 * std::numbers::pi * i / 180.0;
      rings.push_back({k * std::cos(th), k * std::sin(th)});
    }
    rings.push_back({});
  }
  return rings;
}

}  // namespace plot_steps

namespace {

using plot_steps::LogRadiusScale;
using plot_steps::PoleMapLinearAxes;

/// The damping ratios whose rays both panels draw.
const std::vector<double> kDampingRatios = {0.1, 0.3, 0.5, 0.7, 0.9};

const std::string kStablePoleStyle = "with points pt 2 ps 2 lw 2 lc rgb '#2c7bb6'";
const std::string kUnstablePoleStyle = "with points pt 2 ps 2.5 lw 3 lc rgb '#d7191c'";
const std::string kNearAxisPoleStyle = "with points pt 6 ps 2 lw 2 lc rgb '#e08214'";

/// "0.01 rad/s", "1 rad/s", "1000 rad/s": a decade as a label.
std::string FormatDecadeRadS(int exponent) {
  std::ostringstream s;
  s << std::pow(10.0, exponent) << " rad/s";
  return s.str();
}

/// The finite eigenvalues by their side in the pole classification
/// (analysis/pole_classification.h): poles within round-off of the
/// imaginary axis get their own mark.
struct PolesBySide {
  std::vector<std::complex<double>> stable, unstable, near_axis;
  bool empty() const { return stable.empty() && unstable.empty() && near_axis.empty(); }
  std::vector<std::complex<double>> All() const {
    std::vector<std::complex<double>> all = stable;
    all.insert(all.end(), unstable.begin(), unstable.end());
    all.insert(all.end(), near_axis.begin(), near_axis.end());
    return all;
  }
};

PolesBySide SortPoles(const std::vector<EigenEntry>& eigen) {
  PolesBySide poles;
  for (const auto& e : eigen) {
    if (!(Finite(e.value.real()) && Finite(e.value.imag()))) continue;
    (e.side == PoleSide::kStable     ? poles.stable
     : e.side == PoleSide::kUnstable ? poles.unstable
                                     : poles.near_axis)
        .push_back(e.value);
  }
  return poles;
}

/// The poles of one side as rows {real, imaginary} (rad/s).
std::vector<std::vector<double>> PoleRows(const std::vector<std::complex<double>>& v) {
  std::vector<std::vector<double>> rows;
  for (const auto& z : v) rows.push_back({z.real(), z.imag()});
  return rows;
}

/// Screen layout (fractions of the canvas): the linear map on the left, the
/// log-radius map on the right, square in pixels so that circles are round
/// and damping rays keep their angle.
struct PoleMapLayout {
  double top = 0.88, left_l = 0.08, left_r = 0.47, right_l = 0.56, right_r = 0.96;
  double bottom = 0.2;
};

PoleMapLayout PoleMapLayoutFor(const PlotOptions& options) {
  PoleMapLayout layout;
  const double W = options.width_px, H = options.height_px;
  layout.bottom = std::max(0.2, layout.top - (layout.right_r - layout.right_l) * W / H);
  return layout;
}

/// The labels of the linear panel's damping rays, where each ray's upper half
/// leaves the plotted box (plot_steps::DampingLabelPoint).
std::string LinearDampingLabels(const PoleMapLinearAxes& axes, double far_radius, int& label_id) {
  std::ostringstream labels;
  for (double zeta : kDampingRatios) {
    const auto [x, y] = plot_steps::DampingLabelPoint(zeta, axes, far_radius);
    labels << "set label " << label_id++ << " " << GpQuote("ζ = " + Fixed(zeta, 1)) << " at " << x << "," << y
           << " center font ',9' textcolor rgb '#808080' front\n";
  }
  return labels.str();
}

/// The log-radius panel's labels: each ring's |s| in rad/s, under the
/// positive real axis (the damping-ratio labels sit outside the rings on the
/// left), each ray's damping ratio just outside the outer ring, and how many
/// poles were put at the centre.
std::string LogRadiusLabels(const LogRadiusScale& scale, int at_centre, int& label_id) {
  const double rho_max = scale.top_decade - scale.centre_decade;
  std::ostringstream log_labels;
  for (int k = 1; k <= scale.top_decade - scale.centre_decade; ++k)
    log_labels << "set label " << label_id++ << " " << GpQuote(FormatDecadeRadS(scale.centre_decade + k)) << " at "
               << k << ",0 right rotate by 90 offset char 0.45, char -0.5 font ',8' "
               << "textcolor rgb '#606060' front\n";
  for (double zeta : kDampingRatios) {
    const double c = -zeta, sn = std::sqrt(1.0 - zeta * zeta);
    log_labels << "set label " << label_id++ << " " << GpQuote("ζ = " + Fixed(zeta, 1)) << " at "
               << 1.04 * rho_max * c << "," << 1.04 * rho_max * sn
               << " center font ',9' textcolor rgb '#808080' front\n";
  }
  if (at_centre > 0)
    log_labels << "set label " << label_id++ << " "
               << GpQuote(std::to_string(at_centre) + (at_centre == 1 ? " pole" : " poles") + " with |s| < " +
                          FormatDecadeRadS(scale.centre_decade) + " at the centre")
               << " at graph 0.02, graph 0.03 left font ',9' textcolor rgb '#404040' front\n";
  return log_labels.str();
}

/// The poles of each side on the log-radius panel, and how many sit at its centre.
struct LogRadiusPoles {
  std::vector<std::vector<double>> stable, unstable, near_axis;
  int at_centre = 0;
};

LogRadiusPoles LogRadiusPolesOf(const PolesBySide& poles, double r_centre_rad_s) {
  LogRadiusPoles log;
  log.stable = plot_steps::LogRadiusRows(poles.stable, r_centre_rad_s, &log.at_centre);
  log.unstable = plot_steps::LogRadiusRows(poles.unstable, r_centre_rad_s, &log.at_centre);
  log.near_axis = plot_steps::LogRadiusRows(poles.near_axis, r_centre_rad_s, &log.at_centre);
  return log;
}

/// The datablocks: the left panel's rays and poles, then the right panel's
/// rings, rays and poles (a side without poles has no block).
std::string PoleMapData(const PolesBySide& poles, const std::vector<std::vector<double>>& rays,
                        const LogRadiusPoles& log, const std::vector<std::vector<double>>& rings,
                        const std::vector<std::vector<double>>& log_rays) {
  std::ostringstream data;
  DataBlock(data, "rays", rays);
  if (!poles.stable.empty()) DataBlock(data, "stable", PoleRows(poles.stable));
  if (!poles.unstable.empty()) DataBlock(data, "unstable", PoleRows(poles.unstable));
  if (!poles.near_axis.empty()) DataBlock(data, "nearaxis", PoleRows(poles.near_axis));
  DataBlock(data, "rings", rings);
  DataBlock(data, "lrays", log_rays);
  if (!log.stable.empty()) DataBlock(data, "lstable", log.stable);
  if (!log.unstable.empty()) DataBlock(data, "lunstable", log.unstable);
  if (!log.near_axis.empty()) DataBlock(data, "lnearaxis", log.near_axis);
  return data.str();
}

/// The left panel's commands (it opens the multiplot): linear axes in rad/s,
/// the key below both panels, one titled series per side with its count.
std::string LinearPanelBody(const std::string& title, const PoleMapLayout& layout, const PoleMapLinearAxes& axes,
                            const PolesBySide& poles, const std::string& labels) {
  std::ostringstream body;
  body << "set multiplot title " << GpQuote(title) << " font ',13'\n"
       << "set tmargin at screen " << layout.top << "\nset bmargin at screen " << layout.bottom << "\n"
       << "set lmargin at screen " << layout.left_l << "\nset rmargin at screen " << layout.left_r << "\n"
       << "set title 'Linear axes' font ',11'\n"
       << "set xlabel 'Real part (rad/s)'\nset ylabel 'Imaginary part (rad/s)'\n"
       << "set grid lc rgb '#e0e0e0'\n"
       << "set xrange [" << axes.x0 << ":" << axes.x1 << "]\nset yrange [" << -axes.y1 << ":" << axes.y1 << "]\n"
       << "set xzeroaxis lt -1 lc rgb '#404040'\nset yzeroaxis lt -1 lc rgb '#404040'\n"
       << "set key at screen 0.5, screen " << std::max(0.02, layout.bottom - 0.09)
       << " center top horizontal spacing 1.3\n"
       << labels << "plot $rays using 1:2 with lines dt 2 lc rgb '#a0a0a0' title "
       << GpQuote("constant damping ratio ζ");
  if (!poles.stable.empty())
    body << ", \\\n  $stable using 1:2 " << kStablePoleStyle << " title "
         << GpQuote("stable poles (" + std::to_string(poles.stable.size()) + ")");
  if (!poles.unstable.empty())
    body << ", \\\n  $unstable using 1:2 " << kUnstablePoleStyle << " title "
         << GpQuote("unstable poles (" + std::to_string(poles.unstable.size()) + ")");
  if (!poles.near_axis.empty())
    body << ", \\\n  $nearaxis using 1:2 " << kNearAxisPoleStyle << " title "
         << GpQuote("within round-off of the axis (" + std::to_string(poles.near_axis.size()) + ")");
  body << "\n";
  return body.str();
}

/// The right panel's commands (they close the multiplot): no tics (the rings
/// carry |s|), no key (the same marks as the left panel).
std::string LogRadiusPanelBody(const PoleMapLayout& layout, double rho_max, const LogRadiusPoles& log,
                               const std::string& log_labels) {
  const double lim = 1.1 * rho_max;
  std::ostringstream body;
  body << "unset label\nunset key\nunset grid\nunset xzeroaxis\nunset yzeroaxis\n"
       << "set lmargin at screen " << layout.right_l << "\nset rmargin at screen " << layout.right_r << "\n"
       << "set title 'Log radius: distance from the centre = log10 |s|, angle = arg s' font ',11'\n"
       << "set xlabel 'Real part (log radius)'\nset ylabel 'Imaginary part (log radius)'\n"
       << "unset xtics\nunset ytics\n"
       << "set xrange [" << -lim << ":" << lim << "]\nset yrange [" << -lim << ":" << lim << "]\n"
       << "set arrow 1 from " << -lim << ",0 to " << lim << ",0 nohead lc rgb '#404040' back\n"
       << "set arrow 2 from 0," << -lim << " to 0," << lim << " nohead lc rgb '#404040' back\n"
       << log_labels << "plot $rings using 1:2 with lines lc rgb '#c8c8c8' notitle, \\\n"
       << "  $lrays using 1:2 with lines dt 2 lc rgb '#a0a0a0' notitle";
  if (!log.stable.empty()) body << ", \\\n  $lstable using 1:2 " << kStablePoleStyle << " notitle";
  if (!log.unstable.empty()) body << ", \\\n  $lunstable using 1:2 " << kUnstablePoleStyle << " notitle";
  if (!log.near_axis.empty()) body << ", \\\n  $lnearaxis using 1:2 " << kNearAxisPoleStyle << " notitle";
  body << "\nunset multiplot\n";
  return body.str();
}

}  // namespace

PlotResult PlotPoleMap(const std::vector<EigenEntry>& eigen, const std::string& title,
                       const std::filesystem::path& stem, const PlotOptions& options) {
  PlotResult result;
  const PolesBySide poles = SortPoles(eigen);
  if (poles.empty()) {
    result.warnings.push_back("pole map " + stem.filename().string() + ": no finite eigenvalue");
    return result;
  }
  const std::vector<std::complex<double>> all = poles.All();
  const PoleMapLayout layout = PoleMapLayoutFor(options);
  int label_id = 1;

  // Left: linear axes, as a textbook pole map; the rays run far beyond the box.
  const PoleMapLinearAxes axes = plot_steps::PoleMapLinearAxesFor(all);
  const double r_far = 4.0 * std::hypot(std::max(-axes.x0, axes.x1), axes.y1);
  const std::string labels = LinearDampingLabels(axes, r_far, label_id);

  // Right: log radius. s = r e^{j theta} is drawn at distance
  // log10(r / r_centre) from the centre at angle theta: damping rays stay
  // rays, each decade of |s| is a ring, the slow poles spread out.
  const LogRadiusScale scale = plot_steps::LogRadiusScaleFor(all);
  const double r_centre = std::pow(10.0, scale.centre_decade);
  const double rho_max = scale.top_decade - scale.centre_decade;
  const LogRadiusPoles log = LogRadiusPolesOf(poles, r_centre);
  const std::string log_labels = LogRadiusLabels(scale, log.at_centre, label_id);

  const std::string data = PoleMapData(poles, plot_steps::DampingRayRows(kDampingRatios, r_far), log,
                                       plot_steps::DecadeRingRows(scale.top_decade - scale.centre_decade),
                                       plot_steps::DampingRayRows(kDampingRatios, rho_max));
  const std::string body =
      LinearPanelBody(title, layout, axes, poles, labels) + LogRadiusPanelBody(layout, rho_max, log, log_labels);
  result.Append(RunGnuplot(data, body, stem, options));
  return result;
}

// ---- The figures of a report -----------------------------------------------

std::string FileSafe(const std::string& name) {
  std::string out;
  for (char c : name)
    out += (std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '_' || c == '-') ? c
                                                                                            : '_';
  return out.empty() ? std::string("_") : out;
}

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

  // Bode: one figure per input/output pair, gain in the pair's unit (never
  // two units on one dB axis); a pair whose gain stays below the round-off
  // level is left out (report.md lists it as zero).
  auto unit_of = [](const std::vector<std::string>& names, const std::vector<std::string>& units,
                    const std::string& name) {
    const auto it = std::find(names.begin(), names.end(), name);
    const std::size_t i = static_cast<std::size_t>(it - names.begin());
    return it != names.end() && i < units.size() ? units[i] : std::string();
  };
  auto peak_db = [](const BodeCurve& c) {
    double peak = -std::numeric_limits<double>::infinity();
    for (double db : c.mag_db)
      if (Finite(db)) peak = std::max(peak, db);
    return peak;
  };
  auto unit_of_pair = [&](const BodeCurve& c) {
    return GainUnit(unit_of(report.model.output_names, report.model.output_units, c.output),
                    unit_of(report.model.input_names, report.model.input_units, c.input));
  };
  for (const auto& c : report.bode) {
    if (BelowRoundOff(c)) continue;  // report.md lists it as zero
    const std::string unit = unit_of_pair(c);
    // A weak cross-coupling says so: its peak beside the strongest pair of
    // the same input and unit, when that is 60 dB or more above it.
    std::string weak;
    if (!unit.empty()) {
      const BodeCurve* strongest = nullptr;
      for (const auto& o : report.bode)
        if (o.input == c.input && unit_of_pair(o) == unit &&
            (!strongest || peak_db(o) > peak_db(*strongest)))
          strongest = &o;
      const double below = strongest ? peak_db(*strongest) - peak_db(c) : 0.0;
      if (below >= 60.0)
        weak = ", peak " + Fixed(below, 0) + " dB below " + CurveLabel(*strongest);
    }
    result.Append(PlotBode({c}, "Bode: " + CurveLabel(c) + suffix + weak,
                           unique_stem("bode_" + FileSafe(c.input) + "_" + FileSafe(c.output)), opt,
                           unit));
  }
  for (const auto& loop : report.loops) {
    const std::string title =
        "Nichols: " + DescribeLoop(loop) + (loop.model_name.empty() ? suffix : " (" + loop.model_name + ")");
    result.Append(PlotNichols(loop.loop_response, loop.margins, title,
                              unique_stem("nichols_" + FileSafe(loop.margins.input) + "_" +
                                          FileSafe(loop.margins.output)),
                              opt, loop.nichols_zones, loop.nichols_marks));
  }
  for (const auto& loop : report.loops) {
    if (loop.loop_response.response.empty()) continue;
    const std::string title =
        "Sensitivity: " + DescribeLoop(loop) + (loop.model_name.empty() ? suffix : " (" + loop.model_name + ")");
    result.Append(PlotSensitivity(loop.loop_response, title,
                                  unique_stem("sensitivity_" + FileSafe(loop.margins.input) + "_" +
                                              FileSafe(loop.margins.output)),
                                  opt));
  }
  if (!report.eigen.empty())
    result.Append(PlotPoleMap(report.eigen, "Poles" + suffix, unique_stem("poles"), opt));
  return result;
}

PlotResult PlotSensitivity(const BodeCurve& loop, const std::string& title, const std::filesystem::path& stem,
                           const PlotOptions& options) {
  const LoopSensitivity st = ComputeLoopSensitivity(loop);
  std::ostringstream data;
  data.precision(10);
  data << "$st << EOD\n";
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (std::size_t i = 0; i < st.freq_hz.size(); ++i) {
    if (!(Finite(st.freq_hz[i]) && st.freq_hz[i] > 0 && Finite(st.s_db[i]) && Finite(st.t_db[i]))) continue;
    data << st.freq_hz[i] << " " << st.s_db[i] << " " << st.t_db[i] << "\n";
    lo = std::min({lo, st.s_db[i], st.t_db[i]});
    hi = std::max({hi, st.s_db[i], st.t_db[i]});
  }
  data << "EOD\n";
  if (!(hi >= lo)) {
    PlotResult r;
    r.warnings.push_back(title + ": no finite point, not drawn");
    return r;
  }
  // The lower end at most 80 dB below the peak (T rolls off without bound).
  const double ymax = 10.0 * std::ceil((hi + 3.0) / 10.0), ymin = std::max(10.0 * std::floor(lo / 10.0), ymax - 100.0);
  std::ostringstream gp;
  gp << "set title " << GnuplotQuote(title) << " noenhanced\nset logscale x\nset grid\n"
     << "set xlabel 'frequency (Hz)'\nset ylabel 'magnitude (dB)'\nset key bottom right noenhanced\n"
     << "set yrange [" << ymin << ":" << ymax << "]\n"
     << "set label 1 " << GnuplotQuote("Ms " + Fixed(st.s_peak.peak_db, 2) + " dB @ " + FormatHz(st.s_peak.freq_hz))
     << " at " << st.s_peak.freq_hz << "," << st.s_peak.peak_db << " offset 1,1 front\n"
     << "plot $st using 1:2 with lines lw 2 lc rgb '#1f77b4' title '|S| = |1/(1 + L)|', "
        "$st using 1:3 with lines lw 2 dt 2 lc rgb '#d62728' title '|T| = |L/(1 + L)|', "
        "'+' using (" << st.s_peak.freq_hz << "):(" << st.s_peak.peak_db << ") every ::0::0 with points pt 7 ps 1.2 lc rgb '#1f77b4' notitle\n";
  return RunGnuplotScript(data.str(), gp.str(), stem, options);
}

}  // namespace lvlin
