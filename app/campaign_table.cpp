#include "app/campaign_table.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "lib/atomic_file.h"

namespace lvlin {
namespace {

std::string CsvField(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

}  // namespace

std::string ExactNumber(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

void CampaignTable::AddRow(std::vector<TableCell> row) {
  if (row.size() != columns.size())
    throw std::invalid_argument("campaign table row has " + std::to_string(row.size()) + " cells for " +
                                std::to_string(columns.size()) + " columns");
  rows.push_back(std::move(row));
}

std::string CampaignTable::Csv() const {
  std::string out;
  for (std::size_t c = 0; c < columns.size(); ++c) out += (c ? "," : "") + CsvField(columns[c]);
  out += "\n";
  for (const auto& row : rows) {
    for (std::size_t c = 0; c < row.size(); ++c) {
      if (c) out += ",";
      if (const double* d = std::get_if<double>(&row[c])) out += std::isnan(*d) ? "" : ExactNumber(*d);
      else if (const std::string* s = std::get_if<std::string>(&row[c])) out += CsvField(*s);
    }
    out += "\n";
  }
  return out;
}

std::string CampaignTable::Json() const {
  nlohmann::ordered_json j;
  j["columns"] = columns;
  nlohmann::ordered_json rs = nlohmann::ordered_json::array();
  for (const auto& row : rows) {
    nlohmann::ordered_json r = nlohmann::ordered_json::object();
    for (std::size_t c = 0; c < row.size(); ++c) {
      if (const double* d = std::get_if<double>(&row[c])) r[columns[c]] = std::isfinite(*d) ? nlohmann::ordered_json(*d) : nullptr;
      else if (const std::string* s = std::get_if<std::string>(&row[c])) r[columns[c]] = *s;
      else r[columns[c]] = nullptr;
    }
    rs.push_back(std::move(r));
  }
  j["rows"] = std::move(rs);
  return j.dump(1) + "\n";
}

void CampaignTable::Write(const std::filesystem::path& dir, const std::string& stem) const {
  WriteFileAtomically(dir / (stem + ".csv"), Csv());
  WriteFileAtomically(dir / (stem + ".json"), Json());
}

std::size_t CampaignTable::Column(const std::string& name) const {
  const auto it = std::find(columns.begin(), columns.end(), name);
  if (it == columns.end()) throw std::out_of_range("campaign table has no column '" + name + "'");
  return static_cast<std::size_t>(it - columns.begin());
}

std::vector<double> CampaignTable::Numbers(const std::string& column) const {
  const std::size_t c = Column(column);
  std::vector<double> v;
  for (const auto& row : rows) {
    const double* d = std::get_if<double>(&row[c]);
    v.push_back(d ? *d : std::numeric_limits<double>::quiet_NaN());
  }
  return v;
}

}  // namespace lvlin
