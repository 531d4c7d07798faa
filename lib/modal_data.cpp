#include "lib/modal_data.h"

#include <numbers>
#include <cmath>
#include <fstream>
#include <map>
#include <optional>
#include <set>
#include <sstream>

#include "lib/errors.h"
#include "lib/format_number.h"
#include "lib/csv_reader.h"
#include "lib/parse_number.h"

namespace lvlin {
namespace {

std::string JoinNames(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

struct CsvRow {
  int line = 0;
  std::vector<std::string> values;  // one per mode
};

// The CSV form as read, before any meaning is given to its rows: the mode
// names of the header and every further row by its field name.
struct ModalCsvTable {
  std::string fname;                    // file name, for messages
  std::vector<std::string> mode_names;  // header order
  int header_line = 0;                  // 0 until the header is read
  std::map<std::string, CsvRow> rows;   // field name -> row

  // The row of a field the form requires; InputError "missing row" if absent.
  const CsvRow& Require(const std::string& field) const {
    const auto it = rows.find(field);
    if (it == rows.end()) throw InputError({fname, std::nullopt, field}, "missing row");
    return it->second;
  }
  // The row of an optional field, or null.
  const CsvRow* Find(const std::string& field) const {
    const auto it = rows.find(field);
    return it == rows.end() ? nullptr : &it->second;
  }
  // Mode j's value of a row as a finite number (lib/parse_number.h).
  double Number(const CsvRow& row, const std::string& field, std::size_t j) const {
    double v = 0;
    if (!ParseDouble(row.values[j], v))
      throw InputError({fname, row.line, field},
                       "mode " + mode_names[j] + ": not a number: '" + row.values[j] + "'");
    return v;
  }
};

// Step 1a, the header row: "field" then at least one mode name, each
// non-empty and unique.
void ParseModalCsvHeader(ModalCsvTable& table, int line_no, const std::string& field,
                         std::vector<std::string>& cells) {
  const std::string& fname = table.fname;
  if (field != "field")
    throw InputError({fname, line_no, field}, "the first row must be the header 'field,<mode name>,...'");
  if (cells.empty()) throw InputError({fname, line_no, "field"}, "the header names no mode");
  std::set<std::string> seen;
  for (const auto& n : cells) {
    if (n.empty()) throw InputError({fname, line_no, "field"}, "empty mode name in the header");
    if (!seen.insert(n).second) throw InputError({fname, line_no, "field"}, "duplicate mode name '" + n + "'");
  }
  table.mode_names = std::move(cells);
  table.header_line = line_no;
}

// Step 1b, a data row: one value per mode, its field not given before.
void ParseModalCsvRow(ModalCsvTable& table, int line_no, const std::string& field,
                      std::vector<std::string>& cells) {
  const std::string& fname = table.fname;
  if (cells.size() != table.mode_names.size())
    throw InputError({fname, line_no, field},
                     "expected " + Counted(table.mode_names.size(), "value") +
                         " (one per mode in the header), got " + std::to_string(cells.size()));
  if (const CsvRow* first = table.Find(field))
    throw InputError({fname, line_no, field},
                     "duplicate row (first given on line " + std::to_string(first->line) + ")");
  table.rows[field] = CsvRow{line_no, std::move(cells)};
}

// Step 1: the file split into the header and the rows by field name.
ModalCsvTable ReadModalCsvTable(const std::filesystem::path& file) {
  ModalCsvTable table;
  table.fname = file.string();
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError({table.fname, std::nullopt, ""}, "cannot open modal data file");
  for (CsvRecord& record : SplitCsvRecords(in, table.fname, {.comments = true, .trim = true})) {
    std::vector<std::string>& cells = record.fields;
    const std::string field = cells.front();
    cells.erase(cells.begin());
    if (table.header_line == 0)
      ParseModalCsvHeader(table, record.line, field, cells);
    else
      ParseModalCsvRow(table, record.line, field, cells);
  }
  if (table.header_line == 0) throw InputError({table.fname, std::nullopt, "field"}, "no header row, no modes");
  return table;
}

// Step 2: every row is a field of the form for the case's stations; an
// unknown one is named with what was expected.
void CheckModalCsvFields(const ModalCsvTable& table, const std::vector<std::string>& stations,
                         const std::vector<std::string>& load_stations) {
  const std::string& fname = table.fname;
  std::set<std::string> known = {"plane", "freq_hz", "omega_rad_s", "damping_ratio", "generalized_mass_kg"};
  for (const auto& s : stations) {
    known.insert("displacement." + s);
    known.insert("slope." + s);
  }
  for (const auto& s : load_stations) known.insert("bending_moment." + s);
  for (const auto& [field, row] : table.rows) {
    if (known.count(field)) continue;
    const auto dot = field.find('.');
    const std::string kind = field.substr(0, dot);
    if (dot != std::string::npos && (kind == "displacement" || kind == "slope"))
      throw InputError({fname, row.line, field},
                       "unknown station '" + field.substr(dot + 1) +
                           "' (the case's stations: " + JoinNames(stations) + ")");
    if (dot != std::string::npos && kind == "bending_moment")
      throw InputError({fname, row.line, field},
                       "unknown load station '" + field.substr(dot + 1) + "' (the case's load stations: " +
                           (load_stations.empty() ? std::string("none") : JoinNames(load_stations)) + ")");
    throw InputError({fname, row.line, field},
                     "unknown field (expected plane, freq_hz or omega_rad_s, damping_ratio, "
                     "generalized_mass_kg, displacement.<station>, slope.<station>, "
                     "bending_moment.<load station>)");
  }
}

// Step 3: the frequency row, given exactly once; true for freq_hz, false
// for omega_rad_s.
bool FrequencyRowIsHz(const ModalCsvTable& table) {
  const CsvRow* hz = table.Find("freq_hz");
  const CsvRow* omega = table.Find("omega_rad_s");
  if ((hz != nullptr) == (omega != nullptr))
    throw InputError({table.fname, hz ? omega->line : std::optional<int>{}, hz ? "omega_rad_s" : "freq_hz"},
                     hz ? "give the frequency once: freq_hz or omega_rad_s, not both"
                        : "missing row (give freq_hz or omega_rad_s)");
  return hz != nullptr;
}

// Step 4: each mode's name, plane, frequency (rad/s), damping and input
// generalised mass, checked; shape vectors sized for step 5.
std::vector<BendingMode> ReadModeScalars(const ModalCsvTable& table, bool freq_in_hz, std::size_t num_stations,
                                         std::size_t num_load_stations) {
  const std::string& fname = table.fname;
  const std::string freq_field = freq_in_hz ? "freq_hz" : "omega_rad_s";
  const CsvRow& plane_row = table.Require("plane");
  const CsvRow& freq_row = table.Require(freq_field);
  const CsvRow& damp_row = table.Require("damping_ratio");
  const CsvRow* mass_row = table.Find("generalized_mass_kg");
  std::vector<BendingMode> modes(table.mode_names.size());
  for (std::size_t j = 0; j < modes.size(); ++j) {
    BendingMode& m = modes[j];
    m.name = table.mode_names[j];
    const std::string& plane = plane_row.values[j];
    if (plane == "pitch") {
      m.plane = BendingPlane::kPitch;
    } else if (plane == "yaw") {
      m.plane = BendingPlane::kYaw;
    } else {
      throw InputError({fname, plane_row.line, "plane"},
                       "mode " + m.name + ": must be pitch or yaw, got '" + plane + "'");
    }
    const double f = table.Number(freq_row, freq_field, j);
    if (!(f > 0))
      throw InputError({fname, freq_row.line, freq_field},
                       "mode " + m.name + ": must be positive, got " + FormatNumber(f, 6));
    m.omega_rad_s = freq_in_hz ? 2.0 * std::numbers::pi * f : f;
    m.damping_ratio = table.Number(damp_row, "damping_ratio", j);
    if (m.damping_ratio < 0)
      throw InputError({fname, damp_row.line, "damping_ratio"},
                       "mode " + m.name + ": must be non-negative, got " + FormatNumber(m.damping_ratio, 6));
    if (mass_row) {
      m.input_generalized_mass_kg = table.Number(*mass_row, "generalized_mass_kg", j);
      if (!(m.input_generalized_mass_kg > 0))
        throw InputError({fname, mass_row->line, "generalized_mass_kg"},
                         "mode " + m.name + ": must be positive, got " + FormatNumber(m.input_generalized_mass_kg, 6));
    }
    m.displacement.resize(static_cast<Eigen::Index>(num_stations));
    m.slope.resize(static_cast<Eigen::Index>(num_stations));
    m.bending_moment.resize(static_cast<Eigen::Index>(num_load_stations));
  }
  return modes;
}

// Step 5: the shapes, as given (not yet mass-normalised), in the order of
// the case's stations: per station its displacement row, then its slope
// row; then the bending moment at each load station.
void ReadModeShapes(const ModalCsvTable& table, const std::vector<std::string>& stations,
                    const std::vector<std::string>& load_stations, std::vector<BendingMode>& modes) {
  for (std::size_t s = 0; s < stations.size(); ++s) {
    for (const char* kind : {"displacement.", "slope."}) {
      const std::string field = kind + stations[s];
      const CsvRow& row = table.Require(field);
      for (std::size_t j = 0; j < modes.size(); ++j) {
        Eigen::VectorXd& target = kind[0] == 'd' ? modes[j].displacement : modes[j].slope;
        target(static_cast<Eigen::Index>(s)) = table.Number(row, field, j);
      }
    }
  }
  for (std::size_t s = 0; s < load_stations.size(); ++s) {
    const std::string field = "bending_moment." + load_stations[s];
    const CsvRow& row = table.Require(field);
    for (std::size_t j = 0; j < modes.size(); ++j)
      modes[j].bending_moment(static_cast<Eigen::Index>(s)) = table.Number(row, field, j);
  }
}

}  // namespace

std::string_view BendingPlaneName(BendingPlane plane) {
  return plane == BendingPlane::kPitch ? "pitch" : "yaw";
}

int ModalCondition::NumModes(BendingPlane plane) const {
  int n = 0;
  for (const auto& m : modes) n += (m.plane == plane);
  return n;
}

int ModalData::StationIndex(std::string_view name) const {
  for (std::size_t i = 0; i < stations.size(); ++i)
    if (stations[i] == name) return static_cast<int>(i);
  return -1;
}

int ModalData::LoadStationIndex(std::string_view name) const {
  for (std::size_t i = 0; i < load_stations.size(); ++i)
    if (load_stations[i] == name) return static_cast<int>(i);
  return -1;
}

void NormalizeToUnitModalMass(BendingMode& mode) {
  const double scale = 1.0 / std::sqrt(mode.input_generalized_mass_kg);
  mode.displacement *= scale;
  mode.slope *= scale;
  mode.bending_moment *= scale;
}

ModalCondition ReadModalCsv(const std::filesystem::path& file, double flight_time_s,
                            const std::vector<std::string>& stations,
                            const std::vector<std::string>& load_stations) {
  const ModalCsvTable table = ReadModalCsvTable(file);
  CheckModalCsvFields(table, stations, load_stations);
  const bool freq_in_hz = FrequencyRowIsHz(table);
  ModalCondition cond;
  cond.flight_time_s = flight_time_s;
  cond.source = table.fname;
  cond.modes = ReadModeScalars(table, freq_in_hz, stations.size(), load_stations.size());
  ReadModeShapes(table, stations, load_stations, cond.modes);
  for (auto& m : cond.modes) NormalizeToUnitModalMass(m);
  return cond;
}

void ValidateModalData(const ModalData& data, const std::string& source) {
  if (data.conditions.empty()) throw InputError({source, std::nullopt, "modes"}, "no flight condition given");
  const auto& first = data.conditions.front();
  const auto ns = static_cast<Eigen::Index>(data.stations.size());
  const auto nl = static_cast<Eigen::Index>(data.load_stations.size());
  for (std::size_t k = 0; k < data.conditions.size(); ++k) {
    const ModalCondition& c = data.conditions[k];
    const std::string where = c.source.empty() ? source : c.source;
    if (k > 0 && !(c.flight_time_s > data.conditions[k - 1].flight_time_s))
      throw InputError({source, std::nullopt, "modes.condition"},
                       "flight times must be strictly increasing, got " +
                           FormatNumber(data.conditions[k - 1].flight_time_s, 6) + " s then " +
                           FormatNumber(c.flight_time_s, 6) + " s");
    for (BendingPlane p : {BendingPlane::kPitch, BendingPlane::kYaw})
      if (c.NumModes(p) != first.NumModes(p))
        throw InputError({where, std::nullopt, "modes"},
                         "t = " + FormatNumber(c.flight_time_s, 6) + " s has " +
                             Counted(static_cast<std::size_t>(c.NumModes(p)), std::string(BendingPlaneName(p)) + " mode") +
                             ", but t = " + FormatNumber(first.flight_time_s, 6) + " s has " +
                             std::to_string(first.NumModes(p)) +
                             " (every condition needs the same number per plane)");
    std::set<std::string> names;
    for (const auto& m : c.modes) {
      if (!names.insert(m.name).second)
        throw InputError({where, std::nullopt, m.name}, "duplicate mode name");
      if (!(m.omega_rad_s > 0))
        throw InputError({where, std::nullopt, m.name},
                         "frequency must be positive, got " + FormatNumber(m.omega_rad_s, 6) + " rad/s");
      if (!(m.damping_ratio >= 0))
        throw InputError({where, std::nullopt, m.name},
                         "damping ratio must be non-negative, got " + FormatNumber(m.damping_ratio, 6));
      if (m.displacement.size() != ns || m.slope.size() != ns)
        throw InputError({where, std::nullopt, m.name},
                         "shapes have " + std::to_string(m.displacement.size()) + " displacement and " +
                             std::to_string(m.slope.size()) + " slope values for " +
                             Counted(static_cast<std::size_t>(ns), "station"));
      if (m.bending_moment.size() != nl)
        throw InputError({where, std::nullopt, m.name},
                         "has " + std::to_string(m.bending_moment.size()) +
                             " bending-moment values for " + Counted(static_cast<std::size_t>(nl), "load station"));
    }
  }
}

}  // namespace lvlin
