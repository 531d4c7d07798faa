#pragma once
// LoopVerdict: one loop of one analysed vehicle at one flight time, reduced
// to the numbers a campaign table holds (a sweep row, a Monte Carlo column
// group): the binding margins, closed-loop stability, the bending-mode
// verdicts and pass/fail against the case's [criteria].
//
// Binding margins, GNC loops (`gnc.*`, checked by the CSI step): the
// rigid-body checks of analysis/csi.h, the smallest of each kind: phase
// margin (deg) and its delay margin (s), the high-frequency gain margin
// (gain increase, dB) and the low-frequency, aerodynamic gain margin (gain
// reduction, dB, as a positive number). Other loops (the actuator loops):
// the same three over every crossing of the loop. A kind with no crossing
// is +inf ("inf" in tables: no crossing, nothing binds).
//
// Disk margin (analysis/disk_margins.h) of the loop alone, at the case's
// skew: the disk size alpha, the gain margins it guarantees in each
// direction (dB; low <= 0 <= high) and the phase margin (deg), with the
// frequency where it binds. A closed loop that is unstable has none
// (alpha = 0, margins 0). It is reported beside the verdict, not part of it:
// [criteria] has no disk-margin requirement.
//
// Verdict: a GNC loop passes when its CSI check passes (closed loop stable,
// every bending mode gain- or phase-stabilised, every rigid margin met); any
// other loop passes when its closed loop is stable.

#include <limits>
#include <string>
#include <vector>

#include "app/run_case.h"

namespace lvlin {

/// One bending mode's verdict in a GNC loop.
struct ModeVerdict {
  std::string mode;             ///< "mode.pitch1"
  double freq_hz = 0.0;         ///< the loop model's eigenvalue
  double peak_freq_hz = 0.0;
  double peak_gain_db = 0.0;    ///< max |L| in the mode's window
  double peak_phase_deg = 0.0;  ///< arg L there, in (-180, 180]: the peak's place on the Nichols chart
  double phase_distance_deg = std::numeric_limits<double>::infinity();
  std::string classification;   ///< gain-stabilised | phase-stabilised | violation
  bool pass = false;
};

struct LoopVerdict {
  std::string loop;
  bool closed_loop_stable = false;
  static constexpr double kNone = std::numeric_limits<double>::infinity();
  double phase_margin_deg = kNone, phase_margin_freq_hz = 0.0, delay_margin_s = kNone;
  double gain_margin_hf_db = kNone, gain_margin_hf_freq_hz = 0.0;
  double gain_margin_lf_db = kNone, gain_margin_lf_freq_hz = 0.0;
  double disk_alpha = 0.0, disk_gain_margin_low_db = 0.0, disk_gain_margin_high_db = 0.0;
  double disk_phase_margin_deg = 0.0, disk_freq_hz = 0.0;
  std::vector<ModeVerdict> modes;  ///< GNC loops only
  int violations = 0;              ///< failed checks (CSI) or 1 for an unstable closed loop
  bool pass = false;
};

/// One verdict per loop of `result`, in the order of result.loops.
std::vector<LoopVerdict> LoopVerdicts(const RunCaseResult& result);

/// True when every verdict passes.
bool AllPass(const std::vector<LoopVerdict>& verdicts);

}  // namespace lvlin
