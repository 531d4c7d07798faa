// MATLAB .mat level 5 export/import. The MAT5 layout MATLAB, Octave and
// scipy rely on (classes, sizes, character data) is checked through
// libmatio's own reader on every machine; where the build found octave-cli
// or python3 with scipy (tests/CMakeLists.txt defines LVLIN_OCTAVE_CLI /
// LVLIN_PYTHON_SCIPY), a file lvlin wrote is also loaded by them and every
// double compared bit for bit.

#include <matio.h>

#include <complex>
#include <cstdint>
#include <cstdio>
#include <sstream>
#include <vector>

#include "lib/mat_io.h"
#include "lib/version.h"
#include "tests/lib/io_test_util.h"

namespace lvlin {
namespace {
using namespace lvlin::testing;

// Writes a .mat file variable by variable, as another tool would.
class RawMat {
 public:
  explicit RawMat(const fs::path& path, mat_ft version = MAT_FT_MAT5,
                  matio_compression compression = MAT_COMPRESSION_NONE)
      : mat_(Mat_CreateVer(path.c_str(), nullptr, version)), compression_(compression) {}
  ~RawMat() { Mat_Close(mat_); }
  void Put(matvar_t* v) {
    ASSERT_NE(v, nullptr);
    ASSERT_EQ(Mat_VarWrite(mat_, v, compression_), 0);
    Mat_VarFree(v);
  }
  void Double(const char* name, const Eigen::MatrixXd& m) {
    size_t dims[2] = {static_cast<size_t>(m.rows()), static_cast<size_t>(m.cols())};
    Eigen::MatrixXd copy = m;
    Put(Mat_VarCreate(name, MAT_C_DOUBLE, MAT_T_DOUBLE, 2, dims, copy.data(), 0));
  }
  void Abcd(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& C,
            const Eigen::MatrixXd& D) {
    Double("A", A);
    Double("B", B);
    Double("C", C);
    Double("D", D);
  }
  // A char row stored as UTF-8 bytes (Octave/matio style) instead of UTF-16.
  static matvar_t* Utf8(const char* name, const std::string& s) {
    size_t dims[2] = {s.empty() ? 0u : 1u, s.size()};
    return Mat_VarCreate(name, MAT_C_CHAR, MAT_T_UTF8, 2, dims, const_cast<char*>(s.data()), 0);
  }

