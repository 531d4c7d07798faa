#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "lib/errors.h"
#include "tests/utilities/input_error.h"
#include "lib/table.h"
#include "tests/utilities/scratch.h"

namespace lvlin {
namespace {

std::filesystem::path TmpDir() { return testing::TestScratchRoot(); }

std::filesystem::path WriteFile(const std::string& name, const std::string& text) {
  const auto p = TmpDir() / name;
  std::ofstream(p) << text;
  return p;
}

using testing::InputErrorOf;

TEST(Table1D, PiecewiseLinearClampedAndSlopes) {
  const Table1D t({0.0, 1.0, 3.0}, {10.0, 12.0, 8.0});
  EXPECT_DOUBLE_EQ(t(0.5), 11.0);
  EXPECT_DOUBLE_EQ(t(2.0), 10.0);
  EXPECT_DOUBLE_EQ(t(-5.0), 10.0);
  EXPECT_DOUBLE_EQ(t(7.0), 8.0);
  EXPECT_DOUBLE_EQ(t.Derivative(0.5), 2.0);
  EXPECT_DOUBLE_EQ(t.Derivative(1.0), -2.0);  // right-hand segment at a breakpoint
  EXPECT_DOUBLE_EQ(t.Derivative(-1.0), 0.0);
  EXPECT_DOUBLE_EQ(t.Derivative(9.0), 0.0);
  EXPECT_DOUBLE_EQ(Table1D::Constant(4.0)(123.0), 4.0);
  EXPECT_DOUBLE_EQ(Table1D::Constant(4.0).Derivative(0.0), 0.0);
}

TEST(Table1D, UnsortedAbscissaeNameTheLine) {
  EXPECT_EQ(InputErrorOf([] {
              Table1D({0.0, 2.0, 2.0}, {1.0, 2.0, 3.0}, {"case.toml", 7, "thrust.time_s"},
                      {7, 8, 9});
            }),
            "case.toml:9: thrust.time_s: must be strictly increasing, got 2 after 2");
  EXPECT_EQ(InputErrorOf([] { Table1D({0.0, 1.0}, {1.0}, {"case.toml", 7, "k"}); }),
            "case.toml:7: k: table abscissae and values differ in length (2 and 1)");
  EXPECT_EQ(InputErrorOf([] { Table1D({}, {}, {"case.toml", 7, "k"}); }),
            "case.toml:7: k: table is empty");
  EXPECT_EQ(InputErrorOf([] { Table1D({0.0, 1.0}, {1.0, NAN}, {"c.toml", std::nullopt, "k"}, {3, 4}); }),
            "c.toml:4: k: values must be finite, got nan");
}

TEST(TableVec, InterpolatesEveryComponent) {
  Eigen::MatrixXd v(2, 3);
  v << 1, 2, 3, 3, 6, 9;
  const TableVec t({0.0, 2.0}, v);
  EXPECT_TRUE(t(1.0).isApprox(Eigen::Vector3d(2, 4, 6)));
  EXPECT_TRUE(t.Derivative(1.0).isApprox(Eigen::Vector3d(1, 2, 3)));
  EXPECT_TRUE(t(5.0).isApprox(Eigen::Vector3d(3, 6, 9)));
  EXPECT_EQ(t.Derivative(5.0).norm(), 0.0);
  Eigen::MatrixXd bad(2, 1);
  bad << 1, NAN;
  EXPECT_EQ(InputErrorOf([&] { TableVec({0.0, 1.0}, bad, {"m.csv", std::nullopt, "x"}, {2, 3}); }),
            "m.csv:3: x: values must be finite, got nan");
}

// z = 1 + 2x + 3y + 4xy on the grid x = {0, 0.5, 2}, y = {-1, 1, 4}: a
// function bilinear interpolation reproduces exactly.
double Bilinear(double x, double y) { return 1 + 2 * x + 3 * y + 4 * x * y; }
const std::vector<double> kBilinearXs = {0.0, 0.5, 2.0}, kBilinearYs = {-1.0, 1.0, 4.0};

Eigen::MatrixXd BilinearValues() {
  Eigen::MatrixXd z(3, 3);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) z(i, j) = Bilinear(kBilinearXs[i], kBilinearYs[j]);
  return z;
}

TEST(Table2D, BilinearReproducesABilinearFunction) {
  const std::vector<double>& xs = kBilinearXs;
  const Eigen::MatrixXd z = BilinearValues();
  const auto f = Bilinear;
  const Table2D t(xs, kBilinearYs, z);
  EXPECT_NEAR(t(0.3, 2.5), f(0.3, 2.5), 1e-12);
  EXPECT_NEAR(t(1.7, -0.2), f(1.7, -0.2), 1e-12);
  EXPECT_NEAR(t.DerivativeX(1.7, -0.2), 2 + 4 * -0.2, 1e-12);
  EXPECT_NEAR(t.DerivativeY(1.7, -0.2), 3 + 4 * 1.7, 1e-12);
  EXPECT_NEAR(t(5.0, 2.5), f(2.0, 2.5), 1e-12);  // x clamped
  EXPECT_EQ(t.DerivativeX(5.0, 2.5), 0.0);
  EXPECT_EQ(InputErrorOf([&] { Table2D(xs, {1.0, 0.0, 2.0}, z, {"a.toml", 3, "aero.cn"}); }),
            "a.toml:3: aero.cn: must be strictly increasing, got 0 after 1");
  EXPECT_EQ(InputErrorOf([&] { Table2D(xs, {1.0, 2.0}, z, {"a.toml", 3, "aero.cn"}); }),
            "a.toml:3: aero.cn: table grid is 3 x 2 but values are 3 x 3");
}

// One lookup for tables on one grid: At(Locate) is the table's value and
// DerivativeYAt its slope in y, bit for bit, inside, on a node and clamped.
TEST(Table2D, ACellLookedUpOnceServesEveryTableOnTheGrid) {
  const std::vector<double> xs = {0.0, 0.5, 2.0}, ys = {0.0, 1.0, 4.0};
  Eigen::MatrixXd z1(3, 3), z2(3, 3);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      z1(i, j) = std::sin(1.3 * i + 0.7 * j);
      z2(i, j) = std::cos(0.4 * i - 2.1 * j);
    }
  const Table2D a(xs, ys, z1), b(xs, ys, z2), other(xs, {0.0, 1.0, 5.0}, z2);
  EXPECT_TRUE(a.SameGrid(b));
  EXPECT_FALSE(a.SameGrid(other));
  for (const auto& [x, y] : std::vector<std::pair<double, double>>{{0.3, 2.5}, {0.5, 1.0}, {-1.0, 7.0}, {2.0, 0.0}}) {
    const Table2D::Cell c = a.Locate(x, y);
    EXPECT_EQ(a.At(c), a(x, y)) << x << ", " << y;
    EXPECT_EQ(b.At(c), b(x, y)) << x << ", " << y;
    EXPECT_EQ(b.DerivativeXAt(c), b.DerivativeX(x, y)) << x << ", " << y;
    EXPECT_EQ(b.DerivativeYAt(c), b.DerivativeY(x, y)) << x << ", " << y;
  }
  EXPECT_EQ(a.DerivativeYAt(a.Locate(0.3, 9.0)), 0.0);  // y clamped
  EXPECT_EQ(a.DerivativeXAt(a.Locate(-1.0, 0.3)), 0.0);  // x clamped
}

