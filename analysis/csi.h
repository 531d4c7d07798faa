#pragma once
// Control-structure interaction (CSI) check of one GNC open loop.
//
// The loop is L(s) = sign * G(output, input)(s) under unity negative feedback,
// exactly as in analysis/margins.h (sign = -1 at a GNC loop opening of the
// linearised launcher, whose own closure is u = +y). AnalyzeCsi runs in
// named steps, each with its contract in analysis/csi_steps.h.
//
// ## Bending modes
// Every bending mode i (name, frequency f_i, damping) owns a frequency window
// around f_i: [f_i / r, f_i * r] with r = `window_ratio`, narrowed to the
// geometric mean with the neighbouring modes so windows do not overlap. In
// its window, on a log grid fine enough to resolve the mode's half-power band
// (spacing in ln f at most damping/5), lvlin finds
//   - the peak gain |L| (dB), its frequency and the phase there,
//   - the gain crossovers (|L| = 1) and phase crossovers of margins.h that
//     fall in the window,
//   - the phase distance: over the part of the window where
//     |L| > -flex_gain_attenuation_db, the smallest |arg L + 180 deg|
//     (wrapped to [0, 180]); it is at most the |phase margin| of every
//     crossover in the window.
// Classification:
//   gain-stabilised   peak |L| <= -flex_gain_attenuation_db   (default -6 dB)
//   phase-stabilised  otherwise, if the phase distance >= flex_phase_margin_deg
//                     (default 30 deg): the mode's loop keeps out of the
//                     Nichols exclusion zone {|L| > -6 dB, |arg L + 180| < 30},
//                     so every crossover in the window has |phase margin| >= 30
//                     deg and every phase crossover there a gain margin of at
//                     least the attenuation;
//   violation         neither; `reason` says which number failed where.
// A peak on the window edge is flagged in `note`: the loop gain there is set
// by something else (rigid body, a neighbouring mode) and the mode's own
// contribution is buried.
//
// ## Rigid body
// Crossovers outside every mode window belong to the rigid body (and the
// actuator loop). Each is checked:
//   gain crossover                    |phase margin| >= rigid_phase_margin_deg
//   phase crossover with |L| < 1      gain margin >= rigid_gain_margin_db
//                                     (high-frequency, gain-increase margin)
//   phase crossover with |L| > 1      -gain margin >= aero_gain_margin_db
//                                     (low-frequency, gain-reduction margin of an
//                                     aerodynamically unstable vehicle; includes the
//                                     static crossover L(0) < 0)
// and the closed loop must be stable (margins.h eigenvalue verdict).
//
// ## Criteria
// The defaults (6 dB, 30 deg, 6 dB attenuation) are figures commonly quoted
// in launcher practice for which we found no primary requirements document
// (docs/references.md, "Margin vocabulary"): reports label every
// criterion the case did not set as "(lvlin default)".

#include <limits>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "analysis/eigen_table.h"
#include "analysis/margins.h"
#include "lib/linear_model.h"
#include "lib/modal_data.h"

namespace lvlin {

struct CsiCriteria {
  double flex_gain_attenuation_db = 6.0;  ///< gain-stabilised: peak |L| <= -this
  double flex_phase_margin_deg = 30.0;    ///< phase-stabilised: phase distance >= this
  double rigid_gain_margin_db = 6.0;      ///< high-frequency (gain-increase) margin
  double rigid_phase_margin_deg = 30.0;   ///< rigid-body phase margin
  double aero_gain_margin_db = 6.0;       ///< low-frequency (gain-reduction) margin, > 0
  /// Fields set by the user (names as above); the others are lvlin defaults.
  std::vector<std::string> user_set;

  /// The field names, in the order above (the case file's [criteria] keys).
  static const std::vector<std::string_view>& FieldNames();
  /// Sets `field` to `value` and marks it user-set; std::invalid_argument for
  /// an unknown field. (Reading the case file's table is the application's
  /// job: app/case_criteria.h.)
  void Set(std::string_view field, double value);

  bool IsDefault(std::string_view field) const;
  /// "6 dB (lvlin default)" or "9 dB (case)".
  std::string Describe(std::string_view field) const;
};

/// A bending mode to check in a loop.
struct CsiMode {
  std::string name;
  double freq_hz = 0.0;        ///< > 0
  double damping_ratio = 0.0;  ///< >= 0; sets the search grid's resolution
};

/// The modes of one plane of a flight condition (modal data frequencies).
std::vector<CsiMode> CsiModesFromModalCondition(const ModalCondition& condition, BendingPlane plane);

/// The oscillatory eigenvalues (positive imaginary part) whose most
/// participating state name starts with `state_prefix` ("mode03.eta" ->
/// "mode03"); the name is the state name up to its first '.'.
std::vector<CsiMode> CsiModesFromEigenTable(const std::vector<EigenEntry>& table,
                                            std::string_view state_prefix = "mode");

struct CsiOptions {
  /// Half-width of a mode window as a frequency ratio. 1.25 (+-25 %) covers
  /// the shift of a loop resonance from the modal-data frequency by the
  /// rigid-elastic coupling while staying clear of an octave-spaced neighbour.
  double window_ratio = 1.25;
  /// Upper bound of the grid spacing in ln(f); the spacing is also at most
  /// damping/5, so a mode's half-power band (2 zeta wide) holds >= 10 points.
  double max_log_step = 2e-3;
  /// Options for the crossover search (margins.h).
  MarginOptions margins;

