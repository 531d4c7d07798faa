#include "analysis/csi.h"

#include <algorithm>
#include <cmath>
#include <complex>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "analysis/frequency_response.h"
#include "lib/option_check.h"
#include "analysis/loop_response.h"

namespace lvlin {
namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;

std::string Fmt(double v, int decimals) {
  std::ostringstream os;
  os.setf(std::ios::fixed);
  os.precision(decimals);
  os << v;
  return os.str();
}

std::string Db(double v) { return (v > 0 ? "+" : "") + Fmt(v, 1) + " dB"; }
std::string Hz(double f) { return Fmt(f, f < 10 ? 3 : 2) + " Hz"; }

double PhaseDeg(std::complex<double> z) { return std::arg(z) * 180.0 / std::numbers::pi; }

// |arg z + 180 deg| wrapped into [0, 180]: how far the phase is from -180 deg.
double DistanceFromMinus180Deg(std::complex<double> z) {
  const double x = PhaseDeg(z) + 180.0;  // (0, 360]
  return std::min(std::abs(x), std::abs(360.0 - x));
}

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
  auto loop = [&](double f_hz) { return response.Scan(kTwoPi * f_hz); };
  auto exact = [&](double f_hz) { return response.L(kTwoPi * f_hz); };
  const bool scanned = response.scan_form() != LoopScanForm::kExact;
  const double att_db = criteria.flex_gain_attenuation_db;
  const std::string att_text = Db(-att_db);

  // Windows, narrowed by the neighbours (in frequency order).
  std::vector<double> freqs;
  for (const auto& m : modes) freqs.push_back(m.freq_hz);
  std::sort(freqs.begin(), freqs.end());
  auto window_of = [&](double f) {
    double lo = f / options.window_ratio, hi = f * options.window_ratio;
    for (double g : freqs) {
      if (g < f * (1 - 1e-9)) lo = std::max(lo, std::sqrt(g * f));
      if (g > f * (1 + 1e-9)) hi = std::min(hi, std::sqrt(g * f));
    }
    return std::pair{lo, hi};
  };
  auto in_any_window = [&](double f) {
    for (const auto& m : modes) {
      const auto [lo, hi] = window_of(m.freq_hz);
      if (f >= lo && f <= hi) return true;
    }
    return false;
  };

  for (const CsiMode& mode : modes) {
    CsiModeResult r;
    r.name = mode.name;
    r.mode_freq_hz = mode.freq_hz;
    std::tie(r.window_lo_hz, r.window_hi_hz) = window_of(mode.freq_hz);
    const double span = std::log(r.window_hi_hz / r.window_lo_hz);
    const double step = std::min(options.max_log_step, std::max(mode.damping_ratio, 1e-4) / 5.0);
    const int n = std::clamp(static_cast<int>(std::ceil(span / step)) + 1, 3, 40001);
    std::vector<double> u(static_cast<std::size_t>(n));
    std::vector<double> gain(static_cast<std::size_t>(n));
    int imax = 0;
    for (int k = 0; k < n; ++k) {
      const auto uk = static_cast<std::size_t>(k);
      u[uk] = std::log(r.window_lo_hz) + span * k / (n - 1);
      const std::complex<double> l = loop(std::exp(u[uk]));
      gain[uk] = std::abs(l);
      if (gain[uk] > gain[static_cast<std::size_t>(imax)]) imax = k;
      if (20 * std::log10(gain[uk]) > -att_db) {
        const double d = DistanceFromMinus180Deg(l);
        if (d < r.phase_distance_deg) {
          r.phase_distance_deg = d;
          r.phase_distance_freq_hz = std::exp(u[uk]);
        }
      }
    }
    // Golden-section refinement of the peak between the neighbouring samples.
    double a = u[static_cast<std::size_t>(std::max(imax - 1, 0))];
    double b = u[static_cast<std::size_t>(std::min(imax + 1, n - 1))];
    const double invphi = (std::sqrt(5.0) - 1) / 2;
    double c = b - invphi * (b - a), d = a + invphi * (b - a);
    double gc = std::abs(loop(std::exp(c))), gd = std::abs(loop(std::exp(d)));
    for (int it = 0; it < 60 && (b - a) > 1e-13; ++it) {
      if (gc > gd) {
        b = d, d = c, gd = gc;
        c = b - invphi * (b - a);
        gc = std::abs(loop(std::exp(c)));
      } else {
        a = c, c = d, gc = gd;
        d = a + invphi * (b - a);
        gd = std::abs(loop(std::exp(d)));
      }
    }
    double upeak = 0.5 * (a + b);
    std::complex<double> lpeak = loop(std::exp(upeak));
    if (std::abs(lpeak) < gain[static_cast<std::size_t>(imax)]) {  // flat top: keep the sample
      upeak = u[static_cast<std::size_t>(imax)];
      lpeak = loop(std::exp(upeak));
    }
    if (scanned) {
      lpeak = exact(std::exp(upeak));
      if (r.phase_distance_freq_hz > 0)
        r.phase_distance_deg = DistanceFromMinus180Deg(exact(r.phase_distance_freq_hz));
    }
    r.peak_freq_hz = std::exp(upeak);
    r.peak_gain_db = 20 * std::log10(std::abs(lpeak));
    r.peak_phase_deg = PhaseDeg(lpeak);
    if (imax == 0 || imax == n - 1)
      r.note = "peak on the window edge (" + Hz(r.peak_freq_hz) +
               "): the loop gain there is set by the rigid body or a neighbouring mode";

    // Crossovers of the loop inside the window (exact, from margins.h).
    for (const auto& g : rep.margins.gain_crossovers)
      if (g.freq_hz >= r.window_lo_hz && g.freq_hz <= r.window_hi_hz) {
        r.gain_crossovers.push_back(g);
        if (std::abs(g.phase_margin_deg) < r.phase_distance_deg) {
          r.phase_distance_deg = std::abs(g.phase_margin_deg);
          r.phase_distance_freq_hz = g.freq_hz;
        }
      }
    for (const auto& p : rep.margins.phase_crossovers)
      if (p.freq_hz >= r.window_lo_hz && p.freq_hz <= r.window_hi_hz) {
        r.phase_crossovers.push_back(p);
        if (-p.gain_margin_db > -att_db && r.phase_distance_deg > 0) {
          r.phase_distance_deg = 0.0;
          r.phase_distance_freq_hz = p.freq_hz;
        }
      }

    const std::string peak = "peak " + Db(r.peak_gain_db) + " at " + Hz(r.peak_freq_hz);
    if (r.peak_gain_db <= -att_db) {
      r.classification = CsiClass::kGainStabilised;
      r.reason = peak + " is at or below " + att_text;
    } else if (r.phase_distance_deg >= criteria.flex_phase_margin_deg) {
      r.classification = CsiClass::kPhaseStabilised;
      r.reason = peak + " is above " + att_text + "; there the phase stays " + Fmt(r.phase_distance_deg, 1) +
                 " deg or more from -180 deg (needs " + Fmt(criteria.flex_phase_margin_deg, 1) + " deg)";
    } else {
      r.classification = CsiClass::kViolation;
      r.reason = peak + " is above " + att_text + " and the phase comes within " + Fmt(r.phase_distance_deg, 1) +
                 " deg of -180 deg at " + Hz(r.phase_distance_freq_hz) + " (phase stabilisation needs " +
                 Fmt(criteria.flex_phase_margin_deg, 1) + " deg)";
    }
    r.pass = r.classification != CsiClass::kViolation;
    if (!r.pass)
      rep.violations.push_back("bending mode '" + r.name + "' (" + Hz(r.mode_freq_hz) + "): " + r.reason +
                               "; criteria " + criteria.Describe("flex_gain_attenuation_db") + " attenuation, " +
                               criteria.Describe("flex_phase_margin_deg") + " phase");
    rep.modes.push_back(std::move(r));
  }

