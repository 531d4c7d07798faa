#include "analysis/csi.h"

#include <algorithm>
#include <cmath>
#include <complex>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "analysis/csi_steps.h"
#include "analysis/frequency_response.h"
#include "lib/option_check.h"
#include "analysis/loop_response.h"

namespace lvlin {
namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;

using csi_steps::Fixed;
using csi_steps::FormatDb;
using csi_steps::FormatHz;

double* FieldOf(CsiCriteria& c, std::string_view field) {
  if (field == "flex_gain_attenuation_db") return &c.flex_gain_attenuation_db;
  if (field == "flex_phase_margin_deg") return &c.flex_phase_margin_deg;
  if (field == "rigid_gain_margin_db") return &c.rigid_gain_margin_db;
  if (field == "rigid_phase_margin_deg") return &c.rigid_phase_margin_deg;
  if (field == "aero_gain_margin_db") return &c.aero_gain_margin_db;
  throw std::invalid_argument("unknown CSI criterion '" + std::string(field) + "'");
}

double FieldValue(const CsiCriteria& c, std::string_view field) {
  return *FieldOf(const_cast<CsiCriteria&>(c), field);
}

}  // namespace

const std::vector<std::string_view>& CsiCriteria::FieldNames() {
  static const std::vector<std::string_view> names = {"flex_gain_attenuation_db", "flex_phase_margin_deg",
                                                      "rigid_gain_margin_db", "rigid_phase_margin_deg",
                                                      "aero_gain_margin_db"};
  return names;
}

void CsiCriteria::Set(std::string_view field, double value) {
  *FieldOf(*this, field) = value;
  if (IsDefault(field)) user_set.emplace_back(field);
}

bool CsiCriteria::IsDefault(std::string_view field) const {
  FieldValue(*this, field);  // checks the name
  return std::find(user_set.begin(), user_set.end(), field) == user_set.end();
}

std::string CsiCriteria::Describe(std::string_view field) const {
  const double v = FieldValue(*this, field);
  const bool deg = field.ends_with("_deg");
  std::ostringstream os;
  os << v;
  return os.str() + (deg ? " deg" : " dB") + (IsDefault(field) ? " (lvlin default)" : " (case)");
}

std::vector<CsiMode> CsiModesFromModalCondition(const ModalCondition& condition, BendingPlane plane) {
  std::vector<CsiMode> out;
  for (const auto& m : condition.modes)
    if (m.plane == plane) out.push_back({m.name, m.omega_rad_s / kTwoPi, m.damping_ratio});
  return out;
}

std::vector<CsiMode> CsiModesFromEigenTable(const std::vector<EigenEntry>& table, std::string_view state_prefix) {
  std::vector<CsiMode> out;
  for (const auto& e : table) {
    if (!(e.value.imag() > 0) || e.dominant.empty()) continue;
    const std::string& state = e.dominant.front();
    if (!std::string_view(state).starts_with(state_prefix)) continue;
    out.push_back({state.substr(0, state.find('.')), e.freq_hz, std::max(0.0, e.damping)});
  }
  return out;
}

std::string_view CsiClassName(CsiClass c) {
  switch (c) {
    case CsiClass::kGainStabilised: return "gain-stabilised";
    case CsiClass::kPhaseStabilised: return "phase-stabilised";
    case CsiClass::kViolation: break;
  }
  return "violation";
}

std::string CsiOptions::Validate() const {
  return OptionCheck()
      .Exceeds("window_ratio", window_ratio, 1)
      .InOpenClosed("max_log_step", max_log_step, 0, 0.1)
      .Nested("margins", margins.Validate())
      .message();
}

CsiReport AnalyzeCsi(const LinearModel& model, int input, int output, double sign,
                     const std::vector<CsiMode>& modes, const CsiCriteria& criteria, const CsiOptions& options) {
  return AnalyzeCsi(model, input, output, sign, modes, criteria, options,
                    ComputeLoopMargins(model, input, output, sign, options.margins));
}

