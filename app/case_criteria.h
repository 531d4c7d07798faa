#pragma once
// The case file's [criteria] section: the CSI and margin criteria every loop
// verdict of `lvlin run` and the campaign commands is judged against
// (analysis/csi.h, CsiCriteria). All keys are optional; each is a number > 0.
//
//   [criteria]
//   flex_gain_attenuation_db = 6   # bending mode gain-stabilised: peak |L| <= -6 dB
//   flex_phase_margin_deg = 30     # otherwise phase-stabilised at >= 30 deg from -180
//   rigid_gain_margin_db = 6       # rigid-body gain margin (gain increase)
//   rigid_phase_margin_deg = 30    # rigid-body phase margin
//   aero_gain_margin_db = 6        # gain-reduction margin of an unstable airframe

#include "analysis/csi.h"

namespace lvlin {

class TomlTable;

/// Reads a `[criteria]` table. Throws InputError naming file, line and key
/// for a value that is not a positive number.
CsiCriteria ReadCsiCriteria(const TomlTable& criteria);

}  // namespace lvlin
