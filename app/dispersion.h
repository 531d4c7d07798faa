#pragma once
// Dispersions of a Monte Carlo campaign: which case key a sample changes,
// how, and with what distribution (lib/distributions.h); and the dispersed
// case itself, made from the case file's text so that every key of the
// schema can be dispersed and every sample is a complete, standalone case.
//
//   [[montecarlo.dispersion]]
//   key = "thrust.misalignment_pitch_deg"   # a dotted path of the case schema
//   distribution = "gaussian"               # uniform | gaussian | grid | circle
//   apply = "set"                           # set (default) | offset | scale
//   mean = 0.0                              # gaussian; default: the nominal value (set), 0 (offset), 1 (scale)
//   sigma = 0.1                             # gaussian, >= 0
//   truncate = [-0.3, 0.3]                  # gaussian, optional [lo, hi] around the mean
//   min = -0.2                              # uniform, grid
//   max = 0.2                               # uniform, grid
//   count = 36                              # grid, circle: number of points
//   radius = 0.2                            # circle: pitch = r cos(2 pi k / count) ...
//   axis = "cos"                            # circle: cos | sin (... yaw = r sin)
//
// Keys: a number of the case (`piston1.loop.rate_gain_Ns_m`,
// `nozzles[2].thrust.misalignment_yaw_deg`) takes set, offset or scale; a
// table column (`mass.cg_station_m`, `aero.cn_alpha_1_rad`), inline or in
// the table's CSV file, takes offset or scale of every row. A key the case
// leaves at its default takes `set` only. A bending mode's frequency or
// damping ratio (`modes.pitch1.freq_hz`, `modes.yaw2.damping_ratio`) takes
// scale or offset (Hz for the frequency), applied in every flight condition
// through the case's [modes.adjust.<mode>] table (lib/modal_toml.h). Values are in the key's unit
// (degrees for a `_deg` key): the case's own numbers are changed, and the
// case loader converts them as it always does.

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "lib/distributions.h"
#include "lib/errors.h"

namespace lvlin {

class TomlTable;

enum class DispersionApply { kSet, kOffset, kScale };

struct DispersionSpec {
  std::string key;  ///< dotted path in the case file
  DispersionApply apply = DispersionApply::kSet;
  Distribution distribution;
  InputLocation where;  ///< the [[montecarlo.dispersion]] entry
};

/// Reads the [[montecarlo.dispersion]] entries of `montecarlo`; `sampling`
/// is the campaign's (random or Latin hypercube). Throws InputError naming
/// the entry's line and key for impossible parameters.
/// `case_text` gives the nominal values (the default mean of a `set` Gaussian).
std::vector<DispersionSpec> ReadDispersions(const TomlTable& montecarlo, Sampling sampling,
                                            const std::string& case_text);

/// The case text with dispersion k applied with value values[k]; CSV tables
/// a dispersion changes are written inline, and every remaining relative
/// CSV path is made absolute against `case_dir`, so the text is a
/// standalone case file (without [montecarlo]; its [sweep] kept). Throws InputError at the dispersion's entry for a
/// key that is absent (offset, scale), not a number or a column, or a column
/// given `set`.
std::string DispersedCaseText(const std::string& case_text, const std::string& case_name,
                              const std::filesystem::path& case_dir, const std::vector<DispersionSpec>& dispersions,
                              const std::vector<double>& values);

/// The values of sample `sample` (one per dispersion, dimension = its index).
std::vector<double> DrawSample(const std::vector<DispersionSpec>& dispersions, std::uint64_t seed,
                               std::uint64_t sample, std::uint64_t sample_count);

/// The case key dispersion `d` writes: `modes.adjust.<mode>` for a mode's
/// frequency or damping ratio, the dispersion's own key otherwise.
std::string CaseKeyOf(const DispersionSpec& d);

/// "set", "offset", "scale".
std::string DispersionApplyName(DispersionApply apply);

}  // namespace lvlin