namespace {

/// The scan and exact forms of one loop's L, in Hz.
struct CsiLoop {
  csi_steps::LoopAtHz scan;
  csi_steps::LoopAtHz exact;
  bool scanned = false;  ///< the scan form is not the exact response
};

/// The check of one bending mode (analysis/csi_steps.h, the mode steps in
/// order): its window and grid, the scan, the refined peak, the peak and the
/// phase distance re-read on the exact response when the scan used another
/// form, the crossovers in the window, the classification.
CsiModeResult CheckMode(const CsiMode& mode, const std::vector<double>& mode_freqs_hz, const CsiLoop& loop,
                        const LoopMargins& margins, const CsiCriteria& criteria, const CsiOptions& options) {
  using namespace csi_steps;
  CsiModeResult r;
  r.name = mode.name;
  r.mode_freq_hz = mode.freq_hz;
  const FrequencyWindow window = ModeWindow(mode.freq_hz, mode_freqs_hz, options.window_ratio);
  r.window_lo_hz = window.lo_hz;
  r.window_hi_hz = window.hi_hz;
  const int points = WindowGridPoints(window, mode.damping_ratio, options.max_log_step);
  const WindowScan scan = ScanWindow(loop.scan, window, points, criteria.flex_gain_attenuation_db);
  r.phase_distance_deg = scan.phase_distance_deg;
  r.phase_distance_freq_hz = scan.phase_distance_freq_hz;
  WindowPeak peak = RefinePeak(loop.scan, scan);
  if (loop.scanned) {
    peak.l = loop.exact(std::exp(peak.ln_f));
    if (r.phase_distance_freq_hz > 0) r.phase_distance_deg = PhaseDistanceDeg(loop.exact(r.phase_distance_freq_hz));
  }
  r.peak_freq_hz = std::exp(peak.ln_f);
  r.peak_gain_db = 20 * std::log10(std::abs(peak.l));
  r.peak_phase_deg = PhaseDeg(peak.l);
  if (scan.PeakOnEdge())
    r.note = "peak on the window edge (" + FormatHz(r.peak_freq_hz) +
             "): the loop gain there is set by the rigid body or a neighbouring mode";
  AddWindowCrossovers(margins, criteria.flex_gain_attenuation_db, r);
  ClassifyMode(criteria, r);
  return r;
}

}  // namespace

CsiReport AnalyzeCsi(const LinearModel& model, int input, int output, double sign,
                     const std::vector<CsiMode>& modes, const CsiCriteria& criteria, const CsiOptions& options,
                     LoopMargins margins) {
  if (margins.input != model.InputName(input) || margins.output != model.OutputName(output))
    throw std::invalid_argument("AnalyzeCsi: the margins given are of loop " + margins.input + ":" + margins.output +
                                ", not of " + model.InputName(input) + ":" + model.OutputName(output));
  for (const auto& m : modes) {
    if (!(m.freq_hz > 0)) throw std::invalid_argument("CSI mode '" + m.name + "': frequency must be positive");
    if (!(m.damping_ratio >= 0)) throw std::invalid_argument("CSI mode '" + m.name + "': damping must be >= 0");
  }
  if (const std::string problem = options.Validate(); !problem.empty())
    throw std::invalid_argument("AnalyzeCsi: " + problem);

  CsiReport rep;
  rep.sign = sign;
  rep.criteria = criteria;
  rep.margins = std::move(margins);
  rep.input = rep.margins.input;
  rep.output = rep.margins.output;
  rep.closed_loop_stable = rep.margins.closed_loop_stable;

  // The windows are scanned on the loop's scan form (analysis/loop_response.h);
  // the reported peak and phase distance are read from the exact response.
  LoopResponse response(model, input, output, sign, {.method = options.margins.frequency_response_method});
  response.ChooseScanForm(options.margins.open_loop_eigen.get(), ScanOptionsOf(options.margins));
  const CsiLoop loop{[&](double f_hz) { return response.Scan(kTwoPi * f_hz); },
                     [&](double f_hz) { return response.L(kTwoPi * f_hz); },
                     response.scan_form() != LoopScanForm::kExact};

  std::vector<double> mode_freqs_hz;
  for (const auto& m : modes) mode_freqs_hz.push_back(m.freq_hz);
  for (const CsiMode& mode : modes)
    rep.modes.push_back(CheckMode(mode, mode_freqs_hz, loop, rep.margins, criteria, options));
  rep.rigid = csi_steps::RigidBodyChecks(rep.margins, modes, criteria, options.window_ratio);
  rep.violations = csi_steps::CsiViolations(rep);
  rep.pass = rep.violations.empty();
  return rep;
}

std::vector<NicholsExclusionZone> CsiExclusionZones(const CsiCriteria& c) {
  return {{"rigid", -180.0 - c.rigid_phase_margin_deg, -180.0 + c.rigid_phase_margin_deg, -c.rigid_gain_margin_db,
           c.aero_gain_margin_db},
          {"flexible", -180.0 - c.flex_phase_margin_deg, -180.0 + c.flex_phase_margin_deg, -c.flex_gain_attenuation_db,
           std::numeric_limits<double>::infinity()}};
}

