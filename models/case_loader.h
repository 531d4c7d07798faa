#pragma once
// Case files, the vehicle's part: a TOML description of a vehicle at a
// flight condition, loaded into the plant's parameter structs
// (models/vehicle_params.h). The sections the application reads from the
// same file (the analysis request [analysis], app/analysis_request.h; the
// criteria [criteria], app/case_criteria.h; the campaigns [sweep] and
// [montecarlo], app/case_file.h) are not read here; app/case_file.h
// LoadCaseFile reads the whole file, each section by its reader. The schema,
// every key with its unit and default, is documented in the README ("Case
// file schema"). A new key of the vehicle or its environment goes here.
//
// Conventions:
//   * SI units, the unit in the key name (`mass_kg`, `thrust_N`,
//     `station_m`); degrees and Hz only in keys ending in `_deg` / `_hz`,
//     converted to rad and rad/s here;
//   * tables (mass properties, thrust, aerodynamics, programmes, wind,
//     atmosphere) are either inline arrays named like their columns or a
//     CSV file (`csv = "file.csv"`, relative to the case file) whose header
//     uses the same column names;
//   * frames as in docs/design.md: I (x up, y east, z north), body stations in
//     metres from the aft end along x_B; wind direction meteorological (the
//     direction it blows FROM, clockwise from north).
//
// Everything is checked before anything runs: a TOML syntax error, a missing
// key, a wrong type, a non-physical value (non-positive mass, an inertia
// tensor that is not positive definite or violates the triangle inequality,
// non-finite numbers), an unsorted table, an unknown key (reported with the
// closest known one) or a signal name another layer read from the case
// (SignalNameUse) that the plant does not register throws InputError
// "file:line: key: message".

#include <filesystem>
#include <string>
#include <vector>

#include "lib/errors.h"
#include "lib/signals.h"
#include "models/vehicle_params.h"

namespace lvlin {

class TomlDocument;

/// A signal name written in the case (by the application's sections, e.g.
/// [analysis], app/analysis_request.h) and where it was written, so that it
/// can be checked against the plant's registry with its line.
struct SignalNameUse {
  std::string name;
  InputLocation where;
  /// "an input point" or "a loop opening" where the name receives an
  /// injection (a readout is refused there); empty for an output point.
  std::string injected_as;
};

/// Reads and checks the vehicle's sections of a case file (the application's
/// sections [analysis], [criteria], [sweep] and [montecarlo] are left
/// unchecked). `display_name` is the file name used in messages (default:
/// the path as given).
VehicleCase ReadCaseFile(const std::filesystem::path& toml, const std::string& display_name = {});

/// ReadCaseFile() on a parsed document. Sections another layer reads from
/// the same document (the application's, above) must have been read before:
/// the check for unknown keys runs at the end. `default_name` names the case
/// when it has no case.name.
VehicleCase ReadCaseDocument(const TomlDocument& doc, const std::string& default_name);

/// Checks every name against `registry` (a scalar signal or a group);
/// throws InputError at the name's location, e.g.
///   cases/liftoff.toml:88: analysis.outputs: unknown signal 'nozle.yaw'; closest known: nozzle.yaw ...
void CheckSignalNames(const std::vector<SignalNameUse>& names, const SignalRegistry& registry);

/// ReadCaseFile(), then builds the plant (models/launch_vehicle_plant.h) from
/// the case, which checks what the plant needs (its InputErrors get the case
/// file added).
VehicleCase LoadCase(const std::filesystem::path& toml);
/// LoadCase() on a parsed document (see ReadCaseDocument), then
/// CheckSignalNames() of `signal_names`, the names another layer read from
/// the same document, against the plant's registry.
VehicleCase LoadCaseDocument(const TomlDocument& doc, const std::string& default_name,
                             const std::vector<SignalNameUse>& signal_names = {});

}  // namespace lvlin