  /// "" when usable, else the first bad field ("window_ratio must exceed
  /// 1, got 1"; a margins field as "margins.points_per_decade ..."). AnalyzeCsi
  /// throws std::invalid_argument with it.
  std::string Validate() const;
};

enum class CsiClass { kGainStabilised, kPhaseStabilised, kViolation };

/// "gain-stabilised", "phase-stabilised", "violation".
std::string_view CsiClassName(CsiClass c);

struct CsiModeResult {
  std::string name;
  double mode_freq_hz = 0.0;                 ///< as given
  double window_lo_hz = 0.0, window_hi_hz = 0.0;
  double peak_freq_hz = 0.0;
  double peak_gain_db = 0.0;                 ///< 20 log10 max |L| in the window
  double peak_phase_deg = 0.0;               ///< arg L at the peak, in (-180, 180]
  /// Smallest |arg L + 180| (deg) where |L| > -attenuation; +inf if nowhere.
  double phase_distance_deg = std::numeric_limits<double>::infinity();
  double phase_distance_freq_hz = 0.0;       ///< where it occurs (0 if nowhere)
  std::vector<GainCrossover> gain_crossovers;    ///< in the window
  std::vector<PhaseCrossover> phase_crossovers;  ///< in the window
  CsiClass classification = CsiClass::kViolation;
  bool pass = false;                         ///< classification != kViolation
  std::string reason;                        ///< one sentence with the deciding numbers
  std::string note;                          ///< e.g. peak on the window edge
};

/// One rigid-body check: a crossover against its criterion.
struct CsiRigidCheck {
  std::string kind;        ///< "phase margin", "gain margin (high frequency)", "gain margin (low frequency, aerodynamic)"
  double freq_hz = 0.0;
  double value = 0.0;      ///< deg for a phase margin, dB (>= 0 means ok direction) for gain margins
  double criterion = 0.0;  ///< same unit
  bool pass = false;
};

struct CsiReport {
  std::string input, output;
  double sign = 1.0;
  CsiCriteria criteria;
  LoopMargins margins;                  ///< all crossovers of the loop (margins.h)
  std::vector<CsiModeResult> modes;     ///< in the order given
  std::vector<CsiRigidCheck> rigid;     ///< ascending frequency
  bool closed_loop_stable = false;
  std::vector<std::string> violations;  ///< one line per failed check, with numbers and names
  bool pass = false;                    ///< no violation and closed loop stable
};

/// CSI check of L = sign * G(output, input) (0-based indices) for `modes`
/// (give the modes of the loop's plane). Throws std::invalid_argument for a
/// mode with non-positive frequency or negative damping, and what
/// ComputeLoopMargins throws.
CsiReport AnalyzeCsi(const LinearModel& model, int input, int output, double sign,
                     const std::vector<CsiMode>& modes, const CsiCriteria& criteria = {},
                     const CsiOptions& options = {});

/// The same check with the loop's margins already computed (by
/// ComputeLoopMargins with options.margins, as a caller that reports them
/// has), so the loop is not scanned twice. Throws std::invalid_argument when
/// `margins` name another loop than (input, output) of the model.
CsiReport AnalyzeCsi(const LinearModel& model, int input, int output, double sign,
                     const std::vector<CsiMode>& modes, const CsiCriteria& criteria, const CsiOptions& options,
                     LoopMargins margins);

/// A rectangle of the Nichols chart (phase deg, gain dB) the loop must keep
/// out of; it repeats every 360 deg of phase around -180 + k 360.
struct NicholsExclusionZone {
  std::string label;  ///< "rigid" or "flexible"
  double phase_min_deg = 0, phase_max_deg = 0;
  double gain_min_db = 0, gain_max_db = 0;  ///< gain_max_db = +inf for the flexible zone
};

/// The zones the criteria define:
///   rigid:    phase -180 +- rigid_phase_margin_deg, gain from -rigid_gain_margin_db
///             to +aero_gain_margin_db (a loop through it lacks a rigid margin);
///   flexible: phase -180 +- flex_phase_margin_deg, gain above
///             -flex_gain_attenuation_db (a mode through it is neither gain- nor
///             phase-stabilised).
std::vector<NicholsExclusionZone> CsiExclusionZones(const CsiCriteria& criteria);

/// Markdown section for report.md: the loop, then a pass/fail table with one
/// row per bending mode (name, class, peak, phase distance) and per rigid
/// check, criteria labelled "(lvlin default)" or "(case)", then the violations.
std::string CsiMarkdown(const CsiReport& report);

/// The same as JSON (numbers in Hz, dB, deg; +inf phase distance as null).
nlohmann::json CsiJson(const CsiReport& report);

}  // namespace lvlin
