#include "app/loop_verdict.h"

#include <algorithm>
#include <cmath>

namespace lvlin {
namespace {

// The smaller of a binding margin and a candidate, with its frequency.
void Bind(double value, double freq_hz, double& margin, double& margin_freq_hz) {
  if (value < margin) {
    margin = value;
    margin_freq_hz = freq_hz;
  }
}

// Delay margin of the gain crossover at `freq_hz` (the binding one).
double DelayAt(const LoopMargins& m, double freq_hz) {
  for (const GainCrossover& g : m.gain_crossovers)
    if (g.freq_hz == freq_hz) return g.delay_margin_s;
  return LoopVerdict::kNone;
}

// Margins over every crossing of the loop (actuator loops).
void BindAllCrossings(const LoopMargins& m, LoopVerdict& v) {
  for (const GainCrossover& g : m.gain_crossovers) Bind(g.phase_margin_deg, g.freq_hz, v.phase_margin_deg, v.phase_margin_freq_hz);
  for (const PhaseCrossover& p : m.phase_crossovers) {
    if (p.gain_margin_db >= 0) Bind(p.gain_margin_db, p.freq_hz, v.gain_margin_hf_db, v.gain_margin_hf_freq_hz);
    else Bind(-p.gain_margin_db, p.freq_hz, v.gain_margin_lf_db, v.gain_margin_lf_freq_hz);
  }
}

// Margins of the CSI step's rigid-body checks (GNC loops), and the modes.
void BindCsi(const CsiReport& csi, LoopVerdict& v) {
  for (const CsiRigidCheck& r : csi.rigid) {
    if (r.kind == "phase margin") Bind(r.value, r.freq_hz, v.phase_margin_deg, v.phase_margin_freq_hz);
    else if (r.kind.rfind("gain margin (high", 0) == 0) Bind(r.value, r.freq_hz, v.gain_margin_hf_db, v.gain_margin_hf_freq_hz);
    else Bind(r.value, r.freq_hz, v.gain_margin_lf_db, v.gain_margin_lf_freq_hz);
  }
  for (const CsiModeResult& m : csi.modes)
    v.modes.push_back({m.name, m.mode_freq_hz, m.peak_freq_hz, m.peak_gain_db, m.peak_phase_deg, m.phase_distance_deg,
                       std::string(CsiClassName(m.classification)), m.pass});
  v.violations = static_cast<int>(csi.violations.size());
  v.pass = csi.pass;
}

}  // namespace

std::vector<LoopVerdict> LoopVerdicts(const RunCaseResult& result) {
  std::vector<LoopVerdict> out;
  std::size_t next_csi = 0;  // the CSI step checks the gnc.* loops in loop order
  for (std::size_t i = 0; i < result.loops.size(); ++i) {
    LoopVerdict v;
    v.loop = result.loops[i].spec.name;
    const LoopMargins& m = result.report.loops.at(i).margins;
    v.closed_loop_stable = m.closed_loop_stable;
    if (v.loop.rfind("gnc.", 0) == 0 && next_csi < result.csi.size()) {
      BindCsi(result.csi[next_csi++], v);
    } else {
      BindAllCrossings(m, v);
      v.violations = m.closed_loop_stable ? 0 : 1;
      v.pass = m.closed_loop_stable;
    }
    v.delay_margin_s = DelayAt(m, v.phase_margin_freq_hz);
    if (const std::optional<LoopDiskMargin>& disk = result.report.loops.at(i).disk) {
      v.disk_alpha = disk->margin.alpha;
      v.disk_gain_margin_low_db = disk->margin.gain_margin_lower_db;
      v.disk_gain_margin_high_db = disk->margin.gain_margin_upper_db;
      v.disk_phase_margin_deg = disk->margin.phase_margin_deg;
      v.disk_freq_hz = disk->margin.freq_hz;
    }
    out.push_back(std::move(v));
  }
  return out;
}

bool AllPass(const std::vector<LoopVerdict>& verdicts) {
  return std::all_of(verdicts.begin(), verdicts.end(), [](const LoopVerdict& v) { return v.pass; });
}

}  // namespace lvlin
