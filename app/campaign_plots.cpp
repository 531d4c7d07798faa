#include "app/campaign_plots.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <sstream>

#include "app/campaign_table.h"
#include "app/case_file.h"
#include "app/sweep.h"
#include "lib/format_number.h"

namespace lvlin {
namespace {

std::string Value(double v) { return std::isfinite(v) ? ExactNumber(v) : std::string("NaN"); }

// One panel of a margins figure: value against time, points below the
// criterion starred, the criterion dashed. A margin with no crossing at any
// time (infinite) gets an empty panel that says so.
void MarginPanel(std::ostringstream& body, const std::string& block, int column, bool any_finite,
                 const std::string& ylabel, double criterion, bool bottom) {
  body << "set ylabel " << GnuplotQuote(ylabel) << "\n";
  if (bottom) body << "set xlabel 'flight time (s)'\nset format x '%g'\n";
  else body << "unset xlabel\nset format x ''\n";
  if (!any_finite)
    body << "set yrange [0:" << 2 * criterion << "]\nset label 1 'no crossing at any time: infinite margin' at graph 0.5,0.6 center\n";
  const std::string c = ExactNumber(criterion);
  body << "plot $" << block << " using 1:" << column << " with linespoints lw 2 pt 7 ps 0.8 lc rgb '#1f77b4' title 'margin', "
       << "$" << block << " using 1:($" << column << " < " << c << " ? $" << column
       << " : NaN) with points pt 3 ps 2.2 lw 2 lc rgb '#d62728' title 'below criterion', "
       << c << " with lines dt 2 lw 2 lc rgb '#444444' title 'criterion " << FormatNumber(criterion) << "'\n";
  if (!any_finite) body << "unset label 1\nset yrange [*:*]\n";
}

}  // namespace

PlotResult PlotSweep(const SweepResult& sweep, const CaseFile& case_file, const std::filesystem::path& dir,
                     const PlotOptions& options) {
  PlotResult result;
  const CsiCriteria& cr = case_file.criteria;
  std::vector<std::string> loops;
  for (const SweepPoint& p : sweep.points)
    for (const LoopVerdict& v : p.verdicts)
      if (std::find(loops.begin(), loops.end(), v.loop) == loops.end()) loops.push_back(v.loop);
  const std::string name = case_file.vehicle.name.empty() ? case_file.path.stem().string() : case_file.vehicle.name;
  // Margins of each loop: columns t, PM, GM high, GM low, failed.
  for (const std::string& loop : loops) {
    std::ostringstream data;
    data << "$m << EOD\n";
    bool finite[3] = {false, false, false};
    std::string failing_times;
    for (const SweepPoint& p : sweep.points) {
      if (p.status != "ok") data << "\n";  // a blank line: the curve breaks at a time not analysed
      for (const LoopVerdict& v : p.verdicts)
        if (v.loop == loop) {
          data << ExactNumber(p.flight_time_s) << " " << Value(v.phase_margin_deg) << " " << Value(v.gain_margin_hf_db)
               << " " << Value(v.gain_margin_lf_db) << "\n";
          finite[0] |= std::isfinite(v.phase_margin_deg);
          finite[1] |= std::isfinite(v.gain_margin_hf_db);
          finite[2] |= std::isfinite(v.gain_margin_lf_db);
          if (!v.pass) failing_times += (failing_times.empty() ? "" : ", ") + FormatNumber(p.flight_time_s);
        }
    }
    data << "EOD\n";
    const std::string verdict =
        failing_times.empty() ? "loop verdict: pass at every time" : "loop verdict FAILS at t = " + failing_times + " s";
    std::ostringstream body;
    // A point that could not be analysed (its trim failed, ...): a dotted
    // vertical line in every panel, so the gap is not read as a good margin.
    int arrow = 10;
    for (const SweepPoint& p : sweep.points)
      if (p.status != "ok")
        body << "set arrow " << arrow++ << " from " << ExactNumber(p.flight_time_s) << ", graph 0 to "
             << ExactNumber(p.flight_time_s) << ", graph 1 nohead dt 3 lw 2 lc rgb '#999999'\n";
    const std::string gaps = arrow > 10 ? "; dotted: time not analysed, see sweep.csv" : "";
    if (!sweep.points.empty())
      body << "set xrange [" << ExactNumber(sweep.points.front().flight_time_s) << ":"
           << ExactNumber(std::max(sweep.points.back().flight_time_s, sweep.points.front().flight_time_s + 1e-9)) << "]\n";
    body << "set multiplot layout 3,1 title " << GnuplotQuote(name + ": binding margins of " + loop +
                                                             " against flight time (" + verdict + gaps + ")")
         << "\nset grid\nset key top right font ',9'\nset lmargin 12\n";
    MarginPanel(body, "m", 2, finite[0], "phase margin (deg)", cr.rigid_phase_margin_deg, false);
    MarginPanel(body, "m", 3, finite[1], "gain margin, increase (dB)", cr.rigid_gain_margin_db, false);
    MarginPanel(body, "m", 4, finite[2], "gain margin, reduction (dB)", cr.aero_gain_margin_db, true);
    body << "unset multiplot\n";
    result.Append(RunGnuplotScript(data.str(), body.str(), dir / ("margins_" + FileSafe(loop)), options));
  }
  // Bending modes: frequency and peak gain per mode against time.
  std::map<std::string, std::vector<std::string>> rows;  // "loop mode" -> "t f gain fail"
  for (const SweepPoint& p : sweep.points)
    for (const LoopVerdict& v : p.verdicts)
      for (const ModeVerdict& m : v.modes)
        rows[v.loop + " " + m.mode].push_back(ExactNumber(p.flight_time_s) + " " + Value(m.freq_hz) + " " +
                                              Value(m.peak_gain_db) + " " + (m.pass ? "0" : "1"));
  if (rows.empty()) return result;
  std::ostringstream data, freq, gain;
  int k = 0;
  for (const auto& [label, lines] : rows) {
    data << "$d" << k << " << EOD\n";
    for (const std::string& l : lines) data << l << "\n";
    data << "EOD\n";
    // The same line type for a mode in both panels (the stars take none).
    freq << (k ? ", " : "plot ") << "$d" << k << " using 1:2 with linespoints lt " << k + 1
         << " lw 2 pt 7 ps 0.7 title " << GnuplotQuote(label);
    gain << (k ? ", " : "plot ") << "$d" << k << " using 1:3 with linespoints lt " << k + 1
         << " lw 2 pt 7 ps 0.7 title " << GnuplotQuote(label)
         << ", $d" << k << " using 1:($4 > 0 ? $3 : NaN) with points pt 3 ps 2.2 lw 2 lc rgb '#d62728' " << (k ? "notitle" : "title 'violation'");
    ++k;
  }
  std::ostringstream body;
  body << "set multiplot layout 2,1 title " << GnuplotQuote(name + ": bending modes in the GNC loops against flight time")
       << "\nset grid\nset key outside right font ',9'\nset lmargin 12\nset rmargin 30\n"
       << "set ylabel 'mode frequency (Hz)'\nunset xlabel\n" << freq.str() << "\n"
       << "set ylabel 'peak loop gain (dB)'\nset xlabel 'flight time (s)'\n" << gain.str() << ", "
       << -cr.flex_gain_attenuation_db << " with lines dt 2 lw 2 lc rgb '#444444' title 'gain-stabilised below'\n"
       << "unset multiplot\n";
  result.Append(RunGnuplotScript(data.str(), body.str(), dir / "modes", options));
  return result;
}

PlotResult PlotEnvelope(const CampaignTable& envelope, const std::vector<std::string>& loops,
                        const EnvelopeCriteria& criteria, const std::string& name, const std::filesystem::path& dir,
                        const PlotOptions& options) {
  PlotResult result;
  const std::vector<double> t = envelope.Numbers("flight_time_s"), samples = envelope.Numbers("samples"),
                            failures = envelope.Numbers("failures");
  const std::size_t loop_column = envelope.Column("loop");
  struct Panel {
    const char* metric;
    const char* ylabel;
    double criterion;
  };
  const Panel panels[] = {{"phase_margin_deg", "phase margin (deg)", criteria.phase_margin_deg},
                          {"gain_margin_hf_db", "gain margin, increase (dB)", criteria.gain_margin_hf_db},
                          {"gain_margin_lf_db", "gain margin, reduction (dB)", criteria.gain_margin_lf_db}};
  for (const std::string& loop : loops) {
    // Columns: t, then min, median, max of each panel's margin.
    std::ostringstream data;
    data << "$e << EOD\n";
    bool finite[3] = {false, false, false};
    double t_lo = std::numeric_limits<double>::infinity(), t_hi = -t_lo, analysed = 0.0, failing = 0.0;
    std::vector<std::vector<double>> columns;
    for (const Panel& p : panels)
      for (const char* q : {".min", ".median", ".max"}) columns.push_back(envelope.Numbers(std::string(p.metric) + q));
    for (std::size_t r = 0; r < envelope.rows.size(); ++r) {
      const std::string* l = std::get_if<std::string>(&envelope.rows[r][loop_column]);
      if (!l || *l != loop) continue;
      data << ExactNumber(t[r]);
      for (std::size_t c = 0; c < columns.size(); ++c) {
        data << " " << Value(columns[c][r]);
        finite[c / 3] |= std::isfinite(columns[c][r]);
      }
      data << "\n";
      t_lo = std::min(t_lo, t[r]);
      t_hi = std::max(t_hi, t[r]);
      analysed = std::max(analysed, samples[r]);
      failing += failures[r];
    }
    data << "EOD\n";
    if (!std::isfinite(t_lo)) continue;
    std::ostringstream body;
    body << "set xrange [" << ExactNumber(t_lo) << ":" << ExactNumber(std::max(t_hi, t_lo + 1e-9)) << "]\n"
         << "set multiplot layout 3,1 title "
         << GnuplotQuote(name + ": margin envelope of " + loop + " over " + FormatNumber(analysed) +
                         " samples against flight time (" +
                         (failing > 0 ? FormatNumber(failing) + " sample-times fail their verdict, CSI included"
                                      : "every sample passes at every time") +
                         ")")
         << "\nset grid\nset key outside right top font ',9' samplen 2\nset lmargin 12\nset rmargin 30\n";
    for (int k = 0; k < 3; ++k) {
      const Panel& p = panels[k];
      const int lo = 2 + 3 * k, med = lo + 1, hi = lo + 2;
      body << "set ylabel " << GnuplotQuote(p.ylabel) << "\n";
      if (k == 2) body << "set xlabel 'flight time (s)'\nset format x '%g'\n";
      else body << "unset xlabel\nset format x ''\n";
      if (!finite[k]) {
        body << "set yrange [0:" << 2 * p.criterion
             << "]\nset label 1 'no crossing at any time: infinite margin' at graph 0.5,0.6 center\nplot "
             << ExactNumber(p.criterion) << " with lines dt 2 lw 2 lc rgb '#444444' title 'criterion "
             << FormatNumber(p.criterion) << "'\nunset label 1\nset yrange [*:*]\n";
        continue;
      }
      const std::string c = ExactNumber(p.criterion);
      body << "plot $e using 1:" << lo << ":" << hi
           << " with filledcurves fc rgb '#aec7e8' fs solid 0.6 noborder title 'smallest to largest', "
           << "$e using 1:" << med << " with linespoints lw 2 pt 7 ps 0.6 lc rgb '#1f77b4' title 'median', "
           << "$e using 1:" << lo << " with lines lw 1 lc rgb '#1f77b4' notitle, "
           << "$e using 1:($" << lo << " < " << c << " ? $" << lo
           << " : NaN) with points pt 3 ps 2.2 lw 2 lc rgb '#d62728' title 'smallest below criterion', " << c
           << " with lines dt 2 lw 2 lc rgb '#444444' title 'criterion " << FormatNumber(p.criterion) << "'\n";
    }
    body << "unset multiplot\n";
    result.Append(RunGnuplotScript(data.str(), body.str(), dir / ("envelope_" + FileSafe(loop)), options));
  }
  return result;
}

PlotResult PlotSampleScatter(const CampaignTable& samples, const std::string& x, const std::string& y,
                             const std::string& title, const std::filesystem::path& stem, const PlotOptions& options) {
  const std::vector<double> xs = samples.Numbers(x), ys = samples.Numbers(y);
  std::size_t verdict = 0;
  while (verdict < samples.columns.size() && samples.columns[verdict] != "verdict") ++verdict;
  std::ostringstream data;
  std::size_t count[2] = {0, 0};
  const char* blocks[2] = {"ok", "failed"};
  for (int b = 0; b < 2; ++b) {
    data << "$" << blocks[b] << " << EOD\n";
    for (std::size_t i = 0; i < xs.size(); ++i) {
      const std::string* v = verdict < samples.columns.size() ? std::get_if<std::string>(&samples.rows[i][verdict]) : nullptr;
      const bool failed = !v || *v != "pass";
      if (failed == (b == 1) && std::isfinite(xs[i]) && std::isfinite(ys[i])) {
        data << Value(xs[i]) << " " << Value(ys[i]) << "\n";
        ++count[b];
      }
    }
    data << "EOD\n";
  }
  std::ostringstream body;
  body << "set title " << GnuplotQuote(title) << "\nset grid\nset size ratio -1\nset key outside right\n"
       << "set xlabel " << GnuplotQuote(x) << "\nset ylabel " << GnuplotQuote(y) << "\nset offsets graph 0.05, graph 0.05, graph 0.05, graph 0.05\nplot ";
  if (count[0] > 0)
    body << "$ok using 1:2 with points pt 7 ps 1.0 lc rgb '#1f77b4' title 'pass (" << count[0] << ")'" << (count[1] ? ", " : "");
  if (count[1] > 0)
    body << "$failed using 1:2 with points pt 3 ps 2.4 lw 2 lc rgb '#d62728' title 'fail, star (" << count[1] << ")'";
  body << "\n";
  if (count[0] + count[1] == 0) return {};
  return RunGnuplotScript(data.str(), body.str(), stem, options);
}

PlotResult PlotHistogram(const CampaignTable& samples, const std::string& column, const std::string& title,
                         const std::filesystem::path& stem, const PlotOptions& options) {
  std::vector<double> v;
  for (double x : samples.Numbers(column))
    if (std::isfinite(x)) v.push_back(x);
  if (v.empty()) return {};
  const auto [lo_it, hi_it] = std::minmax_element(v.begin(), v.end());
  const double lo = *lo_it, hi = *hi_it;
  const int bins = std::clamp(static_cast<int>(std::sqrt(static_cast<double>(v.size()))), 5, 40);
  const double width = hi > lo ? (hi - lo) / bins : 1.0;
  std::vector<int> count(static_cast<std::size_t>(bins), 0);
  for (double x : v) ++count[static_cast<std::size_t>(std::min(bins - 1, static_cast<int>((x - lo) / width)))];
  std::ostringstream data;
  data << "$h << EOD\n";
  for (int b = 0; b < bins; ++b) data << ExactNumber(lo + (b + 0.5) * width) << " " << count[static_cast<std::size_t>(b)] << "\n";
  data << "EOD\n";
  // The tallest bar a tenth below the top of the axis, never on it.
  const auto tallest = *std::max_element(count.begin(), count.end());
  std::ostringstream body;
  body << "set title " << GnuplotQuote(title) << "\nset grid\nset style fill solid 0.6 border -1\nset boxwidth "
       << ExactNumber(width * 0.95) << "\nset xlabel " << GnuplotQuote(column) << "\nset ylabel 'samples'\nset yrange [0:"
       << std::ceil(1.1 * static_cast<double>(tallest) + 0.5) << "]\n"
       << (tallest <= 10 ? "set ytics 1\n" : "set format y '%.0f'\n")
       << "plot $h using 1:2 with boxes lc rgb '#1f77b4' notitle\n";
  return RunGnuplotScript(data.str(), body.str(), stem, options);
}

}  // namespace lvlin