  // Rigid body: every crossover outside the mode windows.
  for (const auto& g : rep.margins.gain_crossovers) {
    if (in_any_window(g.freq_hz)) continue;
    rep.rigid.push_back({"phase margin", g.freq_hz, std::abs(g.phase_margin_deg), criteria.rigid_phase_margin_deg,
                         std::abs(g.phase_margin_deg) >= criteria.rigid_phase_margin_deg});
  }
  for (const auto& p : rep.margins.phase_crossovers) {
    if (in_any_window(p.freq_hz)) continue;
    if (p.gain_margin_db >= 0)
      rep.rigid.push_back({"gain margin (high frequency)", p.freq_hz, p.gain_margin_db, criteria.rigid_gain_margin_db,
                           p.gain_margin_db >= criteria.rigid_gain_margin_db});
    else
      rep.rigid.push_back({"gain margin (low frequency, aerodynamic)", p.freq_hz, -p.gain_margin_db,
                           criteria.aero_gain_margin_db, -p.gain_margin_db >= criteria.aero_gain_margin_db});
  }
  std::stable_sort(rep.rigid.begin(), rep.rigid.end(),
                   [](const CsiRigidCheck& x, const CsiRigidCheck& y) { return x.freq_hz < y.freq_hz; });
  for (const auto& c : rep.rigid) {
    if (c.pass) continue;
    const bool pm = c.kind == "phase margin";
    const std::string field = pm ? "rigid_phase_margin_deg"
                              : c.kind == "gain margin (high frequency)" ? "rigid_gain_margin_db"
                                                                         : "aero_gain_margin_db";
    rep.violations.push_back("rigid body " + c.kind + " " + Fmt(c.value, pm ? 1 : 2) + (pm ? " deg" : " dB") +
                             " at " + Hz(c.freq_hz) + " is below " + criteria.Describe(field));
  }
  if (!rep.closed_loop_stable)
    rep.violations.push_back("closed loop not stable: " + std::to_string(rep.margins.closed_loop_unstable_poles) +
                             " poles in the right half plane, " +
                             std::to_string(rep.margins.closed_loop_imaginary_axis_poles) + " within round-off of the imaginary axis");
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
    std::string value = "peak " + Db(m.peak_gain_db) + ", phase " + Fmt(m.peak_phase_deg, 1) + " deg";
    if (std::isfinite(m.phase_distance_deg)) value += ", " + Fmt(m.phase_distance_deg, 1) + " deg from -180";
    md << "| mode " << m.name << " (" << CsiClassName(m.classification) << ") | " << Hz(m.peak_freq_hz) << " | "
       << value << " | peak <= -" << c.Describe("flex_gain_attenuation_db") << " or phase distance >= "
       << c.Describe("flex_phase_margin_deg") << " | " << (m.pass ? "pass" : "**FAIL**") << " |\n";
  }
  for (const auto& k : r.rigid) {
    const bool pm = k.kind == "phase margin";
    const std::string field = pm ? "rigid_phase_margin_deg"
                              : k.kind == "gain margin (high frequency)" ? "rigid_gain_margin_db"
                                                                         : "aero_gain_margin_db";
    md << "| rigid " << k.kind << " | " << Hz(k.freq_hz) << " | " << Fmt(k.value, pm ? 1 : 2) << (pm ? " deg" : " dB")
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
