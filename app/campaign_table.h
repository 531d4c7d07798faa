#pragma once
// CampaignTable: the rows of a campaign (a sweep point and loop, a Monte
// Carlo sample) as CSV and JSON that a spreadsheet, pandas or MATLAB
// `readtable` opens directly.
//
// CSV: a header row of column names (units in the names: `_deg`, `_db`,
// `_hz`, `_s`), one row per record, RFC 4180 quoting; numbers in the
// shortest form that reads back to the same double (std::to_chars), `inf`
// for an infinite margin (no crossing), an empty field for a missing value.
// JSON: {"columns": [...], "rows": [{name: value, ...}, ...]}, infinite and
// missing numbers as null. The same rows always give the same bytes, which
// is what lets a merge of shards reproduce a single run.

#include <cstdint>
#include <filesystem>
#include <string>
#include <variant>
#include <vector>

namespace lvlin {

/// A cell: a number, a text or nothing (a failed sample's outcomes).
using TableCell = std::variant<std::monostate, double, std::string>;

struct CampaignTable {
  std::vector<std::string> columns;
  std::vector<std::vector<TableCell>> rows;

  /// Appends a row; std::invalid_argument unless it has one cell per column.
  void AddRow(std::vector<TableCell> row);
  std::string Csv() const;
  std::string Json() const;
  /// Writes `<stem>.csv` and `<stem>.json` into `dir`, each atomically.
  void Write(const std::filesystem::path& dir, const std::string& stem) const;
  /// The index of a column; out_of_range for an unknown one.
  std::size_t Column(const std::string& name) const;
  /// The numbers of one column (NaN where a row has none); out_of_range for
  /// an unknown column.
  std::vector<double> Numbers(const std::string& column) const;
};

/// Shortest round-trip text of a double; "inf", "-inf", "nan".
std::string ExactNumber(double v);

}  // namespace lvlin
