#include "lib/csv_io.h"

#include <charconv>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "lib/csv_reader.h"
#include "lib/errors.h"
#include "lib/format_number.h"
#include "lib/json_io.h"
#include "lib/linear_model_ops.h"

namespace lvlin {
namespace fs = std::filesystem;
namespace {

[[noreturn]] void Fail(const fs::path& file, std::optional<int> line, const std::string& message) {
  throw InputError(InputLocation{file.string(), line, {}}, message);
}

// ---- writing ---------------------------------------------------------------

std::string Field(const std::string& s) {
  const bool quote = s.find_first_of(",\"\r\n") != std::string::npos ||
                     (!s.empty() && (s.front() == ' ' || s.back() == ' '));
  if (!quote) return s;
  std::string out = "\"";
  for (char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

std::string Number(double x) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, x);  // shortest round-trip form
  return std::string(buf, r.ptr);
}

void WriteMatrixCsv(const fs::path& file, const char* corner, const std::vector<std::string>& row_names,
                    const std::vector<std::string>& col_names, const Eigen::MatrixXd& m) {
  std::ofstream out(file);
  if (!out) throw std::runtime_error(file.string() + ": cannot create file");
  out << corner;
  for (const auto& c : col_names) out << ',' << Field(c);
  out << '\n';
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    out << Field(row_names[static_cast<size_t>(i)]);
    for (Eigen::Index j = 0; j < m.cols(); ++j) out << ',' << Number(m(i, j));
    out << '\n';
  }
  if (!out) throw std::runtime_error(file.string() + ": write failed");
}

// ---- reading ---------------------------------------------------------------

// The file's RFC 4180 records (lib/csv_reader.h): names exact, no comments.
std::vector<CsvRecord> ParseCsv(const fs::path& file) {
  std::error_code ec;
  if (!fs::exists(file, ec)) Fail(file, std::nullopt, "no such file");
  std::ifstream in(file, std::ios::binary);
  if (!in) Fail(file, std::nullopt, "cannot open file");
  return SplitCsvRecords(in, file.string(), {});
}

double ParseNumber(const std::string& s, const fs::path& file, int line, size_t column) {
  size_t b = s.find_first_not_of(" \t"), e = s.find_last_not_of(" \t");
  std::string_view v = b == std::string::npos ? std::string_view() : std::string_view(s).substr(b, e - b + 1);
  if (!v.empty() && v.front() == '+') v.remove_prefix(1);
  double x = 0;
  const auto r = std::from_chars(v.data(), v.data() + v.size(), x);
  if (v.empty() || r.ec != std::errc() || r.ptr != v.data() + v.size())
    Fail(file, line, "column " + std::to_string(column) + ": '" + s + "' is not a number");
  return x;
}

struct CsvMatrix {
  std::vector<std::string> col_names, row_names;
  std::vector<int> row_lines;
  Eigen::MatrixXd values;
};

CsvMatrix ReadMatrixCsv(const fs::path& file, const char* corner) {
  const std::vector<CsvRecord> recs = ParseCsv(file);
  if (recs.empty()) Fail(file, std::nullopt, "is empty, expected a header row");
  const CsvRecord& head = recs.front();
  if (head.fields.front() != corner)
    Fail(file, head.line, std::string("first header field must be '") + corner + "', got '" + head.fields.front() + "'");
  CsvMatrix m;
  m.col_names.assign(head.fields.begin() + 1, head.fields.end());
  const auto cols = static_cast<Eigen::Index>(m.col_names.size());
  m.values.resize(static_cast<Eigen::Index>(recs.size() - 1), cols);
  for (size_t r = 1; r < recs.size(); ++r) {
    const CsvRecord& rec = recs[r];
    if (rec.fields.size() != head.fields.size())
      Fail(file, rec.line, "has " + Counted(static_cast<long long>(rec.fields.size()), "field") + ", expected " +
                               std::to_string(head.fields.size()));
    m.row_names.push_back(rec.fields[0]);
    m.row_lines.push_back(rec.line);
    for (size_t c = 1; c < rec.fields.size(); ++c)
      m.values(static_cast<Eigen::Index>(r - 1), static_cast<Eigen::Index>(c - 1)) =
          ParseNumber(rec.fields[c], file, rec.line, c + 1);
  }
  return m;
}

// Row names of `m` must be `expected` (taken from `what`).
void CheckRows(const CsvMatrix& m, const std::vector<std::string>& expected, const fs::path& file,
               const std::string& what) {
  if (m.row_names.size() != expected.size())
    Fail(file, std::nullopt, "has " + Counted(static_cast<long long>(m.row_names.size()), "row") + ", expected " +
                                 std::to_string(expected.size()) + " (" + what + ")");
  for (size_t i = 0; i < expected.size(); ++i)
    if (m.row_names[i] != expected[i])
      Fail(file, m.row_lines[i], "row name '" + m.row_names[i] + "' differs from " + what + "'s '" + expected[i] + "'");
}

void CheckHeader(const CsvMatrix& m, const std::vector<std::string>& expected, const fs::path& file,
                 const std::string& what) {
  if (m.col_names.size() != expected.size())
    Fail(file, 1, "has " + Counted(static_cast<long long>(m.col_names.size()), "column") + ", expected " +
                      std::to_string(expected.size()) + " (" + what + ")");
  for (size_t j = 0; j < expected.size(); ++j)
    if (m.col_names[j] != expected[j])
      Fail(file, 1, "column name '" + m.col_names[j] + "' differs from " + what + "'s '" + expected[j] + "'");
}

}  // namespace

