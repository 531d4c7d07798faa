#pragma once
// The named steps of AnalyzeCsi (analysis/csi.h), each with its own contract
// and its own tests (tests/analysis/test_csi_steps.cpp). AnalyzeCsi checks
// its inputs, builds the loop's response, and then, for each bending mode:
//
//   ModeWindow            the mode's frequency window, narrowed by its
//                         neighbours
//   WindowGridPoints      how many log-spaced points resolve the mode there
//   ScanWindow            |L| on that grid: the sampled peak and the
//                         smallest phase distance from -180 deg above the
//                         attenuation level
//   RefinePeak            the peak refined between its neighbouring samples
//   (re-read exactly)     when the scan used a reduced form of L, the peak's
//                         L and the phase distance come from the exact L
//   AddWindowCrossovers   the loop's crossovers (margins.h) inside the
//                         window, which can only lower the phase distance
//   ClassifyMode          gain-stabilised, phase-stabilised or violation,
//                         with the sentence that says why
//
// then, for the loop:
//
//   RigidBodyChecks       every crossover outside the mode windows against
//                         its rigid-body criterion
//   CsiViolations         one line per failed mode, rigid check and an
//                         unstable closed loop
//
// Frequencies are in Hz, gains in dB (20 log10 |L|) unless the name says
// otherwise, phases in degrees.

#include <complex>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "analysis/csi.h"
#include "analysis/margins.h"

namespace lvlin::csi_steps {

/// L(j 2 pi f) of the loop at f in Hz (its scan form or its exact response).
using LoopAtHz = std::function<std::complex<double>(double f_hz)>;

/// The number formats of CSI reasons, violations and report.md.
std::string Fixed(double v, int decimals);  ///< fixed-point, `decimals` digits
std::string FormatDb(double db);            ///< "+3.2 dB", "-6.0 dB" (one decimal, signed above 0)
std::string FormatHz(double f_hz);          ///< "4.800 Hz" below 10 Hz, "12.50 Hz" from 10 Hz

/// arg L in degrees, (-180, 180].
double PhaseDeg(std::complex<double> l);
/// How far the phase of L is from -180 deg: |arg L + 180 deg| wrapped into
/// [0, 180] deg.
double PhaseDistanceDeg(std::complex<double> l);

/// A frequency band [lo_hz, hi_hz], Hz.
struct FrequencyWindow {
  double lo_hz = 0.0, hi_hz = 0.0;
  bool Contains(double f_hz) const { return f_hz >= lo_hz && f_hz <= hi_hz; }
};

/// The window of the mode at `f_hz`: [f / window_ratio, f * window_ratio],
/// the lower end raised to sqrt(g f) for every mode g below f and the upper
/// end lowered to sqrt(g f) for every g above f (g within a relative 1e-9 of
/// f is f itself), so neighbouring windows meet at their geometric mean and
/// never overlap. `mode_freqs_hz` in any order, f among them or not.
FrequencyWindow ModeWindow(double f_hz, const std::vector<double>& mode_freqs_hz, double window_ratio);

/// True if `f_hz` lies in the window (ends included) of some mode.
bool InAnyModeWindow(double f_hz, const std::vector<CsiMode>& modes, double window_ratio);

/// Points of the window's log grid: the spacing in ln f is at most
/// `max_log_step` and at most damping/5 (damping taken as at least 1e-4),
/// so a mode's half-power band (2 zeta wide in ln f) holds >= 10 points;
/// ceil(span / step) + 1, clamped to [3, 40001].
int WindowGridPoints(const FrequencyWindow& window, double damping_ratio, double max_log_step);

/// |L| sampled over a mode window.
struct WindowScan {
  std::vector<double> ln_f;  ///< ln(f / 1 Hz), `points` evenly from ln lo_hz to ln hi_hz
  std::vector<double> gain;  ///< |L| at each (absolute, not dB)
  int peak_index = 0;        ///< the first sample of the largest gain
  /// The smallest |arg L + 180 deg| (wrapped to [0, 180]) over the samples
  /// with 20 log10 |L| > -attenuation_db (the first one if tied); +inf and
  /// 0 Hz if there is none.
  double phase_distance_deg = std::numeric_limits<double>::infinity();
  double phase_distance_freq_hz = 0.0;
  /// The sampled peak is the window's first or last point: the loop gain
  /// there is set by something else than the mode.
  bool PeakOnEdge() const { return peak_index == 0 || peak_index + 1 == static_cast<int>(gain.size()); }
};

/// Samples `loop` on `points` (>= 2) log-spaced frequencies of `window`.
WindowScan ScanWindow(const LoopAtHz& loop, const FrequencyWindow& window, int points, double attenuation_db);

/// The peak of |L| in a window.
struct WindowPeak {
  double ln_f = 0.0;        ///< ln(f / 1 Hz)
  std::complex<double> l;   ///< L there, from the loop given to RefinePeak
};

/// Golden-section search for the largest |L| in ln f between the samples
/// either side of scan.peak_index (at most 60 steps, down to a bracket of
/// 1e-13), the result the bracket's midpoint; if |L| there is below the
/// sampled peak (a flat or ragged top), the sampled peak instead.
WindowPeak RefinePeak(const LoopAtHz& loop, const WindowScan& scan);

/// Adds the crossovers of `margins` inside [r.window_lo_hz, r.window_hi_hz]
/// to r.gain_crossovers / r.phase_crossovers (in their order) and lowers
/// r.phase_distance_deg to what they prove: |phase margin| at a gain
/// crossover, 0 at a phase crossover whose gain -GM is above
/// -attenuation_db; r.phase_distance_freq_hz follows.
void AddWindowCrossovers(const LoopMargins& margins, double attenuation_db, CsiModeResult& r);

/// Sets r.classification, r.pass and r.reason from r.peak_gain_db and
/// r.phase_distance_deg: gain-stabilised when the peak is at or below
/// -flex_gain_attenuation_db, else phase-stabilised when the phase distance
/// is at least flex_phase_margin_deg, else a violation; the reason quotes
/// the peak and the deciding numbers ("peak -10.0 dB at 5.000 Hz is at or
/// below -6.0 dB").
void ClassifyMode(const CsiCriteria& criteria, CsiModeResult& r);

/// The rigid-body checks (csi.h, "Rigid body") of every crossover of
/// `margins` outside all mode windows, ascending in frequency (gain
/// crossovers before phase crossovers at the same frequency): a gain
/// crossover's |PM| against rigid_phase_margin_deg, a phase crossover with
/// GM >= 0 against rigid_gain_margin_db, one with GM < 0 its -GM against
/// aero_gain_margin_db.
std::vector<CsiRigidCheck> RigidBodyChecks(const LoopMargins& margins, const std::vector<CsiMode>& modes,
                                           const CsiCriteria& criteria, double window_ratio);

/// One line per failed check of `report` (its modes, its rigid checks, then
/// its closed loop if not stable), with the numbers, the criterion and
/// whether the case or lvlin set it.
std::vector<std::string> CsiViolations(const CsiReport& report);

}  // namespace lvlin::csi_steps
