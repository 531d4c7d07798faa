#include "lib/table.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <stdexcept>

#include "lib/format_number.h"
#include "lib/csv_reader.h"
#include "lib/parse_number.h"

namespace lvlin {
namespace {


InputLocation AtPoint(const InputLocation& where, const std::vector<int>& point_lines, size_t i) {
  InputLocation at = where;
  if (i < point_lines.size() && point_lines[i] > 0) at.line = point_lines[i];
  return at;
}

void CheckFinite(const double* v, size_t n, const InputLocation& where,
                 const std::vector<int>& point_lines, std::size_t stride_rows = 0) {
  for (size_t i = 0; i < n; ++i)
    if (!std::isfinite(v[i]))
      throw InputError(AtPoint(where, point_lines, stride_rows ? i % stride_rows : i),
                       "values must be finite, got " + FormatNumber(v[i]));
}

// Segment index k with x_k <= x < x_{k+1} (k in [0, n-2]); requires n >= 2 and
// x inside [x_0, x_last].
size_t Segment(const std::vector<double>& xs, double x) {
  auto it = std::upper_bound(xs.begin(), xs.end(), x);
  size_t k = static_cast<size_t>(it - xs.begin());
  k = k == 0 ? 0 : k - 1;
  return std::min(k, xs.size() - 2);
}

// Clamped position: segment k and weight w in [0, 1]; inside = false when clamped.
struct Where {
  size_t k;
  double w;
  bool inside;
};

Where LocateOnAxis(const std::vector<double>& xs, double x) {
  if (xs.size() == 1) return {0, 0.0, false};
  if (x <= xs.front()) return {0, 0.0, x == xs.front()};
  if (x >= xs.back()) return {xs.size() - 2, 1.0, false};
  const size_t k = Segment(xs, x);
  return {k, (x - xs[k]) / (xs[k + 1] - xs[k]), true};
}

// z(x_i, y) of grid row i (the cell's i0 or i1) at the cell's y: linear
// between its columns j0 and j1. The one interpolation along y, shared by
// the value (At) and the x-slope (DerivativeXAt).
double AlongY(const Eigen::MatrixXd& z, std::size_t i, const Table2D::Cell& c) {
  return (1 - c.wy) * z(i, c.j0) + c.wy * z(i, c.j1);
}

void RequireNonEmpty(bool empty, const char* what) {
  if (empty) throw std::logic_error(std::string(what) + " evaluated before it was filled");
}

}  // namespace

void CheckStrictlyIncreasing(const std::vector<double>& x, const InputLocation& where,
                             const std::vector<int>& point_lines) {
  if (x.empty()) throw InputError(where, "table is empty");
  CheckFinite(x.data(), x.size(), where, point_lines);
  for (size_t i = 1; i < x.size(); ++i)
    if (!(x[i] > x[i - 1]))
      throw InputError(AtPoint(where, point_lines, i),
                       "must be strictly increasing, got " + FormatNumber(x[i]) + " after " + FormatNumber(x[i - 1]));
}

// ----------------------------------------------------------------- Table1D

Table1D::Table1D(std::vector<double> x, std::vector<double> y, const InputLocation& where,
                 const std::vector<int>& point_lines)
    : x_(std::move(x)), y_(std::move(y)) {
  if (x_.size() != y_.size())
    throw InputError(where, "table abscissae and values differ in length (" +
                                std::to_string(x_.size()) + " and " + std::to_string(y_.size()) +
                                ")");
  CheckStrictlyIncreasing(x_, where, point_lines);
  CheckFinite(y_.data(), y_.size(), where, point_lines);
}

Table1D Table1D::Constant(double value) { return Table1D({0.0}, {value}); }

double Table1D::operator()(double x) const {
  RequireNonEmpty(empty(), "Table1D");
  const Where p = LocateOnAxis(x_, x);
  if (x_.size() == 1) return y_[0];
  return y_[p.k] + p.w * (y_[p.k + 1] - y_[p.k]);
}

double Table1D::Derivative(double x) const {
  RequireNonEmpty(empty(), "Table1D");
  const Where p = LocateOnAxis(x_, x);
  if (!p.inside) return 0.0;
  return (y_[p.k + 1] - y_[p.k]) / (x_[p.k + 1] - x_[p.k]);
}

// ----------------------------------------------------------------- TableVec

TableVec::TableVec(std::vector<double> x, Eigen::MatrixXd values, const InputLocation& where,
                   const std::vector<int>& point_lines)
    : x_(std::move(x)), values_(std::move(values)) {
  if (static_cast<Eigen::Index>(x_.size()) != values_.rows())
    throw InputError(where, "table has " + std::to_string(x_.size()) + " abscissae but " +
                                std::to_string(values_.rows()) + " rows of values");
  CheckStrictlyIncreasing(x_, where, point_lines);
  CheckFinite(values_.data(), static_cast<size_t>(values_.size()), where, point_lines,
              static_cast<size_t>(values_.rows()));
}

Eigen::VectorXd TableVec::operator()(double x) const {
  RequireNonEmpty(empty(), "TableVec");
  if (x_.size() == 1) return values_.row(0).transpose();
  const Where p = LocateOnAxis(x_, x);
  return ((1.0 - p.w) * values_.row(p.k) + p.w * values_.row(p.k + 1)).transpose();
}

Eigen::VectorXd TableVec::Derivative(double x) const {
  RequireNonEmpty(empty(), "TableVec");
  const Where p = LocateOnAxis(x_, x);
  if (!p.inside) return Eigen::VectorXd::Zero(values_.cols());
  return ((values_.row(p.k + 1) - values_.row(p.k)) / (x_[p.k + 1] - x_[p.k])).transpose();
}

// ----------------------------------------------------------------- Table2D

Table2D::Table2D(std::vector<double> x, std::vector<double> y, Eigen::MatrixXd z,
                 const InputLocation& where)
    : x_(std::move(x)), y_(std::move(y)), z_(std::move(z)) {
  if (z_.rows() != static_cast<Eigen::Index>(x_.size()) ||
      z_.cols() != static_cast<Eigen::Index>(y_.size()))
    throw InputError(where, "table grid is " + std::to_string(x_.size()) + " x " +
                                std::to_string(y_.size()) + " but values are " +
                                std::to_string(z_.rows()) + " x " + std::to_string(z_.cols()));
  CheckStrictlyIncreasing(x_, where);
  CheckStrictlyIncreasing(y_, where);
  CheckFinite(z_.data(), static_cast<size_t>(z_.size()), where, {});
}

Table2D Table2D::Constant(double value) {
  return Table2D({0.0}, {0.0}, Eigen::MatrixXd::Constant(1, 1, value));
}

Table2D::Cell Table2D::Locate(double x, double y) const {
  RequireNonEmpty(empty(), "Table2D");
  const Where px = LocateOnAxis(x_, x), py = LocateOnAxis(y_, y);
  Cell c;
  c.i0 = px.k;
  c.i1 = x_.size() == 1 ? 0 : px.k + 1;
  c.j0 = py.k;
  c.j1 = y_.size() == 1 ? 0 : py.k + 1;
  c.wx = px.w;
  c.wy = py.w;
  c.inside_x = px.inside;
  c.inside_y = py.inside;
  return c;
}

double Table2D::At(const Cell& c) const {
  return (1 - c.wx) * AlongY(z_, c.i0, c) + c.wx * AlongY(z_, c.i1, c);
}

double Table2D::DerivativeXAt(const Cell& c) const {
  if (!c.inside_x) return 0.0;
  return (AlongY(z_, c.i1, c) - AlongY(z_, c.i0, c)) / (x_[c.i1] - x_[c.i0]);
}

double Table2D::DerivativeYAt(const Cell& c) const {
  if (!c.inside_y) return 0.0;
  const double z0 = (1 - c.wx) * z_(c.i0, c.j0) + c.wx * z_(c.i1, c.j0);
  const double z1 = (1 - c.wx) * z_(c.i0, c.j1) + c.wx * z_(c.i1, c.j1);
  return (z1 - z0) / (y_[c.j1] - y_[c.j0]);
}

double Table2D::operator()(double x, double y) const { return At(Locate(x, y)); }

double Table2D::DerivativeX(double x, double y) const { return DerivativeXAt(Locate(x, y)); }

double Table2D::DerivativeY(double x, double y) const { return DerivativeYAt(Locate(x, y)); }

// ----------------------------------------------------------------- CSV

int CsvData::Column(std::string_view name) const {
  for (size_t c = 0; c < header.size(); ++c)
    if (header[c] == name) return static_cast<int>(c);
  std::string known;
  for (const auto& h : header) known += (known.empty() ? "" : ", ") + h;
  throw InputError({file, header_line, std::string(name)}, "no such column; columns are " + known);
}

CsvData ReadCsv(const std::filesystem::path& path, const std::string& display_name) {
  CsvData csv;
  csv.file = display_name.empty() ? path.string() : display_name;
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError({csv.file, std::nullopt, ""}, "cannot open CSV file");
  bool have_header = false;
  for (CsvRecord& record : SplitCsvRecords(in, csv.file, {.comments = true, .trim = true})) {
    const int line_no = record.line;
    std::vector<std::string>& fields = record.fields;
    if (!have_header) {
      for (size_t c = 0; c < fields.size(); ++c)
        if (fields[c].empty())
          throw InputError({csv.file, line_no, ""},
                           "header column " + std::to_string(c + 1) + " has no name");
      csv.header = std::move(fields);
      csv.header_line = line_no;
      csv.columns.assign(csv.header.size(), {});
      have_header = true;
      continue;
    }
    if (fields.size() != csv.header.size())
      throw InputError({csv.file, line_no, ""}, "expected " + std::to_string(csv.header.size()) +
                                                    " fields, got " + std::to_string(fields.size()));
    for (size_t c = 0; c < fields.size(); ++c) {
      double v = 0;
      if (!ParseDouble(fields[c], v, NonFinite::kAccept))
        throw InputError({csv.file, line_no, csv.header[c]}, "not a number: '" + fields[c] + "'");
      if (!std::isfinite(v))
        throw InputError({csv.file, line_no, csv.header[c]}, "must be finite, got " + fields[c]);
      csv.columns[c].push_back(v);
    }
    csv.row_lines.push_back(line_no);
  }
  if (!have_header) throw InputError({csv.file, std::nullopt, ""}, "CSV file has no header line");
  if (csv.row_lines.empty())
    throw InputError({csv.file, csv.header_line, ""}, "CSV file has no data rows");
  return csv;
}

Table1D Table1DFromCsv(const CsvData& csv, std::string_view x_column, std::string_view y_column) {
  const int cx = csv.Column(x_column), cy = csv.Column(y_column);
  return Table1D(csv.columns[cx], csv.columns[cy], {csv.file, std::nullopt, std::string(x_column)},
                 csv.row_lines);
}

TableVec TableVecFromCsv(const CsvData& csv, std::string_view x_column,
                         const std::vector<std::string>& y_columns) {
  const int cx = csv.Column(x_column);
  Eigen::MatrixXd values(static_cast<Eigen::Index>(csv.row_lines.size()),
                         static_cast<Eigen::Index>(y_columns.size()));
  for (size_t j = 0; j < y_columns.size(); ++j) {
    const auto& col = csv.columns[csv.Column(y_columns[j])];
    for (size_t i = 0; i < col.size(); ++i)
      values(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) = col[i];
  }
  return TableVec(csv.columns[cx], std::move(values),
                  {csv.file, std::nullopt, std::string(x_column)}, csv.row_lines);
}

Table2D Table2DFromGridCsv(const std::filesystem::path& path, const std::string& display_name) {
  const CsvData csv = ReadCsv(path, display_name);
  if (csv.header.size() < 2)
    throw InputError({csv.file, csv.header_line, ""},
                     "grid table needs a header `name, y_1, y_2, ...` with at least one y value");
  std::vector<double> ys;
  for (size_t c = 1; c < csv.header.size(); ++c) {
    double v = 0;
    if (!ParseDouble(csv.header[c], v))
      throw InputError({csv.file, csv.header_line, ""},
                       "grid header field " + std::to_string(c + 1) + " is not a number: '" +
                           csv.header[c] + "'");
    ys.push_back(v);
  }
  CheckStrictlyIncreasing(ys, {csv.file, csv.header_line, csv.header[0] + " (header)"});
  const auto& xs = csv.columns[0];
  CheckStrictlyIncreasing(xs, {csv.file, std::nullopt, csv.header[0]}, csv.row_lines);
  Eigen::MatrixXd z(static_cast<Eigen::Index>(xs.size()), static_cast<Eigen::Index>(ys.size()));
  for (size_t j = 0; j < ys.size(); ++j)
    for (size_t i = 0; i < xs.size(); ++i)
      z(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) = csv.columns[j + 1][i];
  return Table2D(xs, std::move(ys), std::move(z), {csv.file, std::nullopt, csv.header[0]});
}

}  // namespace lvlin