std::string CsiMarkdown(const CsiReport& r) {
  const CsiCriteria& c = r.criteria;
  std::ostringstream md;
  md << "### CSI: " << (r.input.empty() ? "input" : r.input) << " -> " << (r.output.empty() ? "output" : r.output)
     << " (sign " << (r.sign < 0 ? "-1" : "+1") << ")\n\n";
  md << "Overall: **" << (r.pass ? "PASS" : "FAIL") << "**; closed loop "
     << (r.closed_loop_stable ? "stable" : "NOT stable") << ".\n\n";
  md << "| check | frequency | value | criterion | result |\n|---|---|---|---|---|\n";
  for (const auto& m : r.modes) {
    std::string value = "peak " + FormatDb(m.peak_gain_db) + ", phase " + Fixed(m.peak_phase_deg, 1) + " deg";
    if (std::isfinite(m.phase_distance_deg)) value += ", " + Fixed(m.phase_distance_deg, 1) + " deg from -180";
    md << "| mode " << m.name << " (" << CsiClassName(m.classification) << ") | " << FormatHz(m.peak_freq_hz) << " | "
       << value << " | peak <= -" << c.Describe("flex_gain_attenuation_db") << " or phase distance >= "
       << c.Describe("flex_phase_margin_deg") << " | " << (m.pass ? "pass" : "**FAIL**") << " |\n";
  }
  for (const auto& k : r.rigid) {
    const bool pm = k.kind == "phase margin";
    const std::string field = pm ? "rigid_phase_margin_deg"
                              : k.kind == "gain margin (high frequency)" ? "rigid_gain_margin_db"
                                                                         : "aero_gain_margin_db";
    md << "| rigid " << k.kind << " | " << FormatHz(k.freq_hz) << " | " << Fixed(k.value, pm ? 1 : 2) << (pm ? " deg" : " dB")
       << " | >= " << c.Describe(field) << " | " << (k.pass ? "pass" : "**FAIL**") << " |\n";
  }
  if (r.rigid.empty()) md << "| rigid body | - | no crossover outside the mode windows | - | - |\n";
  if (!r.violations.empty()) {
    md << "\nViolations:\n\n";
    for (const auto& v : r.violations) md << "- " << v << "\n";
  }
  for (const auto& m : r.modes)
    if (!m.note.empty()) md << "\nNote, mode " << m.name << ": " << m.note << "\n";
  return md.str();
}

nlohmann::json CsiJson(const CsiReport& r) {
  using nlohmann::json;
  const CsiCriteria& c = r.criteria;
  json crit = json::object();
  for (std::string_view f : CsiCriteria::FieldNames())
    crit[std::string(f)] = {{"value", FieldValue(c, f)}, {"default", c.IsDefault(f)}};
  json modes = json::array();
  for (const auto& m : r.modes) {
    json g = json::array(), p = json::array();
    for (const auto& x : m.gain_crossovers) g.push_back({{"freq_hz", x.freq_hz}, {"phase_margin_deg", x.phase_margin_deg}});
    for (const auto& x : m.phase_crossovers) p.push_back({{"freq_hz", x.freq_hz}, {"gain_margin_db", x.gain_margin_db}});
    modes.push_back({{"name", m.name},
                     {"mode_freq_hz", m.mode_freq_hz},
                     {"window_hz", {m.window_lo_hz, m.window_hi_hz}},
                     {"peak_freq_hz", m.peak_freq_hz},
                     {"peak_gain_db", m.peak_gain_db},
                     {"peak_phase_deg", m.peak_phase_deg},
                     {"phase_distance_deg", std::isfinite(m.phase_distance_deg) ? json(m.phase_distance_deg) : json()},
                     {"gain_crossovers", g},
                     {"phase_crossovers", p},
                     {"classification", CsiClassName(m.classification)},
                     {"pass", m.pass},
                     {"reason", m.reason},
                     {"note", m.note}});
  }
  json rigid = json::array();
  for (const auto& k : r.rigid)
    rigid.push_back({{"kind", k.kind}, {"freq_hz", k.freq_hz}, {"value", k.value}, {"criterion", k.criterion}, {"pass", k.pass}});
  return {{"input", r.input},   {"output", r.output},   {"sign", r.sign},
          {"criteria", crit},   {"modes", modes},       {"rigid", rigid},
          {"closed_loop_stable", r.closed_loop_stable}, {"violations", r.violations},
          {"pass", r.pass}};
}

}  // namespace lvlin