 private:
  mat_t* mat_;
  matio_compression compression_;
};

// A MAT5 file byte by byte (little-endian), for headers libmatio never writes.
class HandMat {
 public:
  static std::string U32(std::uint32_t x) { return std::string(reinterpret_cast<const char*>(&x), 4); }
  static std::string Padded(std::string s) { return s + std::string((8 - s.size() % 8) % 8, '\0'); }
  /// A data element: tag (type, byte count) and the bytes, padded to 8.
  static std::string Data(std::uint32_t type, const std::string& bytes) {
    return U32(type) + U32(static_cast<std::uint32_t>(bytes.size())) + Padded(bytes);
  }
  static std::string Doubles(std::initializer_list<double> xs) {
    std::string out;
    for (double x : xs) out += std::string(reinterpret_cast<const char*>(&x), 8);
    return Data(9, out);  // miDOUBLE
  }
  static std::string Ints(std::initializer_list<std::uint32_t> xs) {
    std::string out;
    for (std::uint32_t x : xs) out += U32(x);
    return Data(5, out);  // miINT32
  }
  /// A miMATRIX element of class `cls` (6 double, 5 sparse, 1 cell) whose
  /// data elements (after flags, dims and name) are `body`.
  static std::string Matrix(std::uint32_t cls, std::initializer_list<std::uint32_t> dims, const std::string& name,
                            const std::string& body) {
    std::string dim_bytes;
    for (std::uint32_t d : dims) dim_bytes += U32(d);
    const std::string e = Data(6, U32(cls) + U32(0)) + Data(5, dim_bytes) + Data(1, name) + body;
    return U32(14) + U32(static_cast<std::uint32_t>(e.size())) + e;
  }
  static void Write(const fs::path& file, const std::string& elements) {
    std::string header(116, ' ');
    header.replace(0, 10, "MATLAB 5.0");
    header += std::string(8, '\0') + std::string("\x00\x01IM", 4);
    std::ofstream(file, std::ios::binary) << header << elements;
  }
};

const Eigen::MatrixXd kModelA{{0, 1}, {-4, -0.4}}, kModelB{{0}, {1}}, kModelC{{1, 0}};

TEST(MatIo, RoundTripIsBitwiseExact) {
  const fs::path dir = Scratch("mat_round_trip");
  const LinearModel m = TrickyModel();
  WriteMat(m, dir / "model.mat");
  ExpectSameModel(m, ReadMat(dir / "model.mat"));
}

TEST(MatIo, RoundTripOfStaticGainAndNoInputs) {
  const fs::path dir = Scratch("mat_edge");
  const LinearModel g = StaticGain();
  WriteMat(g, dir / "g.mat");
  LinearModel back = ReadMat(dir / "g.mat");
  EXPECT_EQ(back.provenance.source, (dir / "g.mat").string());  // no source stored: the file
  back.provenance.source.clear();
  ExpectSameModel(g, back);
  LinearModel autonomous;
  autonomous.A = kModelA;
  autonomous.B.resize(2, 0);
  autonomous.C = kModelC;
  autonomous.D.resize(1, 0);
  FillDefaultNames(autonomous);
  WriteMat(autonomous, dir / "free.mat");
  ExpectSameModel(autonomous, ReadMat(dir / "free.mat"), false);
}

TEST(MatIo, VariableClassesAndSizesAsMatlabExpects) {
  const fs::path file = Scratch("mat_classes") / "model.mat";
  WriteMat(TrickyModel(), file);
  mat_t* mat = Mat_Open(file.c_str(), MAT_ACC_RDONLY);
  ASSERT_NE(mat, nullptr);
  EXPECT_EQ(Mat_GetVersion(mat), MAT_FT_MAT5);
  struct Expect {
    const char* name;
    matio_classes cls;
    size_t rows, cols;
  };
  for (const Expect& e : {Expect{"A", MAT_C_DOUBLE, 4, 4}, Expect{"B", MAT_C_DOUBLE, 4, 2},
                          Expect{"C", MAT_C_DOUBLE, 3, 4}, Expect{"D", MAT_C_DOUBLE, 3, 2},
                          Expect{"StateName", MAT_C_CELL, 4, 1}, Expect{"InputName", MAT_C_CELL, 2, 1},
                          Expect{"OutputName", MAT_C_CELL, 3, 1}, Expect{"StateUnit", MAT_C_CELL, 4, 1},
                          Expect{"InputUnit", MAT_C_CELL, 2, 1}, Expect{"OutputUnit", MAT_C_CELL, 3, 1},
                          Expect{"Provenance", MAT_C_STRUCT, 1, 1}}) {
    matvar_t* v = Mat_VarReadInfo(mat, e.name);
    ASSERT_NE(v, nullptr) << e.name;
    EXPECT_EQ(v->class_type, e.cls) << e.name;
    EXPECT_EQ(v->rank, 2) << e.name;
    EXPECT_EQ(v->dims[0], e.rows) << e.name;
    EXPECT_EQ(v->dims[1], e.cols) << e.name;
    EXPECT_EQ(v->isComplex, 0) << e.name;
    Mat_VarFree(v);
  }
  // Cell elements are char rows holding the names, stored as UTF-16.
  matvar_t* names = Mat_VarRead(mat, "OutputName");
  ASSERT_NE(names, nullptr);
  matvar_t* third = Mat_VarGetCell(names, 2);
  ASSERT_NE(third, nullptr);
  EXPECT_EQ(third->class_type, MAT_C_CHAR);
  EXPECT_EQ(third->dims[0], 1u);
  EXPECT_EQ(third->dims[1], std::string("piston1.force").size());
  EXPECT_EQ(third->data_size, 2);
  const auto* u16 = static_cast<const mat_uint16_t*>(third->data);
  EXPECT_EQ(std::u16string(u16, u16 + third->dims[1]), u"piston1.force");
  Mat_VarFree(names);
  Mat_Close(mat);
}

TEST(MatIo, OperatingPointStructAndItsMessages) {
  // Written as a 1x1 struct of columns; what another tool writes in its
  // place is refused with the field named.
  const fs::path dir = Scratch("mat_op");
  const LinearModel m = WithOperatingPoint(TrickyModel());
  WriteMat(m, dir / "model.mat");
  ExpectSameModel(m, ReadMat(dir / "model.mat"));
  {
    RawMat raw(dir / "double.mat");
    raw.Abcd(kModelA, kModelB, kModelC, Eigen::MatrixXd::Zero(1, 1));
    raw.Double("OperatingPoint", Eigen::MatrixXd::Zero(2, 1));
  }
  EXPECT_EQ(InputErrorOf([&] { ReadMat(dir / "double.mat"); }),
            (dir / "double.mat").string() + ": variable 'OperatingPoint' is double, must be a 1x1 struct");
  {
    RawMat raw(dir / "short.mat");
    raw.Abcd(kModelA, kModelB, kModelC, Eigen::MatrixXd::Zero(1, 1));
    const char* fields[] = {"t_s", "x0", "x0_names", "x0_units", "u0", "y0", "residual", nullptr};
    size_t one[2] = {1, 1}, col[2] = {2, 1}, empty[2] = {0, 1};
    double t = 1.5, x[2] = {1, 2};
    matvar_t* st = Mat_VarCreateStruct2("OperatingPoint", 2, one, fields);
    Mat_VarSetStructFieldByName(st, "t_s", 0, Mat_VarCreate(nullptr, MAT_C_DOUBLE, MAT_T_DOUBLE, 2, one, &t, 0));
    Mat_VarSetStructFieldByName(st, "x0", 0, Mat_VarCreate(nullptr, MAT_C_DOUBLE, MAT_T_DOUBLE, 2, empty, nullptr, 0));
    Mat_VarSetStructFieldByName(st, "x0_names", 0, Mat_VarCreate(nullptr, MAT_C_CELL, MAT_T_CELL, 2, empty, nullptr, 0));
    Mat_VarSetStructFieldByName(st, "x0_units", 0, Mat_VarCreate(nullptr, MAT_C_CELL, MAT_T_CELL, 2, empty, nullptr, 0));
    Mat_VarSetStructFieldByName(st, "u0", 0, Mat_VarCreate(nullptr, MAT_C_DOUBLE, MAT_T_DOUBLE, 2, col, x, 0));
    raw.Put(st);
  }
  EXPECT_EQ(InputErrorOf([&] { ReadMat(dir / "short.mat"); }),
            (dir / "short.mat").string() + ": OperatingPoint.u0 has 2 entries, expected 1");
}

TEST(MatIo, AbcdOnlyFileGetsDefaultNames) {
  const fs::path file = Scratch("mat_abcd") / "other_tool.mat";
  RawMat(file).Abcd(kModelA, kModelB, kModelC, Eigen::MatrixXd::Zero(1, 1));
  const LinearModel m = ReadMat(file);
  EXPECT_EQ(m.A, kModelA);
  EXPECT_EQ(m.state_names, (std::vector<std::string>{"x1", "x2"}));
  EXPECT_EQ(m.input_names, (std::vector<std::string>{"u1"}));
  EXPECT_EQ(m.output_names, (std::vector<std::string>{"y1"}));
  EXPECT_EQ(m.state_units, (std::vector<std::string>{"", ""}));
  EXPECT_EQ(m.provenance.source, file.string());
  EXPECT_EQ(m.provenance.lvlin_version, "");
}

TEST(MatIo, EmptyDMeansNoFeedThrough) {
  const fs::path file = Scratch("mat_empty_d") / "m.mat";
  RawMat(file).Abcd(kModelA, kModelB, kModelC, Eigen::MatrixXd(0, 0));
  const LinearModel m = ReadMat(file);
  EXPECT_EQ(m.D, Eigen::MatrixXd::Zero(1, 1));
  // No inputs: B is 2x0 and D = [] stands for the 1x0 feed-through.
  RawMat(file).Abcd(kModelA, Eigen::MatrixXd(2, 0), kModelC, Eigen::MatrixXd(0, 0));
  const LinearModel free = ReadMat(file);
  EXPECT_EQ(free.D.rows(), 1);
  EXPECT_EQ(free.D.cols(), 0);
}

TEST(MatIo, OtherToolsNameForms) {
  const fs::path file = Scratch("mat_name_forms") / "m.mat";
  {
    RawMat raw(file);
    raw.Abcd(kModelA, kModelB, kModelC, Eigen::MatrixXd::Zero(1, 1));
    // StateName as a blank-padded char matrix ['alpha'; 'q    '], stored column-major.
    const char* rows[2] = {"alpha", "q    "};
    std::string column_major;
    for (int j = 0; j < 5; ++j)
      for (int i = 0; i < 2; ++i) column_major += rows[i][j];
    size_t dims[2] = {2, 5};
    raw.Put(Mat_VarCreate("StateName", MAT_C_CHAR, MAT_T_UTF8, 2, dims, column_major.data(), 0));
    // InputName as a 1x1 cell of a UTF-8 char row; OutputUnit as a cell holding [].
    size_t cdims[2] = {1, 1};
    matvar_t* in_cells[1] = {RawMat::Utf8(nullptr, "\u03b4_cmd")};
    raw.Put(Mat_VarCreate("InputName", MAT_C_CELL, MAT_T_CELL, 2, cdims, in_cells, 0));
    size_t edims[2] = {0, 0};
    matvar_t* unit_cells[1] = {Mat_VarCreate(nullptr, MAT_C_DOUBLE, MAT_T_DOUBLE, 2, edims, nullptr, 0)};
    raw.Put(Mat_VarCreate("OutputUnit", MAT_C_CELL, MAT_T_CELL, 2, cdims, unit_cells, 0));
  }
  const LinearModel m = ReadMat(file);
  EXPECT_EQ(m.state_names, (std::vector<std::string>{"alpha", "q"}));
  EXPECT_EQ(m.input_names, (std::vector<std::string>{"\u03b4_cmd"}));
  EXPECT_EQ(m.output_units, (std::vector<std::string>{""}));
  EXPECT_EQ(m.output_names, (std::vector<std::string>{"y1"}));
}

TEST(MatIo, Level73HdfFilesAreRead) {
  // MATLAB's save -v7.3 (HDF5), read through libmatio's HDF5 support.
  const fs::path file = Scratch("mat_v73") / "big.mat";
  {
    RawMat raw(file, MAT_FT_MAT73);
    raw.Abcd(kModelA, kModelB, kModelC, Eigen::MatrixXd::Zero(1, 1));
    size_t dims[2] = {2, 1};
    matvar_t* cells[2] = {RawMat::Utf8(nullptr, "aero.alpha"), RawMat::Utf8(nullptr, "body.rate.q")};
    raw.Put(Mat_VarCreate("StateName", MAT_C_CELL, MAT_T_CELL, 2, dims, cells, 0));
  }
  const LinearModel m = ReadMat(file);
  EXPECT_TRUE(BitwiseEqual(m.A, kModelA));
  EXPECT_EQ(m.state_names, (std::vector<std::string>{"aero.alpha", "body.rate.q"}));
}

TEST(MatIo, SparseMatricesAreAccepted) {
  const fs::path file = Scratch("mat_sparse") / "m.mat";
  {
    RawMat raw(file);
    // A = [0 1; -4 -0.4] in compressed sparse columns.
    mat_uint32_t ir[] = {1, 0, 1}, jc[] = {0, 1, 3};
    double x[] = {-4, 1, -0.4};
    mat_sparse_t sp{};
    sp.nzmax = 3, sp.ir = ir, sp.nir = 3, sp.jc = jc, sp.njc = 3, sp.ndata = 3, sp.data = x;
    size_t dims[2] = {2, 2};
    raw.Put(Mat_VarCreate("A", MAT_C_SPARSE, MAT_T_DOUBLE, 2, dims, &sp, MAT_F_DONT_COPY_DATA));
    raw.Double("B", kModelB);
    raw.Double("C", kModelC);
    raw.Double("D", Eigen::MatrixXd::Zero(1, 1));
  }
  EXPECT_EQ(ReadMat(file).A, kModelA);
}

TEST(MatIo, MissingOrUnreadableFile) {
  const fs::path dir = Scratch("mat_missing");
  EXPECT_EQ(InputErrorOf([&] { ReadMat(dir / "nope.mat"); }), (dir / "nope.mat").string() + ": no such file");
  EXPECT_EQ(InputErrorOf([&] { ReadMat(dir); }), dir.string() + ": is a folder, not a .mat file");
  WriteText(dir / "text.mat", "A = [1 2; 3 4]\n");
  const std::string prefix = (dir / "text.mat").string() + ": not a MATLAB .mat file (or unreadable)";
  const std::string what = InputErrorOf([&] { ReadMat(dir / "text.mat"); });
  EXPECT_EQ(what.substr(0, prefix.size()), prefix) << what;
}

TEST(MatIo, TruncatedFileIsReportedAsDamaged) {
  const fs::path dir = Scratch("mat_truncated");
  WriteMat(TrickyModel(), dir / "full.mat");
  std::ifstream in(dir / "full.mat", std::ios::binary);
  const std::string bytes(std::istreambuf_iterator<char>(in), {});
  WriteText(dir / "empty.mat", "");
  EXPECT_EQ(InputErrorOf([&] { ReadMat(dir / "empty.mat"); }),
            (dir / "empty.mat").string() + ": is empty, not a .mat file");
  // Cut inside the header of B, inside the data of D, inside a name cell and
  // inside the provenance struct: never a silent partial model.
  for (size_t cut : {size_t{300}, size_t{600}, size_t{1000}, bytes.size() - 40}) {
    std::ofstream(dir / "cut.mat", std::ios::binary) << bytes.substr(0, cut);
    const std::string prefix = (dir / "cut.mat").string() + ": damaged or truncated .mat file: ";
    const std::string what = InputErrorOf([&] { ReadMat(dir / "cut.mat"); });
    EXPECT_EQ(what.substr(0, prefix.size()), prefix) << cut << ": " << what;
  }
  // Every cut either throws InputError or (cut exactly between variables)
  // yields the original matrices: never wrong numbers.
  const LinearModel original = TrickyModel();
  for (size_t cut = 1; cut < bytes.size(); cut += 23) {
    std::ofstream(dir / "cut.mat", std::ios::binary) << bytes.substr(0, cut);
    try {
      const LinearModel m = ReadMat(dir / "cut.mat");
      EXPECT_TRUE(BitwiseEqual(m.A, original.A) && BitwiseEqual(m.D, original.D)) << cut;
    } catch (const InputError&) {
    }
  }
}

TEST(MatIo, DimensionsOfAnotherTypeAreRefused) {
  // Found by fuzzing (tests/fuzz/fuzz_mat): libmatio takes dimensions only
  // from a miINT32 element and left the struct field Provenance.lvlin_version
  // without any, which the reader then indexed (a null-pointer load).
  const fs::path dir = Scratch("mat_dims_type");
  WriteMat(TrickyModel(), dir / "full.mat");
  std::ifstream in(dir / "full.mat", std::ios::binary);
  std::string bytes(std::istreambuf_iterator<char>(in), {});
  // The field's char data (UTF-16) follows its dimensions tag (8 bytes), the
  // 2 dimensions (8), its empty name (8) and its data tag (8).
  std::string version_utf16;
  for (const char* c = kVersion; *c; ++c) version_utf16 += std::string{*c, '\0'};
  const size_t data = bytes.find(version_utf16);
  ASSERT_NE(data, std::string::npos);
  ASSERT_EQ(bytes[data - 32], '\x05');  // miINT32
  bytes[data - 31] = '\x09';             // type 0x905
  std::ofstream(dir / "bad.mat", std::ios::binary) << bytes;
  EXPECT_EQ(
      InputErrorOf([&] { ReadMat(dir / "bad.mat"); }),
      (dir / "bad.mat").string() + ": damaged or truncated .mat file: variable 'Provenance' has malformed dimensions");
}

TEST(MatIo, EmptyArrayWithHugeDataTagIsRefused) {
  // Found by fuzzing (tests/fuzz/fuzz_mat): an empty (1x0) char array whose
  // data tag claims 3.7 GB; the layout check skipped data of empty arrays and
  // libmatio asked calloc for what the tag says.
  const fs::path file = Scratch("mat_empty_huge") / "m.mat";
  const std::string empty_name =
      HandMat::Matrix(4, {1, 0}, "", HandMat::U32(4) + HandMat::U32(0xe05fffffu));  // miUINT16
  HandMat::Write(file, HandMat::Matrix(6, {2, 2}, "A", HandMat::Doubles({0, -4, 1, -0.4})) +
                           HandMat::Matrix(6, {2, 1}, "B", HandMat::Doubles({0, 1})) +
                           HandMat::Matrix(6, {1, 2}, "C", HandMat::Doubles({1, 0})) +
                           HandMat::Matrix(6, {1, 1}, "D", HandMat::Doubles({0})) +
                           HandMat::Matrix(1, {1, 1}, "InputName", empty_name));
  EXPECT_EQ(InputErrorOf([&] { ReadMat(file); }),
            file.string() + ": damaged or truncated .mat file: variable 'InputName' ends inside its data");
}

TEST(MatIo, MissingMatrixNamed) {
  const fs::path file = Scratch("mat_no_b") / "file.mat";
  {
    RawMat raw(file);
    raw.Double("A", kModelA);
    raw.Double("C", kModelC);
    raw.Double("D", Eigen::MatrixXd::Zero(1, 1));
  }
  EXPECT_EQ(InputErrorOf([&] { ReadMat(file); }), file.string() + ": no variable 'B'");
}

TEST(MatIo, WrongClassesRejected) {
  const fs::path dir = Scratch("mat_classes_bad");
  {
    RawMat raw(dir / "single.mat");
    float a[4] = {0, -4, 1, -0.4f};
    size_t dims[2] = {2, 2};
    raw.Put(Mat_VarCreate("A", MAT_C_SINGLE, MAT_T_SINGLE, 2, dims, a, 0));
  }
  EXPECT_EQ(InputErrorOf([&] { ReadMat(dir / "single.mat"); }),
            (dir / "single.mat").string() + ": variable 'A' is single, must be real double, integer or logical");
  {
    RawMat raw(dir / "complex.mat");
    raw.Double("A", kModelA);
    double re[2] = {0, 1}, im[2] = {1, 0};
    mat_complex_split_t z{re, im};
    size_t dims[2] = {2, 1};
    raw.Put(Mat_VarCreate("B", MAT_C_DOUBLE, MAT_T_DOUBLE, 2, dims, &z, MAT_F_COMPLEX));
  }
  EXPECT_EQ(InputErrorOf([&] { ReadMat(dir / "complex.mat"); }),
            (dir / "complex.mat").string() + ": variable 'B' is complex, must be real double");
  {
    RawMat raw(dir / "int.mat");
    raw.Double("A", kModelA);
    raw.Double("B", kModelB);
    mat_int32_t c[2] = {1, 0};
    size_t dims[2] = {1, 2};
    raw.Put(Mat_VarCreate("C", MAT_C_INT32, MAT_T_INT32, 2, dims, c, 0));
  }
  // int32 C is read (see IntegerAndLogicalClassesConvertExactly); the file lacks D.
  EXPECT_EQ(InputErrorOf([&] { ReadMat(dir / "int.mat"); }), (dir / "int.mat").string() + ": no variable 'D'");
  {
    RawMat raw(dir / "cube.mat");
    double a[8] = {};
    size_t dims[3] = {2, 2, 2};
    raw.Put(Mat_VarCreate("A", MAT_C_DOUBLE, MAT_T_DOUBLE, 3, dims, a, 0));
  }
  EXPECT_EQ(InputErrorOf([&] { ReadMat(dir / "cube.mat"); }),
            (dir / "cube.mat").string() + ": variable 'A' has 3 dimensions, must be a matrix");
  {
    RawMat raw(dir / "names.mat");
    raw.Abcd(kModelA, kModelB, kModelC, Eigen::MatrixXd::Zero(1, 1));
    raw.Double("StateName", Eigen::MatrixXd::Ones(2, 1));
  }
  EXPECT_EQ(InputErrorOf([&] { ReadMat(dir / "names.mat"); }),
            (dir / "names.mat").string() + ": variable 'StateName' is double, must be a cell array of char");
}

TEST(MatIo, BadModelsNamedByFile) {
  const fs::path dir = Scratch("mat_bad_models");
  RawMat(dir / "square.mat").Abcd(Eigen::MatrixXd::Zero(2, 3), kModelB, kModelC, Eigen::MatrixXd::Zero(1, 1));
  EXPECT_EQ(InputErrorOf([&] { ReadMat(dir / "square.mat"); }),
            (dir / "square.mat").string() + ": A is 2x3, must be square");
  RawMat(dir / "rows.mat").Abcd(kModelA, Eigen::MatrixXd::Zero(3, 1), kModelC, Eigen::MatrixXd::Zero(1, 1));
  EXPECT_EQ(InputErrorOf([&] { ReadMat(dir / "rows.mat"); }),
            (dir / "rows.mat").string() + ": B has 3 rows but A is 2x2");
  RawMat(dir / "d.mat").Abcd(kModelA, kModelB, kModelC, Eigen::MatrixXd::Zero(2, 1));
  EXPECT_EQ(InputErrorOf([&] { ReadMat(dir / "d.mat"); }),
            (dir / "d.mat").string() + ": D is 2x1 but C has 1 row and B has 1 column (expected 1x1)");
  Eigen::MatrixXd nan_a = kModelA;
  nan_a(0, 1) = std::nan("");
  RawMat(dir / "nan.mat").Abcd(nan_a, kModelB, kModelC, Eigen::MatrixXd::Zero(1, 1));
  EXPECT_EQ(InputErrorOf([&] { ReadMat(dir / "nan.mat"); }), (dir / "nan.mat").string() + ": A(1,2) is NaN");
  Eigen::MatrixXd inf_c = kModelC;
  inf_c(0, 1) = -HUGE_VAL;
  RawMat(dir / "inf.mat").Abcd(kModelA, kModelB, inf_c, Eigen::MatrixXd::Zero(1, 1));
  EXPECT_EQ(InputErrorOf([&] { ReadMat(dir / "inf.mat"); }), (dir / "inf.mat").string() + ": C(1,2) is -Inf");
  {
    RawMat raw(dir / "count.mat");
    raw.Abcd(kModelA, kModelB, kModelC, Eigen::MatrixXd::Zero(1, 1));
    size_t dims[2] = {1, 1};
    matvar_t* cells[1] = {RawMat::Utf8(nullptr, "alpha")};
    raw.Put(Mat_VarCreate("StateName", MAT_C_CELL, MAT_T_CELL, 2, dims, cells, 0));
  }
  EXPECT_EQ(InputErrorOf([&] { ReadMat(dir / "count.mat"); }),
            (dir / "count.mat").string() + ": StateName has 1 entry for 2 states");
}

TEST(MatIo, WriterRefusesMalformedModel) {
  LinearModel m = TrickyModel();
  m.B(1, 0) = std::nan("");
  const fs::path file = Scratch("mat_refuse") / "m.mat";
  EXPECT_EQ(InputErrorOf([&] { WriteMat(m, file); }), file.string() + ": B(2,1) is NaN");
  EXPECT_FALSE(fs::exists(file));
}

// ---- malformed files (found with AddressSanitizer and a corpus) --------------

void PutSparse(RawMat& raw, const char* name, std::vector<mat_uint32_t> ir, std::vector<mat_uint32_t> jc,
               std::vector<double> x, size_t rows, size_t cols) {
  mat_sparse_t sp{};
  sp.nzmax = static_cast<mat_uint32_t>(x.size()), sp.ir = ir.data(), sp.nir = static_cast<mat_uint32_t>(ir.size());
  sp.jc = jc.data(), sp.njc = static_cast<mat_uint32_t>(jc.size());
  sp.ndata = static_cast<mat_uint32_t>(x.size()), sp.data = x.data();
  size_t dims[2] = {rows, cols};
  raw.Put(Mat_VarCreate(name, MAT_C_SPARSE, MAT_T_DOUBLE, 2, dims, &sp, MAT_F_DONT_COPY_DATA));
}

TEST(MatIo, SparseRowIndexOutOfRangeRefused) {
  const fs::path file = Scratch("mat_sparse_row") / "m.mat";
  {
    RawMat raw(file);
    PutSparse(raw, "A", {1, 0, 5}, {0, 1, 3}, {-4, 1, -0.4}, 2, 2);  // row 6 of a 2x2
    raw.Double("B", kModelB);
    raw.Double("C", kModelC);
    raw.Double("D", Eigen::MatrixXd::Zero(1, 1));
  }
  EXPECT_EQ(InputErrorOf([&] { ReadMat(file); }),
            file.string() + ": variable 'A': sparse row index 6 (column 2) is out of range 1..2");
}

TEST(MatIo, SparseDecreasingColumnPointersRefused) {
  const fs::path file = Scratch("mat_sparse_jc") / "m.mat";
  {
    RawMat raw(file);
    PutSparse(raw, "A", {1, 0, 1}, {0, 3, 1}, {-4, 1, -0.4}, 2, 2);
    raw.Double("B", kModelB);
    raw.Double("C", kModelC);
    raw.Double("D", Eigen::MatrixXd::Zero(1, 1));
  }
  EXPECT_EQ(InputErrorOf([&] { ReadMat(file); }),
            file.string() + ": variable 'A': sparse column pointers decrease at column 2 (3, then 1)");
  {
    RawMat raw(file);
    PutSparse(raw, "A", {1, 0, 1}, {0, 1, 4}, {-4, 1, -0.4}, 2, 2);  // 4 entries claimed, 3 stored
    raw.Double("B", kModelB);
  }
  EXPECT_EQ(InputErrorOf([&] { ReadMat(file); }),
            file.string() +
                ": variable 'A': sparse column pointers claim 4 entries, the file "
                "holds 3 row indices and 3 values");
}

TEST(MatIo, DataShorterThanHeaderRefused) {
  const fs::path file = Scratch("mat_short_data") / "m.mat";
  // A says 2x2 but holds 2 doubles; B follows, whose bytes libmatio read as A's.
  HandMat::Write(file, HandMat::Matrix(6, {2, 2}, "A", HandMat::Doubles({0, 1})) +
                           HandMat::Matrix(6, {2, 1}, "B", HandMat::Doubles({0, 1})));
  EXPECT_EQ(InputErrorOf([&] { ReadMat(file); }),
            file.string() + ": variable 'A': 2x2 double needs 32 bytes of data, the file holds 16");
}

TEST(MatIo, HugeHeaderDimensionsRefusedBeforeAllocating) {
  const fs::path dir = Scratch("mat_huge");
  HandMat::Write(dir / "dense.mat", HandMat::Matrix(6, {100000, 100000}, "A", HandMat::Doubles({0, 1})));
  EXPECT_EQ(InputErrorOf([&] { ReadMat(dir / "dense.mat"); }),
            (dir / "dense.mat").string() +
                ": variable 'A': 100000x100000 double needs 80000000000 bytes of data, the file holds 16");
  // A sparse header holds only its entries; the dense model would not fit.
  HandMat::Write(dir / "sparse.mat", HandMat::Matrix(5, {100000, 100000}, "A",
                                                     HandMat::Ints({0}) + HandMat::Ints({0, 1}) +
                                                         HandMat::Doubles({1})));
  EXPECT_EQ(InputErrorOf([&] { ReadMat(dir / "sparse.mat"); }),
            (dir / "sparse.mat").string() +
                ": A is 100000x100000 (10000000000 entries, sparse), more than lvlin's limit of 100000000 "
                "entries per matrix not stored entry by entry");
  // 0 x 10^9 holds no entry at all but would be 10^9 named inputs.
  HandMat::Write(dir / "wide.mat", HandMat::Matrix(6, {2, 2}, "A", HandMat::Doubles({0, 1, -4, -0.4})) +
                                       HandMat::Matrix(6, {0, 1000000000}, "B", HandMat::Data(9, "")));
  EXPECT_EQ(InputErrorOf([&] { ReadMat(dir / "wide.mat"); }),
            (dir / "wide.mat").string() + ": B is 0x1000000000, more than lvlin's limit of 1000000 columns per matrix");
  // Found by fuzzing (tests/fuzz/fuzz_mat): 67 million outputs in no bytes
  // took 2 GB of default names (and as much for their units) and 14 s.
  HandMat::Write(dir / "tall.mat", HandMat::Matrix(6, {2, 2}, "A", HandMat::Doubles({0, 1, -4, -0.4})) +
                                       HandMat::Matrix(6, {2, 1}, "B", HandMat::Doubles({0, 1})) +
                                       HandMat::Matrix(6, {67108869, 0}, "C", HandMat::Data(9, "")));
  EXPECT_EQ(InputErrorOf([&] { ReadMat(dir / "tall.mat"); }),
            (dir / "tall.mat").string() + ": C is 67108869x0, more than lvlin's limit of 1000000 rows per matrix");
  // D = [] stands for zeros(p, m): 10^12 entries no byte of the file holds.
  HandMat::Write(dir / "empty_d.mat", HandMat::Matrix(6, {0, 0}, "A", HandMat::Data(9, "")) +
                                          HandMat::Matrix(6, {0, 1000000}, "B", HandMat::Data(9, "")) +
                                          HandMat::Matrix(6, {1000000, 0}, "C", HandMat::Data(9, "")) +
                                          HandMat::Matrix(6, {0, 0}, "D", HandMat::Data(9, "")));
  EXPECT_EQ(InputErrorOf([&] { ReadMat(dir / "empty_d.mat"); }),
            (dir / "empty_d.mat").string() +
                ": D = [] (zeros of C's rows by B's columns) is 1000000x1000000 (1000000000000 entries, sparse), "
                "more than lvlin's limit of 100000000 entries per matrix not stored entry by entry");
  // A cell array of 10^9 names in 0 bytes.
  HandMat::Write(dir / "cell.mat", HandMat::Matrix(1, {1000000000, 1}, "StateName", ""));
  EXPECT_EQ(InputErrorOf([&] { ReadMat(dir / "cell.mat"); }),
            (dir / "cell.mat").string() +
                ": variable 'StateName': 1000000000x1 cell needs at least 8000000000 bytes of data, the "
                "file holds 0");
}

TEST(MatIo, OpaqueObjectsPassTheLayoutCheck) {
  // A MATLAB string array is an opaque object: flags, then names, no dimensions.
  const fs::path file = Scratch("mat_opaque") / "m.mat";
  const std::string body = HandMat::Data(6, HandMat::U32(17) + HandMat::U32(0)) + HandMat::Data(1, "Notes") +
                           HandMat::Data(1, "MCOS") + HandMat::Data(1, "string") + HandMat::Data(2, "abc");
  HandMat::Write(file, HandMat::Matrix(6, {2, 2}, "A", HandMat::Doubles({0, -4, 1, -0.4})) +
                           HandMat::Matrix(6, {2, 1}, "B", HandMat::Doubles({0, 1})) +
                           HandMat::Matrix(6, {1, 2}, "C", HandMat::Doubles({1, 0})) +
                           HandMat::Matrix(6, {1, 1}, "D", HandMat::Doubles({0})) + HandMat::U32(14) +
                           HandMat::U32(static_cast<std::uint32_t>(body.size())) + body);
  EXPECT_TRUE(BitwiseEqual(ReadMat(file).A, kModelA));
}

TEST(MatIo, CompressedVariablesPassTheLayoutCheck) {
  const fs::path file = Scratch("mat_zlib") / "m.mat";
  {
    RawMat raw(file, MAT_FT_MAT5, MAT_COMPRESSION_ZLIB);
    raw.Abcd(kModelA, kModelB, kModelC, Eigen::MatrixXd::Zero(1, 1));
    size_t dims[2] = {2, 1};
    matvar_t* cells[2] = {RawMat::Utf8(nullptr, "aero.alpha"), RawMat::Utf8(nullptr, "body.rate.q")};
    raw.Put(Mat_VarCreate("StateName", MAT_C_CELL, MAT_T_CELL, 2, dims, cells, 0));
  }
  const LinearModel m = ReadMat(file);
  EXPECT_TRUE(BitwiseEqual(m.A, kModelA));
  EXPECT_EQ(m.state_names, (std::vector<std::string>{"aero.alpha", "body.rate.q"}));
}

TEST(MatIo, IntegerAndLogicalClassesConvertExactly) {
  // As scipy.io.savemat writes numpy int64 arrays, and MATLAB logical/intN.
  const fs::path file = Scratch("mat_int") / "m.mat";
  {
    RawMat raw(file);
    mat_int64_t a[4] = {0, -4, 1, -9007199254740992LL};  // -2^53: exact
    size_t dims[2] = {2, 2};
    raw.Put(Mat_VarCreate("A", MAT_C_INT64, MAT_T_INT64, 2, dims, a, 0));
    mat_uint8_t b[2] = {0, 1};
    size_t bdims[2] = {2, 1};
    raw.Put(Mat_VarCreate("B", MAT_C_UINT8, MAT_T_UINT8, 2, bdims, b, MAT_F_LOGICAL));
    mat_uint64_t c[2] = {18446744073709549568ULL, 0};  // 2^64 - 2048: exact
    size_t cdims[2] = {1, 2};
    raw.Put(Mat_VarCreate("C", MAT_C_UINT64, MAT_T_UINT64, 2, cdims, c, 0));
    mat_int16_t d[1] = {-3};
    size_t ddims[2] = {1, 1};
    raw.Put(Mat_VarCreate("D", MAT_C_INT16, MAT_T_INT16, 2, ddims, d, 0));
  }
  const LinearModel m = ReadMat(file);
  EXPECT_EQ(m.A, (Eigen::MatrixXd{{0, 1}, {-4, -9007199254740992.0}}));
  EXPECT_EQ(m.B, kModelB);
  EXPECT_EQ(m.C, (Eigen::MatrixXd{{18446744073709549568.0, 0}}));
  EXPECT_EQ(m.D, Eigen::MatrixXd::Constant(1, 1, -3));
  {
    RawMat raw(file);
    raw.Double("A", kModelA);
    mat_int64_t b[2] = {0, 9007199254740993LL};  // 2^53 + 1: no double
    size_t dims[2] = {2, 1};
    raw.Put(Mat_VarCreate("B", MAT_C_INT64, MAT_T_INT64, 2, dims, b, 0));
  }
  EXPECT_EQ(
      InputErrorOf([&] { ReadMat(file); }),
      file.string() + ": variable 'B': B(2,1) = 9007199254740993 (int64) is not exactly representable as a double");
}

#if defined(LVLIN_OCTAVE_CLI) || defined(LVLIN_PYTHON_SCIPY)
// What the other tool must print for TrickyModel: the IEEE bits of A, B, C, D
// column by column (as MATLAB's num2hex), then the names, one per line.
std::string ExpectedDump(const LinearModel& m) {
  std::ostringstream out;
  for (const Eigen::MatrixXd* x : {&m.A, &m.B, &m.C, &m.D})
    for (Eigen::Index k = 0; k < x->size(); ++k) {
      std::uint64_t bits;
      std::memcpy(&bits, x->data() + k, sizeof bits);
      char hex[17];
      std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(bits));
      out << hex << '\n';
    }
  for (const auto* list : {&m.state_names, &m.input_names, &m.output_names, &m.output_units})
    for (const auto& s : *list) out << s << '\n';
  return out.str();
}

#endif

#ifdef LVLIN_OCTAVE_CLI
TEST(MatIo, OctaveLoadsEveryBitAndName) {
  const fs::path dir = Scratch("mat_octave");
  WriteMat(TrickyModel(), dir / "model.mat");
  const std::string script =
      "s = load('" + (dir / "model.mat").string() + "'); f = fopen('" + (dir / "dump.txt").string() + "', 'w');"
      "for k = {'A','B','C','D'}, v = s.(k{1}); fprintf(f, '%s\\n', cellstr(num2hex(v(:)')){:}); end;"
      "fprintf(f, '%s\\n', s.StateName{:}, s.InputName{:}, s.OutputName{:}, s.OutputUnit{:});"
      "fprintf(f, '%s %dx%d\\n', class(s.StateName), size(s.StateName)); fclose(f);";
  const std::string cmd = std::string(LVLIN_OCTAVE_CLI) + " -q --no-gui --eval \"" + script + "\" 2>/dev/null";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  EXPECT_EQ(ReadText(dir / "dump.txt"), ExpectedDump(TrickyModel()) + "cell 4x1\n");
}

TEST(MatIo, ReadsWhatOctaveSaves) {
  // Octave's save -v7 is MAT5 with zlib-compressed variables; names as a
  // column cell, D = [] and 'char' units as Octave users write them.
  const fs::path file = Scratch("mat_octave_saved") / "octave.mat";
  const std::string script =
      "A = [0 1; -4 -0.4]; B = [0; 1]; C = [1 0]; D = []; StateName = {'body.pitch'; 'body.rate.q'};"
      "InputName = {'nozzle.pitch.cmd'}; OutputUnit = {'rad'}; save('-v7', '" + file.string() +
      "', 'A', 'B', 'C', 'D', 'StateName', 'InputName', 'OutputUnit');";
  const std::string cmd = std::string(LVLIN_OCTAVE_CLI) + " -q --no-gui --eval \"" + script + "\" 2>/dev/null";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  const LinearModel m = ReadMat(file);
  EXPECT_TRUE(BitwiseEqual(m.A, kModelA));
  EXPECT_EQ(m.D, Eigen::MatrixXd::Zero(1, 1));
  EXPECT_EQ(m.state_names, (std::vector<std::string>{"body.pitch", "body.rate.q"}));
  EXPECT_EQ(m.input_names, (std::vector<std::string>{"nozzle.pitch.cmd"}));
  EXPECT_EQ(m.output_units, (std::vector<std::string>{"rad"}));
}
#endif

#ifdef LVLIN_PYTHON_SCIPY
TEST(MatIo, ScipyLoadmatReadsEveryBitAndName) {
  const fs::path dir = Scratch("mat_scipy");
  WriteMat(TrickyModel(), dir / "model.mat");
  const fs::path py = dir / "dump.py";
  WriteText(py,
            "import struct, sys, scipy.io\n"
            "d = scipy.io.loadmat(sys.argv[1], uint16_codec='utf-16')\n"
            "with open(sys.argv[2], 'w') as f:\n"
            "    for k in 'ABCD':\n"
            "        for x in d[k].flatten(order='F'):\n"
            "            f.write(struct.pack('>d', x).hex() + '\\n')\n"
            "    for k in ['StateName', 'InputName', 'OutputName', 'OutputUnit']:\n"
            "        for c in d[k][:, 0]:\n"
            "            f.write((c[0] if c.size else '') + '\\n')\n"
            "    f.write('%s %dx%d\\n' % (d['StateName'].dtype, *d['StateName'].shape))\n");
  const std::string cmd = std::string(LVLIN_PYTHON_SCIPY) + " " + py.string() + " " + (dir / "model.mat").string() +
                          " " + (dir / "dump.txt").string();
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  EXPECT_EQ(ReadText(dir / "dump.txt"), ExpectedDump(TrickyModel()) + "object 4x1\n");
}

TEST(MatIo, ScipyLoadmatReadsTheOperatingPoint) {
  const fs::path dir = Scratch("mat_scipy_op");
  const LinearModel m = WithOperatingPoint(TrickyModel());
  WriteMat(m, dir / "model.mat");
  WriteText(dir / "dump.py",
            "import struct, sys, scipy.io\n"
            "d = scipy.io.loadmat(sys.argv[1], uint16_codec='utf-16')\n"
            "op = d['OperatingPoint'][0, 0]\n"
            "with open(sys.argv[2], 'w') as f:\n"
            "    for k in ['t_s', 'x0', 'u0', 'y0', 'residual']:\n"
            "        f.write(k + ' %dx%d' % op[k].shape + '\\n')\n"
            "        for x in op[k].flatten(order='F'):\n"
            "            f.write(struct.pack('>d', x).hex() + '\\n')\n"
            "    for k in ['x0_names', 'x0_units']:\n"
            "        for c in op[k][:, 0]:\n"
            "            f.write((c[0] if c.size else '') + '\\n')\n");
  const std::string cmd = std::string(LVLIN_PYTHON_SCIPY) + " " + (dir / "dump.py").string() + " " +
                          (dir / "model.mat").string() + " " + (dir / "dump.txt").string();
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  const ModelOperatingPoint& op = *m.operating_point;
  std::ostringstream expected;
  auto hex = [&](const Eigen::VectorXd& v) {
    for (Eigen::Index k = 0; k < v.size(); ++k) {
      std::uint64_t bits;
      std::memcpy(&bits, v.data() + k, sizeof bits);
      char h[17];
      std::snprintf(h, sizeof h, "%016llx", static_cast<unsigned long long>(bits));
      expected << h << '\n';
    }
  };
  expected << "t_s 1x1\n";
  hex(Eigen::VectorXd::Constant(1, op.t_s));
  for (const auto& [name, v] : {std::pair<const char*, const Eigen::VectorXd*>{"x0", &op.x0}, {"u0", &op.u0},
                                {"y0", &op.y0}, {"residual", &op.residual}}) {
    expected << name << " " << v->size() << "x1\n";
    hex(*v);
  }
  for (const auto* list : {&op.x0_names, &op.x0_units})
    for (const auto& s : *list) expected << s << '\n';
  EXPECT_EQ(ReadText(dir / "dump.txt"), expected.str());
}

TEST(MatIo, ReadsWhatScipySaves) {
  // scipy.io.savemat: names as an object array (a cell), compressed or not.
  const fs::path dir = Scratch("mat_scipy_saved");
  WriteText(dir / "save.py",
            "import sys, numpy as np, scipy.io\n"
            "names = np.empty((2, 1), dtype=object); names[0, 0] = 'body.pitch'; names[1, 0] = 'body.rate.q'\n"
            "m = {'A': np.array([[0, 1], [-4, -0.4]]), 'B': np.array([[0.0], [1.0]]),\n"
            "     'C': np.array([[1.0, 0.0]]), 'D': np.zeros((1, 1)), 'StateName': names}\n"
            "scipy.io.savemat(sys.argv[1], m, do_compression=True)\n"
            "scipy.io.savemat(sys.argv[2], m)\n");
  const std::string cmd = std::string(LVLIN_PYTHON_SCIPY) + " " + (dir / "save.py").string() + " " +
                          (dir / "z.mat").string() + " " + (dir / "plain.mat").string();
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  for (const char* f : {"z.mat", "plain.mat"}) {
    const LinearModel m = ReadMat(dir / f);
    EXPECT_TRUE(BitwiseEqual(m.A, kModelA)) << f;
    EXPECT_EQ(m.state_names, (std::vector<std::string>{"body.pitch", "body.rate.q"})) << f;
  }
}
#endif

}  // namespace
}  // namespace lvlin
