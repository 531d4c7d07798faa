#include "app/report.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <set>
#include <sstream>
#include <stdexcept>

#include "analysis/sensitivity.h"
#include "lib/format_number.h"
#include "lib/version.h"

namespace lvlin {

namespace {

using nlohmann::json;

/// A double for JSON: null when not finite (JSON has no inf/nan).
json Num(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

json NumArray(const std::vector<double>& v) {
  json a = json::array();
  for (double x : v) a.push_back(Num(x));
  return a;
}

std::string SignText(double sign) {
  if (sign == 1.0) return "+";
  if (sign == -1.0) return "-";
  std::ostringstream s;
  s << std::setprecision(6) << sign << "*";
  return s.str();
}

/// `digits` significant digits (lib/format_number.h), a dash for NaN; with
/// a `scale`, round-off of terms of that size prints as 0.
std::string G(double v, int digits = 4) { return std::isnan(v) ? "-" : FormatNumber(v, digits); }
std::string G(double v, int digits, double scale) { return std::isnan(v) ? "-" : FormatNumber(v, digits, scale); }

std::string F(double v, int decimals) {
  if (std::isnan(v)) return "-";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  if (std::abs(v) < 0.5 * std::pow(10.0, -decimals)) v = 0.0;  // no "-0.00"
  std::ostringstream s;
  s << std::fixed << std::setprecision(decimals) << v;
  return s.str();
}

std::string Code(const std::string& s) { return "`" + s + "`"; }

std::string Unit(const std::vector<std::string>& units, std::size_t i) {
  return i < units.size() && !units[i].empty() ? units[i] : "-";
}

const char* kConventionText =
    "Frequencies in Hz; eigenvalues in rad/s; magnitude in dB (20 log10 |G|); phase in degrees, "
    "unwrapped continuously along frequency. A loop L(s) = sign * G(output <- input)(s) is closed "
    "by unity negative feedback u = -y. Phase margin = 180 deg + arg L at |L| = 1, wrapped; delay "
    "margin = phase margin taken in [0, 360) deg divided by the crossover angular frequency. "
    "Gain margin = -20 log10 |L| at arg L = -180 + k*360 deg (including f = 0 when L(0) is real "
    "and negative and no slow poles are set apart): positive means the loop tolerates that gain increase, negative means a gain "
    "reduction by that much destabilises it (the low-frequency margin of an aerodynamically "
    "unstable vehicle). Closed-loop stability is decided from the closed-loop eigenvalues.";

json ModelJson(const LinearModel& m, const std::string& file) {
  const Provenance& pv = m.provenance;
  return json{{"n", m.num_states()},
              {"file", file},
              {"m", m.num_inputs()},
              {"p", m.num_outputs()},
              {"source", pv.source},
              {"states", m.state_names},
              {"inputs", m.input_names},
              {"outputs", m.output_names},
              {"state_units", m.state_units},
              {"input_units", m.input_units},
              {"output_units", m.output_units},
              {"provenance",
               {{"source", pv.source},
                {"flight_time_s", Num(pv.flight_time_s)},
                {"trim_residual_norm", Num(pv.trim_residual_norm)},
                {"lvlin_version", pv.lvlin_version},
                {"notes", pv.notes}}}};
}

json EigenJson(const EigenEntry& e) {
  return json{{"re", Num(e.value.real())},
              {"im", Num(e.value.imag())},
              {"freq_hz", Num(e.freq_hz)},
              {"damping", Num(e.damping)},
              {"time_constant_s", Num(e.time_constant_s)},
              {"stable", e.stable},
              {"side", ToString(e.side)},
              {"roundoff_radius", Num(e.roundoff_radius)},
              {"dominant", e.dominant},
              {"dominant_participation", NumArray(e.dominant_participation)},
              {"conjugate_index", e.conjugate_index}};
}

json BodeJson(const BodeCurve& c) {
  return json{{"input", c.input},
              {"output", c.output},
              {"freq_hz", NumArray(c.freq_hz)},
              {"mag_db", NumArray(c.mag_db)},
              {"phase_deg", NumArray(c.phase_deg)}};
}

json MarginsJson(const LoopAnalysis& loop) {
  const LoopMargins& m = loop.margins;
  json gc = json::array(), pc = json::array(), poles = json::array();
  for (const auto& p : m.closed_loop_poles) poles.push_back({{"re", Num(p.real())}, {"im", Num(p.imag())}});
  for (const auto& g : m.gain_crossovers)
    gc.push_back({{"freq_hz", Num(g.freq_hz)},
                  {"phase_margin_deg", Num(g.phase_margin_deg)},
                  {"delay_margin_s", Num(g.delay_margin_s)}});
  for (const auto& p : m.phase_crossovers)
    pc.push_back({{"freq_hz", Num(p.freq_hz)}, {"gain_margin_db", Num(p.gain_margin_db)}});
  json j{{"input", m.input},
              {"output", m.output},
              {"sign", loop.sign},
              {"loop", DescribeLoop(loop)},
              {"closed_loop_stable", m.closed_loop_stable},
              {"open_loop_unstable_poles", m.open_loop_unstable_poles},
              {"closed_loop_unstable_poles", m.closed_loop_unstable_poles},
              {"open_loop_near_axis_poles", m.open_loop_imaginary_axis_poles},
              {"closed_loop_near_axis_poles", m.closed_loop_imaginary_axis_poles},
              {"open_loop_slow_poles", m.open_loop_slow_poles},
              {"closed_loop_slow_poles", m.closed_loop_slow_poles},
              {"nyquist_consistent", m.nyquist_consistent},
              {"nyquist_encirclements", m.nyquist_encirclements},
              {"closed_loop_poles", poles},
              {"note", m.note},
              {"gain_crossovers", gc},
              {"phase_crossovers", pc}};
  if (loop.disk) {
    json d = DiskMarginJson(loop.disk->margin);
    d["skew"] = loop.disk->skew;
    d["status"] = ToString(loop.disk->status);
    d["peak_at_band_end"] = loop.disk->peak_at_band_end;
    d["note"] = loop.disk->note;
    j["disk_margin"] = d;
  }
  if (!loop.loop_response.response.empty()) {
    const LoopSensitivity st = ComputeLoopSensitivity(loop.loop_response);
    j["sensitivity"] = {{"s_peak_db", st.s_peak.peak_db}, {"s_peak_hz", st.s_peak.freq_hz},
                        {"t_peak_db", st.t_peak.peak_db}, {"t_peak_hz", st.t_peak.freq_hz}};
  }
  return j;
}

// ---- Markdown pieces ------------------------------------------------------

void SignalTable(std::ostringstream& md, const std::string& what,
                 const std::vector<std::string>& names, const std::vector<std::string>& units) {
  md << "| # | " << what << " | unit |\n|---|---|---|\n";
  for (std::size_t i = 0; i < names.size(); ++i)
    md << "| " << i + 1 << " | " << Code(names[i]) << " | " << Unit(units, i) << " |\n";
  md << "\n";
}

std::string Eigenvalue(const std::complex<double>& v, bool pair) {
  std::ostringstream s;
  // A part at the round-off level of |lambda| is the zero it stands for.
  const double size = std::abs(v);
  s << G(v.real(), 6, size);
  if (pair)
    s << " ± " << G(std::abs(v.imag()), 6, size) << "j";
  else if (v.imag() != 0.0 && std::abs(v.imag()) > kRoundoff * size)
    s << (v.imag() < 0 ? " - " : " + ") << G(std::abs(v.imag()), 6, size) << "j";
  return s.str();
}

bool IsConjugatePair(const EigenEntry& a, const EigenEntry& b) {
  if (a.value.imag() == 0.0) return false;
  const double scale = std::max(std::abs(a.value), 1e-300);
  return std::abs(a.value - std::conj(b.value)) <= 1e-9 * scale;
}

void EigenSection(std::ostringstream& md, const std::vector<EigenEntry>& eigen) {
  md << "## Eigenvalues\n\n";
  if (eigen.empty()) {
    md << "No states.\n\n";
    return;
  }
  int unstable = 0, near_axis = 0;
  for (const auto& e : eigen) {
    unstable += e.side == PoleSide::kUnstable ? 1 : 0;
    near_axis += e.side == PoleSide::kNearAxis ? 1 : 0;
  }
  md << Counted(static_cast<long long>(eigen.size()), "eigenvalue") << ", " << unstable
     << " unstable"
     << (near_axis > 0 ? ", " + std::to_string(near_axis) +
                             " pole(s) within round-off of the imaginary axis (their side of the "
                             "axis is not decided in double precision; marked ~ axis)"
                       : std::string())
     << "; sorted by frequency. Complex pairs are shown once as re ± im j. "
        "Frequency is |lambda| / (2 pi), damping ratio -re/|lambda|, time constant "
        "1/|re| (of the envelope, for a pair).\n\n"
     << "| # | eigenvalue (rad/s) | frequency (Hz) | damping ratio | time constant (s) | "
        "stable | dominant states |\n|---|---|---|---|---|---|---|\n";
  int row = 0;
  for (std::size_t i = 0; i < eigen.size(); ++i) {
    const EigenEntry& e = eigen[i];
    const bool pair = i + 1 < eigen.size() && IsConjugatePair(e, eigen[i + 1]);
    std::string dominant;
    for (const auto& d : e.dominant) dominant += (dominant.empty() ? "" : ", ") + Code(d);
    md << "| " << ++row << " | " << Eigenvalue(e.value, pair) << " | " << G(e.freq_hz) << " | "
       << F(e.damping, 4) << " | "
       << G(e.time_constant_s) << " | "
       << (e.side == PoleSide::kStable ? "yes" : e.side == PoleSide::kUnstable ? "**no**" : "~ axis")
       << " | " << dominant << " |\n";
    if (pair) ++i;
  }
  md << "\n";
}

void LoopSection(std::ostringstream& md, const LoopAnalysis& loop, const FrequencyGridSpec& grid) {
  const LoopMargins& m = loop.margins;
  md << "### Loop " << Code(m.input) << " -> " << Code(m.output) << "\n\n"
     << "- Loop transfer: " << DescribeLoop(loop) << ".\n"
     << "- Closed loop: "
     << (m.closed_loop_stable                  ? "**stable**"
         : m.closed_loop_unstable_poles > 0    ? "**UNSTABLE**"
                                               : "**marginal**")
     << " (" << Counted(m.closed_loop_unstable_poles, "unstable closed-loop pole")
     << (m.closed_loop_imaginary_axis_poles > 0
             ? "; " + std::to_string(m.closed_loop_imaginary_axis_poles) +
                   " closed-loop pole(s) within round-off of the imaginary axis"
             : std::string())
     << "; " << Counted(m.open_loop_unstable_poles, "unstable open-loop pole")
     << (m.open_loop_imaginary_axis_poles > 0
             ? "; " + std::to_string(m.open_loop_imaginary_axis_poles) +
                   " open-loop pole(s) within round-off of the imaginary axis"
             : std::string())
     << (m.closed_loop_slow_poles + m.open_loop_slow_poles > 0
             ? "; " + std::to_string(m.closed_loop_slow_poles) + " closed-loop and " +
                   Counted(m.open_loop_slow_poles, "open-loop slow pole") + " set apart"
             : std::string())
     << ").\n"
     << "- Nyquist count " << (m.nyquist_consistent ? "consistent" : "**inconsistent**")
     << " with the closed-loop eigenvalues.\n";
  // The binding margins in launcher vocabulary: the smallest gain-reduction
  // (negative) and gain-increase (positive) margins and the smallest |PM|.
  const PhaseCrossover* low = nullptr;
  const PhaseCrossover* high = nullptr;
  for (const auto& p : m.phase_crossovers) {
    if (p.gain_margin_db < 0 && (!low || p.gain_margin_db > low->gain_margin_db)) low = &p;
    if (p.gain_margin_db >= 0 && (!high || p.gain_margin_db < high->gain_margin_db)) high = &p;
  }
  const GainCrossover* pm = nullptr;
  for (const auto& g : m.gain_crossovers)
    if (!pm || std::abs(g.phase_margin_deg) < std::abs(pm->phase_margin_deg)) pm = &g;
  md << "- Binding margins: gain reduction "
     << (low ? F(low->gain_margin_db, 2) + " dB at " + G(low->freq_hz) + " Hz" : std::string("none"))
     << "; gain increase "
     << (high ? F(high->gain_margin_db, 2) + " dB at " + G(high->freq_hz) + " Hz" : std::string("none"))
     << "; phase "
     << (pm ? F(pm->phase_margin_deg, 2) + " deg at " + G(pm->freq_hz) + " Hz" : std::string("none"))
     << ".\n";
  if (loop.disk) {
    const LoopDiskMargin& d = *loop.disk;
    md << "- Disk margin (skew " << G(d.skew) << "): "
       << (d.status == DiskMarginStatus::kComputed ? DiskMarginText(d.margin) : ToString(d.status)) << "."
       << (d.note.empty() ? "" : " " + d.note) << "\n";
  }
  if (!loop.loop_response.response.empty()) {
    const LoopSensitivity st = ComputeLoopSensitivity(loop.loop_response);
    const SensitivityMarginBounds b = MarginBoundsFromPeak(std::pow(10.0, st.s_peak.peak_db / 20.0));
    md << "- Sensitivity S = 1/(1 + L): peak " << F(st.s_peak.peak_db, 2) << " dB at " << G(st.s_peak.freq_hz)
       << " Hz (so gain margins at least " << F(b.gain_reduction_db, 2) << " / +" << F(b.gain_increase_db, 2)
       << " dB and phase margin at least " << F(b.phase_deg, 1) << " deg); complementary T = L/(1 + L): peak "
       << F(st.t_peak.peak_db, 2) << " dB at " << G(st.t_peak.freq_hz) << " Hz.\n";
  }
  if (!m.note.empty()) md << "- Note: " << m.note << "\n";
  const std::string band = G(grid.fmin_hz) + " to " + G(grid.fmax_hz) + " Hz";
  md << "\nGain crossovers (|L| = 1):\n\n";
  if (m.gain_crossovers.empty()) {
    md << "None found from " << band << " (no phase margin to report).\n\n";
  } else {
    md << "| frequency (Hz) | phase margin (deg) | delay margin (s) |\n|---|---|---|\n";
    for (const auto& g : m.gain_crossovers)
      md << "| " << G(g.freq_hz, 6) << " | " << F(g.phase_margin_deg, 2) << " | "
         << G(g.delay_margin_s) << " |\n";
    md << "\n";
  }
  md << "Phase crossovers (arg L = -180 + k*360 deg):\n\n";
  if (m.phase_crossovers.empty()) {
    md << "None found from 0 to " << G(grid.fmax_hz) << " Hz (no gain margin to report).\n\n";
  } else {
    md << "| frequency (Hz) | gain margin (dB) | gain margin (factor) | kind |\n|---|---|---|---|\n";
    for (const auto& p : m.phase_crossovers) {
      const char* kind = p.gain_margin_db < 0 ? "gain reduction destabilises"
                                              : "gain increase destabilises";
      md << "| " << G(p.freq_hz, 6) << " | " << F(p.gain_margin_db, 2) << " | "
         << G(std::pow(10.0, p.gain_margin_db / 20.0)) << " | " << kind << " |\n";
    }
    md << "\n";
  }
}

}  // namespace

bool BelowRoundOff(const BodeCurve& curve) {
  for (const auto& g : curve.response)
    if (std::abs(g) >= kRoundOffGain) return false;
  for (double db : curve.mag_db)
    if (std::isfinite(db) && db >= 20.0 * std::log10(kRoundOffGain)) return false;
  return true;
}

namespace {

void BodeSection(std::ostringstream& md, const std::vector<BodeCurve>& bode) {
  md << "## Frequency responses\n\n";
  if (bode.empty()) {
    md << "None requested.\n\n";
    return;
  }
  md << "The full curves (" << Counted(static_cast<long long>(bode.size()), "pair")
     << ") are in report.json under \"bode\". Peak gain over the grid:\n\n"
     << "| input -> output | gain at lowest frequency (dB) | peak gain (dB) | at (Hz) |\n"
     << "|---|---|---|---|\n";
  for (const auto& c : bode) {
    double peak = -std::numeric_limits<double>::infinity(), at = std::nan("");
    for (std::size_t i = 0; i < c.mag_db.size() && i < c.freq_hz.size(); ++i)
      if (std::isfinite(c.mag_db[i]) && c.mag_db[i] > peak) {
        peak = c.mag_db[i];
        at = c.freq_hz[i];
      }
    if (BelowRoundOff(c)) {
      md << "| " << Code(c.input) << " -> " << Code(c.output)
         << " | zero (below -240 dB everywhere: round-off; no figure) | - | - |\n";
      continue;
    }
    md << "| " << Code(c.input) << " -> " << Code(c.output) << " | "
       << (c.mag_db.empty() ? "-" : F(c.mag_db.front(), 2)) << " | " << F(peak, 2) << " | "
       << G(at) << " |\n";
  }
  md << "\n";
}

const std::set<std::string>& StandardKeys() {
  static const std::set<std::string> keys = {
      "lvlin_version", "title", "model", "frequency_grid", "conventions", "eigen",
      "bode", "margins", "plots", "warnings", "notes"};
  return keys;
}

}  // namespace

std::string DescribeLoop(const LoopAnalysis& loop) {
  return "L(s) = " + SignText(loop.sign) + "G(" + loop.margins.output + " <- " +
         loop.margins.input + ")(s), unity negative feedback u = -y";
}

ReportSection DiskMarginSetsSection(const std::vector<DiskMarginSet>& sets, double skew,
                                    const std::string& skew_source, const std::string& model_note) {
  ReportSection s;
  s.name = "disk_margins";
  s.title = "Disk margins, loops together";
  json js = json::array();
  std::string md =
      "Disk margins (skew " + G(skew, 10) + ", " + skew_source + ") of the loops broken together: "
      "the simultaneous margin holds for independent gain and phase changes in every loop of the set at "
      "once (alpha = 1 / peak of the structured singular value of S + (skew - 1)/2, D-scaled upper bound: "
      "exact for up to 3 loops, guaranteed otherwise); loop at a time, each loop alone with the others "
      "closed. Model: " + model_note + ".\n\n"
      "| set | loops | alpha | gain lower (dB) | gain upper (dB) | phase (deg) | at (Hz) |\n"
      "|---|---|---|---|---|---|---|\n";
  auto row = [&](const std::string& set, const std::string& loops, const DiskMargin& d) {
    md += "| " + set + " | " + loops + " | " + G(d.alpha) + " | " + F(d.gain_margin_lower_db, 2) + " | " +
          (std::isfinite(d.gain_margin_upper_db) ? "+" : "") + F(d.gain_margin_upper_db, 2) + " | " +
          F(d.phase_margin_deg, 2) + " | " + G(d.freq_hz) + " |\n";
  };
  std::string notes;
  for (const DiskMarginSet& set : sets) {
    const MultiLoopDiskMargin& d = set.margin;
    json j;
    j["set"] = set.name;
    json names = json::array(), lat = json::array();
    std::string all;
    for (std::size_t i = 0; i < set.loops.size(); ++i) {
      names.push_back(set.loops[i]);
      all += (i ? ", " : "") + set.loops[i];
      json one = i < d.loop_at_a_time.size() ? DiskMarginJson(d.loop_at_a_time[i]) : json();
      one["loop"] = set.loops[i];
      lat.push_back(one);
    }
    j["loops"] = names;
    j["request"] = set.request;
    j["status"] = ToString(d.status);
    j["skew"] = d.skew;
    j["simultaneous"] = DiskMarginJson(d.simultaneous);
    j["bound_is_exact"] = d.bound_is_exact;
    j["peak_at_band_end"] = d.peak_at_band_end;
    j["loop_at_a_time"] = lat;
    j["closed_loop_unstable_poles"] = d.closed_loop_unstable_poles;
    j["note"] = d.note;
    j["evaluations"] = d.evaluations;
    js.push_back(j);
    row(set.name, "all together: " + all, d.simultaneous);
    for (std::size_t i = 0; i < set.loops.size() && i < d.loop_at_a_time.size(); ++i)
      row(set.name, set.loops[i] + " alone", d.loop_at_a_time[i]);
    if (!d.note.empty()) notes += "- " + set.name + ": " + d.note + "\n";
  }
  if (!notes.empty()) md += "\n" + notes;
  s.json = js;
  s.markdown = md;
  return s;
}

nlohmann::json DiskMarginJson(const DiskMargin& d) {
  return json{{"alpha", Num(d.alpha)},
              {"peak", Num(d.peak)},
              {"freq_hz", Num(d.freq_hz)},
              {"gain_margin_lower_db", Num(d.gain_margin_lower_db)},
              {"gain_margin_upper_db", Num(d.gain_margin_upper_db)},
              {"phase_margin_deg", Num(d.phase_margin_deg)}};
}

std::string DiskMarginText(const DiskMargin& d) {
  const std::string upper = std::isfinite(d.gain_margin_upper_db) ? "+" + F(d.gain_margin_upper_db, 2) + " dB"
                                                                  : std::string("+inf dB");
  return "alpha " + G(d.alpha) + ": gain " + F(d.gain_margin_lower_db, 2) + " dB / " + upper + ", phase " +
         F(d.phase_margin_deg, 2) + " deg, at " + G(d.freq_hz) + " Hz";
}

nlohmann::json ReportJson(const AnalysisReport& r) {
  json j;
  j["lvlin_version"] = kVersion;
  j["title"] = r.title;
  j["model"] = ModelJson(r.model, r.model_file);
  j["frequency_grid"] = {{"fmin_hz", Num(r.grid.fmin_hz)},
                         {"fmax_hz", Num(r.grid.fmax_hz)},
                         {"n", r.grid.n},
                         {"spacing", "log"},
                         // Points added around the lightly damped modes
                         // (analysis/modal_grid.h): each curve's freq_hz holds them.
                         {"modal_points", r.bode.empty() || r.bode.front().freq_hz.size() <=
                                                                 static_cast<std::size_t>(std::max(r.grid.n, 0))
                                              ? std::size_t{0}
                                              : r.bode.front().freq_hz.size() -
                                                    static_cast<std::size_t>(r.grid.n)}};
  j["conventions"] = kConventionText;
  j["eigen"] = json::array();
  for (const auto& e : r.eigen) j["eigen"].push_back(EigenJson(e));
  j["bode"] = json::array();
  for (const auto& c : r.bode) j["bode"].push_back(BodeJson(c));
  j["margins"] = json::array();
  for (const auto& l : r.loops) j["margins"].push_back(MarginsJson(l));
  j["plots"] = r.plots;
  j["warnings"] = r.warnings;
  j["notes"] = r.notes;
  for (const auto& s : r.sections) {
    if (s.name.empty()) throw std::invalid_argument("report section without a name");
    if (StandardKeys().count(s.name) || j.contains(s.name))
      throw std::invalid_argument("report section name '" + s.name +
                                  "' clashes with an existing key");
    j[s.name] = s.json;
  }
  return j;
}

std::string ReportMarkdown(const AnalysisReport& r) {
  const LinearModel& m = r.model;
  std::ostringstream md;
  md << "# " << r.title << "\n\n";
  md << "Written by lvlin " << kVersion;
  if (!r.model_file.empty()) md << " from " << Code(r.model_file);
  md << ".";
  if (!m.provenance.source.empty() && m.provenance.source != r.model_file)
    md << " Model source: " << m.provenance.source << ".";
  md << "\n\n";
  if (!r.warnings.empty()) {
    md << "**Warnings**\n\n";
    for (const auto& w : r.warnings) md << "- " << w << "\n";
    md << "\n";
  }

  md << "## Model\n\n"
     << Counted(m.num_states(), "state") << ", " << Counted(m.num_inputs(), "input") << ", "
     << Counted(m.num_outputs(), "output") << " (dx/dt = A x + B u, y = C x + D u; deviations from the operating point, SI "
        "units).";
  if (std::isfinite(m.provenance.flight_time_s))
    md << " Flight time " << G(m.provenance.flight_time_s) << " s.";
  if (std::isfinite(m.provenance.trim_residual_norm))
    md << " Trim residual norm " << G(m.provenance.trim_residual_norm, 2) << " 1/s.";
  if (!m.provenance.notes.empty()) md << " " << m.provenance.notes;
  md << "\n\n";
  SignalTable(md, "state", m.state_names, m.state_units);
  SignalTable(md, "input", m.input_names, m.input_units);
  SignalTable(md, "output", m.output_names, m.output_units);

  md << "## Conventions\n\n" << kConventionText << "\n\n";
  if (r.grid.n > 0)
    md << "Frequency grid: " << r.grid.n << " points, logarithmic, " << G(r.grid.fmin_hz)
       << " to " << G(r.grid.fmax_hz) << " Hz"
       << (!r.bode.empty() && r.bode.front().freq_hz.size() > static_cast<std::size_t>(r.grid.n)
               ? ", plus " + std::to_string(r.bode.front().freq_hz.size() - static_cast<std::size_t>(r.grid.n)) +
                     " points around the lightly damped modes of A (a fifth of a half-power "
                     "half-width apart, so every resonance peak is within 0.1 dB)"
               : std::string())
       << ".\n\n";

  EigenSection(md, r.eigen);

  md << "## Stability margins\n\n";
  if (r.loops.empty()) md << "No loop requested (use `--loop IN:OUT`).\n\n";
  for (const auto& l : r.loops) LoopSection(md, l, r.grid);

  BodeSection(md, r.bode);

  for (const auto& s : r.sections) {
    md << "## " << (s.title.empty() ? s.name : s.title) << "\n\n";
    if (!s.markdown.empty()) md << s.markdown << (s.markdown.back() == '\n' ? "\n" : "\n\n");
    else md << "See report.json, key \"" << s.name << "\".\n\n";
  }

  if (!r.plots.empty()) {
    md << "## Plots\n\n";
    for (const auto& p : r.plots)
      if (p.size() > 4 && p.substr(p.size() - 4) == ".png")
        md << "![" << p << "](" << p << ")\n\n";
    md << "SVG versions sit next to the PNG files.\n\n";
  }
  if (!r.notes.empty()) {
    md << "## Notes\n\n";
    for (const auto& n : r.notes) md << "- " << n << "\n";
    md << "\n";
  }
  return md.str();
}

namespace {
void WriteText(const std::string& text, const std::filesystem::path& file) {
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  if (!out) throw std::runtime_error("cannot open " + file.string() + " for writing");
  out << text;
  out.close();
  if (!out) throw std::runtime_error("cannot write " + file.string());
}
}  // namespace

void WriteReportJson(const AnalysisReport& report, const std::filesystem::path& file) {
  WriteText(ReportJson(report).dump(2) + "\n", file);
}

void WriteReportMarkdown(const AnalysisReport& report, const std::filesystem::path& file) {
  WriteText(ReportMarkdown(report), file);
}

}  // namespace lvlin