// dz/dx of z = 1 + 2x + 3y + 4xy is 2 + 4y wherever x is inside the grid,
// whatever the x cell, with y clamped to [y_0, y_last]; 0 where x is
// clamped. At an interior x node the cell to its right is used, and the
// slope is the difference quotient of the y-interpolated rows, bit for bit.
TEST(Table2D, DerivativeXIsTheSlopeOfABilinearTable) {
  const Eigen::MatrixXd z = BilinearValues();
  const Table2D t(kBilinearXs, kBilinearYs, z);
  for (double x : {0.0, 0.25, 0.5, 1.2, 1.999})
    for (double y : {-1.0, -0.2, 1.0, 3.3, 4.0})
      EXPECT_NEAR(t.DerivativeX(x, y), 2 + 4 * y, 1e-13 * (2 + 4 * 4.0)) << x << ", " << y;
  EXPECT_NEAR(t.DerivativeX(1.2, -7.0), 2 + 4 * -1.0, 1e-13);  // y clamped low: slope at y_0
  EXPECT_NEAR(t.DerivativeX(1.2, 9.0), 2 + 4 * 4.0, 1e-13);    // y clamped high: slope at y_last
  EXPECT_EQ(t.DerivativeX(-0.1, 1.0), 0.0);
  EXPECT_EQ(t.DerivativeX(2.0, 1.0), 0.0);  // on the last node x counts as clamped
  // The cell (x_1, x_2) x (y_1, y_2) at x = 0.5 (its left node), y = 3.3.
  const double wy = (3.3 - 1.0) / (4.0 - 1.0);
  const double z1 = (1 - wy) * z(1, 1) + wy * z(1, 2), z2 = (1 - wy) * z(2, 1) + wy * z(2, 2);
  EXPECT_EQ(t.DerivativeX(0.5, 3.3), (z2 - z1) / (2.0 - 0.5));
}