void WriteCsv(const LinearModel& model, const fs::path& dir) {
  ValidateLinearModel(model, dir.string());
  fs::create_directories(dir);
  WriteMatrixCsv(dir / "A.csv", "state", model.state_names, model.state_names, model.A);
  WriteMatrixCsv(dir / "B.csv", "state", model.state_names, model.input_names, model.B);
  WriteMatrixCsv(dir / "C.csv", "output", model.output_names, model.state_names, model.C);
  WriteMatrixCsv(dir / "D.csv", "output", model.output_names, model.input_names, model.D);
  std::ofstream names(dir / "names.json");
  names << LinearModelMetadataToJson(model).dump(2) << '\n';
  if (!names) throw std::runtime_error((dir / "names.json").string() + ": write failed");
}

LinearModel ReadCsvModel(const fs::path& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) Fail(dir, std::nullopt, fs::exists(dir, ec) ? "is not a folder" : "no such folder");
  const CsvMatrix a = ReadMatrixCsv(dir / "A.csv", "state");
  const CsvMatrix b = ReadMatrixCsv(dir / "B.csv", "state");
  const CsvMatrix c = ReadMatrixCsv(dir / "C.csv", "output");
  const CsvMatrix d = ReadMatrixCsv(dir / "D.csv", "output");
  CheckRows(a, a.col_names, dir / "A.csv", "A.csv's header");
  CheckRows(b, a.col_names, dir / "B.csv", "A.csv");
  CheckHeader(c, a.col_names, dir / "C.csv", "A.csv");
  CheckHeader(d, b.col_names, dir / "D.csv", "B.csv");
  CheckRows(d, c.row_names, dir / "D.csv", "C.csv");
  LinearModel model;
  model.A = a.values;
  model.B = b.values;
  model.C = c.values;
  model.D = d.values;
  model.state_names = a.col_names;
  model.input_names = b.col_names;
  model.output_names = c.row_names;
  const fs::path names_file = dir / "names.json";
  if (fs::exists(names_file, ec)) {
    LinearModel meta = model;
    ReadLinearModelMetadata(ReadJsonFile(names_file), meta, names_file.string());
    if (meta.state_names != model.state_names || meta.input_names != model.input_names ||
        meta.output_names != model.output_names)
      Fail(names_file, std::nullopt, "signal names differ from the CSV headers");
    model = std::move(meta);
  } else {
    FillDefaultNames(model);
    model.provenance.lvlin_version.clear();
  }
  if (model.provenance.source.empty() || model.provenance.source == names_file.string())
    model.provenance.source = dir.string();
  ValidateLinearModel(model, dir.string());
  return model;
}

}  // namespace lvlin
