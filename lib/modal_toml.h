#pragma once
// The `[modes]` section of a case file: which stations the modal data are
// given at, and one entry per flight condition pointing to a CSV table
// (modal_data.h) or a Nastran punch file (nastran_punch.h). Paths are
// relative to the TOML file.
//
//     [modes]
//     stations = ["pivot", "piston1.anchor", "piston2.anchor", "imu", "slice01"]
//     load_stations = ["sta12"]        # optional; needs bending_moment rows (CSV only)
//
//     [modes.punch]                    # mapping shared by the punch conditions
//     grids = { pivot = 1212, "piston1.anchor" = 1180, "piston2.anchor" = 1181,
//               imu = 966, slice01 = 1200 }       # station -> grid id
//     pitch = { displacement = "T3", slope = "-R2" }  # the defaults
//     yaw   = { displacement = "T2", slope = "R3" }   # the defaults
//     damping_ratio = 0.005            # default for every punch mode
//     mode_count = 12                  # optional: eigenvectors the file must hold
//     modes = [ { mode = 7, name = "pitch1", plane = "pitch" },      # optional
//               { mode = 8, name = "yaw1", plane = "yaw", damping_ratio = 0.01,
//                 generalized_mass_kg = 1.0 } ]
//
//     [[modes.condition]]
//     flight_time_s = 0.5
//     csv = "modes/t000.csv"
//     [[modes.condition]]
//     flight_time_s = 72.0
//     punch = "modes/t072.pch"
//     punch_modes = [ { mode = 9, name = "pitch1", plane = "pitch" } ]  # optional,
//                                      # overrides modes.punch.modes here
//
//     [[modes.condition]]              # or inline, one table per mode:
//     flight_time_s = 150.0
//     [[modes.condition.mode]]
//     name = "pitch1"
//     plane = "pitch"
//     freq_hz = 6.5                    # or omega_rad_s
//     damping_ratio = 0.005
//     generalized_mass_kg = 1.0        # optional, default 1
//     displacement = [1.0, -0.3, ...]  # one per modes.stations entry
//     slope = [-0.18, 0.02, ...]       # dw/dx_B, one per station
//     bending_moment = [...]           # one per load station (if any)
//
//     [modes.adjust.pitch1]            # optional, per mode, in every condition:
//     freq_scale = 1.05                # f -> f freq_scale + freq_offset_hz (> 0)
//     freq_offset_hz = 0.0
//     damping_scale = 2.0              # zeta -> zeta damping_scale + damping_offset (>= 0)
//     damping_offset = 0.0
//   (a what-if on one mode, and what a Monte Carlo dispersion of
//   `modes.pitch1.freq_hz` or `modes.pitch1.damping_ratio` writes,
//   app/dispersion.h; the mode must exist in every condition)
//
// A condition has exactly one of `csv`, `punch` and `mode` tables. Everything is checked by
// ValidateModalData afterwards. Errors: InputError naming the TOML file, the
// line and the dotted key.

#include <filesystem>

#include "lib/modal_data.h"
#include "lib/nastran_punch.h"
#include "lib/toml_reader.h"

namespace lvlin {

/// Reads the `[modes]` table `modes` of `doc` (the case loader passes
/// `root.Table("modes")`), loading the CSV and punch files it names (relative
/// to the document's folder). Every key it reads becomes known to `doc`, so
/// TomlDocument::RejectUnknownKeys() reports misspelt ones. Throws InputError.
ModalData ReadModalSection(const TomlTable& modes, const TomlDocument& doc);

/// Loads a modal index file (a TOML file holding only a `[modes]` table),
/// reads it and rejects unknown keys anywhere in the file. A whole case file
/// is read by the case loader, which calls ReadModalSection. Throws InputError.
ModalData LoadModalData(const std::filesystem::path& toml_file);

}  // namespace lvlin