TEST(Csv, ReadsColumnsAndRowLines) {
  const auto p = WriteFile("mass.csv",
                           "# mass history\n"
                           "time_s, mass_kg\n"
                           "0, 137000\n"
                           "\n"
                           "10, 120000\n");
  const CsvData csv = ReadCsv(p, "mass.csv");
  EXPECT_EQ(csv.header, (std::vector<std::string>{"time_s", "mass_kg"}));
  EXPECT_EQ(csv.row_lines, (std::vector<int>{3, 5}));
  const Table1D m = Table1DFromCsv(csv, "time_s", "mass_kg");
  EXPECT_DOUBLE_EQ(m(5.0), 128500.0);
  EXPECT_EQ(InputErrorOf([&] { Table1DFromCsv(csv, "time_s", "mass"); }),
            "mass.csv:2: mass: no such column; columns are time_s, mass_kg");
}

TEST(Csv, ErrorsNameFileLineAndColumn) {
  const auto bad_num = WriteFile("bad_num.csv", "t, y\n0, 1\n1, x2\n");
  EXPECT_EQ(InputErrorOf([&] { ReadCsv(bad_num, "bad_num.csv"); }),
            "bad_num.csv:3: y: not a number: 'x2'");
  const auto short_row = WriteFile("short.csv", "t, y\n0, 1\n1\n");
  EXPECT_EQ(InputErrorOf([&] { ReadCsv(short_row, "short.csv"); }),
            "short.csv:3: expected 2 fields, got 1");
  const auto unsorted = WriteFile("unsorted.csv", "t, y\n0, 1\n2, 1\n# note\n1, 1\n");
  EXPECT_EQ(InputErrorOf([&] { Table1DFromCsv(ReadCsv(unsorted, "unsorted.csv"), "t", "y"); }),
            "unsorted.csv:5: t: must be strictly increasing, got 1 after 2");
  EXPECT_EQ(InputErrorOf([&] { ReadCsv(TmpDir() / "absent.csv", "absent.csv"); }),
            "absent.csv: cannot open CSV file");
  const auto empty = WriteFile("empty.csv", "t, y\n");
  EXPECT_EQ(InputErrorOf([&] { ReadCsv(empty, "empty.csv"); }), "empty.csv:1: CSV file has no data rows");
}

TEST(Csv, Utf8ByteOrderMarkIsSkipped) {
  const auto p = WriteFile("bom.csv", "\xEF\xBB\xBFtime_s, mass_kg\n0, 137000\n10, 120000\n");
  const CsvData csv = ReadCsv(p, "bom.csv");
  EXPECT_EQ(csv.header, (std::vector<std::string>{"time_s", "mass_kg"}));
  EXPECT_EQ(csv.row_lines, (std::vector<int>{2, 3}));
  // Only a leading mark: one inside the file is still text.
  const auto inner = WriteFile("bom_inner.csv", "t, y\n\xEF\xBB\xBF" "0, 1\n");
  EXPECT_EQ(InputErrorOf([&] { ReadCsv(inner, "bom_inner.csv"); }), "bom_inner.csv:2: t: not a number: '\xEF\xBB\xBF" "0'");
}

TEST(Csv, GridTable) {
  const auto p = WriteFile("cn.csv",
                           "mach\\alpha_rad, 0, 0.1\n"
                           "0.0, 0, 0.2\n"
                           "1.0, 0, 0.4\n");
  const Table2D t = Table2DFromGridCsv(p, "cn.csv");
  EXPECT_NEAR(t(0.5, 0.05), 0.15, 1e-12);
  const auto bad = WriteFile("cn_bad.csv", "mach, 0, 0.1, 0.05\n0, 1, 2, 3\n");
  EXPECT_EQ(InputErrorOf([&] { Table2DFromGridCsv(bad, "cn_bad.csv"); }),
            "cn_bad.csv:1: mach (header): must be strictly increasing, got 0.05 after 0.1");
}

}  // namespace
}  // namespace lvlin
