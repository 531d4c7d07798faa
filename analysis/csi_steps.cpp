#include "analysis/csi_steps.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>

namespace lvlin::csi_steps {

std::string Fixed(double v, int decimals) {
  std::ostringstream os;
  os.setf(std::ios::fixed);
  os.precision(decimals);
  os << v;
  return os.str();
}

std::string FormatDb(double db) { return (db > 0 ? "+" : "") + Fixed(db, 1) + " dB"; }

std::string FormatHz(double f_hz) { return Fixed(f_hz, f_hz < 10 ? 3 : 2) + " Hz"; }

double PhaseDeg(std::complex<double> l) { return std::arg(l) * 180.0 / std::numbers::pi; }

double PhaseDistanceDeg(std::complex<double> l) {
  const double x = PhaseDeg(l) + 180.0;  // (0, 360]
  return std::min(std::abs(x), std::abs(360.0 - x));
}

FrequencyWindow ModeWindow(double f_hz, const std::vector<double>& mode_freqs_hz, double window_ratio) {
  FrequencyWindow w{f_hz / window_ratio, f_hz * window_ratio};
  for (double g : mode_freqs_hz) {
    if (g < f_hz * (1 - 1e-9)) w.lo_hz = std::max(w.lo_hz, std::sqrt(g * f_hz));
    if (g > f_hz * (1 + 1e-9)) w.hi_hz = std::min(w.hi_hz, std::sqrt(g * f_hz));
  }
  return w;
}

bool InAnyModeWindow(double f_hz, const std::vector<CsiMode>& modes, double window_ratio) {
  std::vector<double> freqs;
  for (const auto& m : modes) freqs.push_back(m.freq_hz);
  for (const auto& m : modes)
    if (ModeWindow(m.freq_hz, freqs, window_ratio).Contains(f_hz)) return true;
  return false;
}

int WindowGridPoints(const FrequencyWindow& window, double damping_ratio, double max_log_step) {
  const double span = std::log(window.hi_hz / window.lo_hz);
  const double step = std::min(max_log_step, std::max(damping_ratio, 1e-4) / 5.0);
  return std::clamp(static_cast<int>(std::ceil(span / step)) + 1, 3, 40001);
}

WindowScan ScanWindow(const LoopAtHz& loop, const FrequencyWindow& window, int points, double attenuation_db) {
  const double span = std::log(window.hi_hz / window.lo_hz);
  const auto n = static_cast<std::size_t>(points);
  WindowScan scan;
  scan.ln_f.resize(n);
  scan.gain.resize(n);
  for (int k = 0; k < points; ++k) {
    const auto uk = static_cast<std::size_t>(k);
    scan.ln_f[uk] = std::log(window.lo_hz) + span * k / (points - 1);
    const std::complex<double> l = loop(std::exp(scan.ln_f[uk]));
    scan.gain[uk] = std::abs(l);
    if (scan.gain[uk] > scan.gain[static_cast<std::size_t>(scan.peak_index)]) scan.peak_index = k;
    if (20 * std::log10(scan.gain[uk]) > -attenuation_db) {
      const double d = PhaseDistanceDeg(l);
      if (d < scan.phase_distance_deg) {
        scan.phase_distance_deg = d;
        scan.phase_distance_freq_hz = std::exp(scan.ln_f[uk]);
      }
    }
  }
  return scan;
}

WindowPeak RefinePeak(const LoopAtHz& loop, const WindowScan& scan) {
  const int n = static_cast<int>(scan.ln_f.size());
  const int imax = scan.peak_index;
  double a = scan.ln_f[static_cast<std::size_t>(std::max(imax - 1, 0))];
  double b = scan.ln_f[static_cast<std::size_t>(std::min(imax + 1, n - 1))];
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
  WindowPeak peak{0.5 * (a + b), {}};
  peak.l = loop(std::exp(peak.ln_f));
  if (std::abs(peak.l) < scan.gain[static_cast<std::size_t>(imax)]) {  // flat top: keep the sample
    peak.ln_f = scan.ln_f[static_cast<std::size_t>(imax)];
    peak.l = loop(std::exp(peak.ln_f));
  }
  return peak;
}

void AddWindowCrossovers(const LoopMargins& margins, double attenuation_db, CsiModeResult& r) {
  const FrequencyWindow window{r.window_lo_hz, r.window_hi_hz};
  for (const auto& g : margins.gain_crossovers)
    if (window.Contains(g.freq_hz)) {
      r.gain_crossovers.push_back(g);
      if (std::abs(g.phase_margin_deg) < r.phase_distance_deg) {
        r.phase_distance_deg = std::abs(g.phase_margin_deg);
        r.phase_distance_freq_hz = g.freq_hz;
      }
    }
  for (const auto& p : margins.phase_crossovers)
    if (window.Contains(p.freq_hz)) {
      r.phase_crossovers.push_back(p);
      if (-p.gain_margin_db > -attenuation_db && r.phase_distance_deg > 0) {
        r.phase_distance_deg = 0.0;
        r.phase_distance_freq_hz = p.freq_hz;
      }
    }
}

void ClassifyMode(const CsiCriteria& criteria, CsiModeResult& r) {
  const double att_db = criteria.flex_gain_attenuation_db;
  const std::string att_text = FormatDb(-att_db);
  const std::string need = Fixed(criteria.flex_phase_margin_deg, 1) + " deg";
  const std::string peak = "peak " + FormatDb(r.peak_gain_db) + " at " + FormatHz(r.peak_freq_hz);
  if (r.peak_gain_db <= -att_db) {
    r.classification = CsiClass::kGainStabilised;
    r.reason = peak + " is at or below " + att_text;
  } else if (r.phase_distance_deg >= criteria.flex_phase_margin_deg) {
    r.classification = CsiClass::kPhaseStabilised;
    r.reason = peak + " is above " + att_text + "; there the phase stays " + Fixed(r.phase_distance_deg, 1) +
               " deg or more from -180 deg (needs " + need + ")";
  } else {
    r.classification = CsiClass::kViolation;
    r.reason = peak + " is above " + att_text + " and the phase comes within " + Fixed(r.phase_distance_deg, 1) +
               " deg of -180 deg at " + FormatHz(r.phase_distance_freq_hz) + " (phase stabilisation needs " +
               need + ")";
  }
  r.pass = r.classification != CsiClass::kViolation;
}

std::vector<CsiRigidCheck> RigidBodyChecks(const LoopMargins& margins, const std::vector<CsiMode>& modes,
                                           const CsiCriteria& criteria, double window_ratio) {
  std::vector<CsiRigidCheck> rigid;
  for (const auto& g : margins.gain_crossovers) {
    if (InAnyModeWindow(g.freq_hz, modes, window_ratio)) continue;
    rigid.push_back({"phase margin", g.freq_hz, std::abs(g.phase_margin_deg), criteria.rigid_phase_margin_deg,
                     std::abs(g.phase_margin_deg) >= criteria.rigid_phase_margin_deg});
  }
  for (const auto& p : margins.phase_crossovers) {
    if (InAnyModeWindow(p.freq_hz, modes, window_ratio)) continue;
    if (p.gain_margin_db >= 0)
      rigid.push_back({"gain margin (high frequency)", p.freq_hz, p.gain_margin_db, criteria.rigid_gain_margin_db,
                       p.gain_margin_db >= criteria.rigid_gain_margin_db});
    else
      rigid.push_back({"gain margin (low frequency, aerodynamic)", p.freq_hz, -p.gain_margin_db,
                       criteria.aero_gain_margin_db, -p.gain_margin_db >= criteria.aero_gain_margin_db});
  }
  std::stable_sort(rigid.begin(), rigid.end(),
                   [](const CsiRigidCheck& x, const CsiRigidCheck& y) { return x.freq_hz < y.freq_hz; });
  return rigid;
}

std::vector<std::string> CsiViolations(const CsiReport& report) {
  const CsiCriteria& criteria = report.criteria;
  std::vector<std::string> violations;
  for (const auto& m : report.modes)
    if (!m.pass)
      violations.push_back("bending mode '" + m.name + "' (" + FormatHz(m.mode_freq_hz) + "): " + m.reason +
                           "; criteria " + criteria.Describe("flex_gain_attenuation_db") + " attenuation, " +
                           criteria.Describe("flex_phase_margin_deg") + " phase");
  for (const auto& c : report.rigid) {
    if (c.pass) continue;
    const bool pm = c.kind == "phase margin";
    const std::string field = pm                                       ? "rigid_phase_margin_deg"
                              : c.kind == "gain margin (high frequency)" ? "rigid_gain_margin_db"
                                                                         : "aero_gain_margin_db";
    violations.push_back("rigid body " + c.kind + " " + Fixed(c.value, pm ? 1 : 2) + (pm ? " deg" : " dB") +
                         " at " + FormatHz(c.freq_hz) + " is below " + criteria.Describe(field));
  }
  if (!report.closed_loop_stable)
    violations.push_back("closed loop not stable: " + std::to_string(report.margins.closed_loop_unstable_poles) +
                         " poles in the right half plane, " +
                         std::to_string(report.margins.closed_loop_imaginary_axis_poles) +
                         " within round-off of the imaginary axis");
  return violations;
}

}  // namespace lvlin::csi_steps
