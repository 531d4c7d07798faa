#pragma once
// Interpolation tables for case data: mass properties and thrust against
// flight time, aerodynamic coefficients against Mach and angle of attack,
// atmosphere and wind against altitude.
//
//   Table1D   y(x)       piecewise linear in x
//   TableVec  y(x) in R^m piecewise linear in x, every component alike
//   Table2D   z(x, y)    bilinear on a rectangular grid x_i, y_j
//
// Rules common to all three:
//   * abscissae strictly increasing; a violation throws InputError at the
//     location the caller supplied (file, line of the offending point when
//     known, key), e.g.
//       cases/liftoff.toml:31: mass.time_s: must be strictly increasing, got 2 after 2
//   * every value finite (InputError otherwise);
//   * outside the range the table is clamped: y(x < x_0) = y_0 and
//     y(x > x_last) = y_last, and the derivative there is 0. A single point
//     is a constant table.
//   * Derivative() is the slope of the segment containing x; at an interior
//     breakpoint the slope of the segment to its right is returned (the
//     function is not differentiable there; numerical linearisation sees
//     the same one-sided choice whatever the step).
//
// CSV data (comma-separated, one header line of column names, `#` comments
// and blank lines ignored) are read by ReadCsv(); its errors name the file,
// the line and the column.

#include <Eigen/Dense>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "lib/errors.h"

namespace lvlin {

/// Piecewise-linear y(x), clamped outside [x_0, x_last].
class Table1D {
 public:
  /// An empty table; evaluating it throws std::logic_error.
  Table1D() = default;
  /// Throws InputError at `where` (with the line of the offending point when
  /// `point_lines` has one per point) if x is not strictly increasing, sizes
  /// differ, the table is empty or a value is not finite.
  Table1D(std::vector<double> x, std::vector<double> y, const InputLocation& where = {},
          const std::vector<int>& point_lines = {});
  /// y(x) = value everywhere.
  static Table1D Constant(double value);

  double operator()(double x) const;
  /// dy/dx of the segment containing x; 0 outside the range.
  double Derivative(double x) const;

  bool empty() const { return x_.empty(); }
  int size() const { return static_cast<int>(x_.size()); }
  const std::vector<double>& x() const { return x_; }
  const std::vector<double>& y() const { return y_; }

 private:
  std::vector<double> x_, y_;
};

/// Piecewise-linear vector-valued y(x) in R^m, clamped outside the range.
class TableVec {
 public:
  TableVec() = default;
  /// values: size(x) rows, m columns (row i is y(x_i)). Throws like Table1D.
  TableVec(std::vector<double> x, Eigen::MatrixXd values, const InputLocation& where = {},
           const std::vector<int>& point_lines = {});

  /// y(x), m entries.
  Eigen::VectorXd operator()(double x) const;
  /// dy/dx, m entries; 0 outside the range.
  Eigen::VectorXd Derivative(double x) const;

  bool empty() const { return x_.empty(); }
  int size() const { return static_cast<int>(x_.size()); }
  int dim() const { return static_cast<int>(values_.cols()); }
  const std::vector<double>& x() const { return x_; }
  const Eigen::MatrixXd& values() const { return values_; }

 private:
  std::vector<double> x_;
  Eigen::MatrixXd values_;  // size(x) x m
};

/// Bilinear z(x, y) on the grid x_i (rows of z) by y_j (columns of z),
/// each coordinate clamped to its range separately.
class Table2D {
 public:
  Table2D() = default;
  /// z: size(x) x size(y). Throws InputError at `where` if x or y is not
  /// strictly increasing, z's shape does not match or a value is not finite.
  Table2D(std::vector<double> x, std::vector<double> y, Eigen::MatrixXd z,
          const InputLocation& where = {});
  static Table2D Constant(double value);

  double operator()(double x, double y) const;
  /// dz/dx and dz/dy of the cell containing (x, y); 0 along a clamped coordinate.
  double DerivativeX(double x, double y) const;
  double DerivativeY(double x, double y) const;

  /// Where (x, y) falls on the grid: the corners of its cell (equal along a
  /// single-point axis) and the weights. Tables on the same grid (SameGrid)
  /// share one lookup: At(Locate(x, y)) is operator()(x, y), bit for bit.
  struct Cell {
    std::size_t i0 = 0, i1 = 0, j0 = 0, j1 = 0;
    double wx = 0, wy = 0;
    bool inside_x = false, inside_y = false;
  };
  Cell Locate(double x, double y) const;
  double At(const Cell& c) const;
  /// DerivativeX and DerivativeY of a located cell: DerivativeXAt(Locate(x, y))
  /// is DerivativeX(x, y), bit for bit.
  double DerivativeXAt(const Cell& c) const;
  double DerivativeYAt(const Cell& c) const;
  /// The same x and y grids (values may differ).
  bool SameGrid(const Table2D& other) const { return x_ == other.x_ && y_ == other.y_; }

  bool empty() const { return x_.empty(); }
  const std::vector<double>& x() const { return x_; }
  const std::vector<double>& y() const { return y_; }
  const Eigen::MatrixXd& z() const { return z_; }

 private:
  std::vector<double> x_, y_;
  Eigen::MatrixXd z_;
};

/// Checks that `x` is non-empty, finite and strictly increasing; throws
/// InputError at `where` (line of the offending point from `point_lines`
/// when given) otherwise.
void CheckStrictlyIncreasing(const std::vector<double>& x, const InputLocation& where,
                             const std::vector<int>& point_lines = {});

/// A numeric CSV file: named columns and the source line of every row.
struct CsvData {
  std::string file;                          ///< path as given (for messages)
  std::vector<std::string> header;           ///< column names, trimmed
  std::vector<std::vector<double>> columns;  ///< columns[c][row]
  std::vector<int> row_lines;                ///< 1-based file line of each row

  /// Index of a column; throws InputError "file:line_of_header: column: no such
  /// column; columns are a, b, c".
  int Column(std::string_view name) const;
  int header_line = 1;
};

/// Reads a CSV file: the first non-comment line names the columns, every
/// further line holds one number per column. Throws InputError naming file,
/// line and column for a missing file, a short or long row, a non-numeric or
/// non-finite field, or no data rows. `display_name` is used in messages
/// (defaults to the path).
CsvData ReadCsv(const std::filesystem::path& path, const std::string& display_name = {});

/// y(x) from two columns of a CSV file; unsorted x names the offending line.
Table1D Table1DFromCsv(const CsvData& csv, std::string_view x_column, std::string_view y_column);
/// y(x) in R^m from an x column and m y columns.
TableVec TableVecFromCsv(const CsvData& csv, std::string_view x_column,
                         const std::vector<std::string>& y_columns);
/// z(x, y) from a grid CSV: the header is `<name>, y_1, y_2, ...` (the y
/// values written as numbers), each row `x_i, z_i1, z_i2, ...`.
Table2D Table2DFromGridCsv(const std::filesystem::path& path, const std::string& display_name = {});

}  // namespace lvlin
