// JSON, Matrix Market and CSV export/import, and the Export/Import
// dispatch. Every round trip must give back the same doubles bit for bit.

#include <cmath>
#include <cstdint>

#include "lib/model_io.h"
#include "lib/output_dir.h"
#include "tests/lib/io_test_util.h"

namespace lvlin {
namespace {
using namespace lvlin::testing;

// ---- JSON ------------------------------------------------------------------

TEST(JsonIo, RoundTripIsBitwiseExact) {
  const fs::path file = Scratch("json_round_trip") / "model.json";
  const LinearModel m = TrickyModel();
  WriteJson(m, file);
  ExpectSameModel(m, ReadJson(file));
  // The layout scripts rely on.
  const nlohmann::json j = nlohmann::json::parse(ReadText(file));
  EXPECT_EQ(j["format"], "lvlin.linear_model");
  EXPECT_EQ(j["dims"]["states"], 4);
  EXPECT_EQ(j["dims"]["inputs"], 2);
  EXPECT_EQ(j["dims"]["outputs"], 3);
  EXPECT_EQ(j["A"].size(), 4u);
  EXPECT_EQ(j["A"][0][1].get<double>(), 1.0 / 3.0);  // rows first
  EXPECT_EQ(j["output_units"][2], "N");
  EXPECT_EQ(j["provenance"]["flight_time_s"], 12.5);
  EXPECT_NE(ReadText(file).find("-0.0"), std::string::npos);
}

TEST(JsonIo, NullProvenanceNumbersAndStaticGain) {
  const fs::path dir = Scratch("json_edge");
  LinearModel g = StaticGain();
  WriteJson(g, dir / "g.json");
  const LinearModel back = ReadJson(dir / "g.json");
  EXPECT_TRUE(std::isnan(back.provenance.flight_time_s));
  EXPECT_EQ(back.provenance.source, (dir / "g.json").string());
  EXPECT_TRUE(BitwiseEqual(back.D, g.D));
  EXPECT_EQ(back.num_inputs(), 2);
  EXPECT_EQ(back.num_states(), 0);
}

TEST(JsonIo, MinimalHandWrittenFile) {
  const fs::path file = Scratch("json_minimal") / "m.json";
  WriteText(file, R"({"A": [[0, 1], [-4, -0.4]], "B": [[0], [1]], "C": [[1, 0]], "D": [[0]]})");
  const LinearModel m = ReadJson(file);
  EXPECT_EQ(m.A(1, 1), -0.4);
  EXPECT_EQ(m.input_names, (std::vector<std::string>{"u1"}));
  EXPECT_EQ(m.state_units, (std::vector<std::string>{"", ""}));
}

TEST(JsonIo, BadInputMessages) {
  const fs::path dir = Scratch("json_bad");
  const std::string f = (dir / "m.json").string();
  EXPECT_EQ(InputErrorOf([&] { ReadJson(dir / "nope.json"); }), (dir / "nope.json").string() + ": no such file");
  WriteText(dir / "m.json", "{\n  \"A\": [[1, 2],\n  ]\n}");
  EXPECT_EQ(InputErrorOf([&] { ReadJson(dir / "m.json"); }),
            f + ": invalid JSON: parse error at line 3, column 3: syntax error while parsing value - "
                "unexpected ']'; expected '[', '{', or a literal");
  WriteText(dir / "m.json", R"({"A": [[0, 1], [-4, -0.4]], "C": [[1, 0]], "D": [[0]]})");
  EXPECT_EQ(InputErrorOf([&] { ReadJson(dir / "m.json"); }), f + ": no key 'B'");
  WriteText(dir / "m.json", R"({"A": [[0, 1], [-4]], "B": [[0], [1]], "C": [[1, 0]], "D": [[0]]})");
  EXPECT_EQ(InputErrorOf([&] { ReadJson(dir / "m.json"); }), f + ": A: row 2 has 1 entry, expected 2");
  WriteText(dir / "m.json", R"({"A": [[0, 1], [-4, "x"]], "B": [[0], [1]], "C": [[1, 0]], "D": [[0]]})");
  EXPECT_EQ(InputErrorOf([&] { ReadJson(dir / "m.json"); }), f + ": A(2,2) is not a number");
  WriteText(dir / "m.json", R"({"A": [[0, 1], [-4, 0]], "B": [[0], [1]], "C": [[1, 0]], "D": [[0]],
                                "state_names": ["a", 3]})");
  EXPECT_EQ(InputErrorOf([&] { ReadJson(dir / "m.json"); }), f + ": state_names: must be a list of strings");
  WriteText(dir / "m.json", R"({"A": [[0, 1], [-4, 0]], "B": [[0], [1]], "C": [[1, 0]], "D": [[0]],
                                "input_names": ["a", "b"]})");
  EXPECT_EQ(InputErrorOf([&] { ReadJson(dir / "m.json"); }), f + ": input_names: has 2 entries, expected 1");
  WriteText(dir / "m.json", R"({"dims": {"states": 3}, "A": [[0, 1], [-4, 0]], "B": [[0], [1]], "C": [[1, 0]], "D": [[0]]})");
  EXPECT_EQ(InputErrorOf([&] { ReadJson(dir / "m.json"); }), f + ": A: has 2 rows, expected 3");
  WriteText(dir / "m.json", R"({"A": [[0, 1, 2], [-4, 0, 1]], "B": [[0], [1]], "C": [[1, 0]], "D": [[0]]})");
  EXPECT_EQ(InputErrorOf([&] { ReadJson(dir / "m.json"); }), f + ": A: row 1 has 3 entries, expected 2");
  WriteText(dir / "m.json", "[1, 2]");
  EXPECT_EQ(InputErrorOf([&] { ReadJson(dir / "m.json"); }), f + ": must be a JSON object");
}

// ---- Matrix Market ---------------------------------------------------------

TEST(JsonIo, HugeDimensionsRefusedBeforeAllocating) {
  const fs::path dir = Scratch("json_huge");
  const std::string f = (dir / "m.json").string();
  WriteText(dir / "m.json",
            R"({"dims": {"states": 0, "inputs": 1000000000000, "outputs": 0}, "A": [], "B": [], "C": [], "D": []})");
  EXPECT_EQ(InputErrorOf([&] { ReadJson(dir / "m.json"); }),
            f + ": dims.inputs: 1000000000000 is more than lvlin's limit of 1000000");
  // Within the limit, but D's rows do not hold what dims say: refused before D is allocated.
  WriteText(dir / "m.json",
            R"({"dims": {"states": 0, "inputs": 1000000, "outputs": 2}, "A": [], "B": [], "C": [[], []],
                "D": [[1], [2]]})");
  EXPECT_EQ(InputErrorOf([&] { ReadJson(dir / "m.json"); }), f + ": D: row 1 has 1 entry, expected 1000000");
}

TEST(JsonIo, NumberBeyondDoubleRangeNamesTheEntry) {
  const fs::path dir = Scratch("json_1e400");
  const std::string f = (dir / "m.json").string();
  WriteText(dir / "m.json", R"({"A": [[0, 1], [1e400, 0]], "B": [[0], [1]], "C": [[1, 0]], "D": [[0]]})");
  EXPECT_EQ(InputErrorOf([&] { ReadJson(dir / "m.json"); }),
            f + ": A(2,1): number overflow parsing '1e400' (beyond the range of a double)");
  WriteText(dir / "m.json", R"({"A": [[0]], "B": [[0]], "C": [[1]], "D": [[0]], "provenance": {"flight_time_s": -1e999}})");
  EXPECT_EQ(InputErrorOf([&] { ReadJson(dir / "m.json"); }),
            f + ": provenance.flight_time_s: number overflow parsing '-1e999' (beyond the range of a double)");
  WriteText(dir / "m.json", R"({"A": [[0]], "B": [[0]], "C": [[1]], "D": [[0]], "state_names": ["x", 2e308]})");
  EXPECT_EQ(InputErrorOf([&] { ReadJson(dir / "m.json"); }),
            f + ": state_names[1]: number overflow parsing '2e308' (beyond the range of a double)");
}

TEST(MatrixMarketIo, RoundTripIsBitwiseExact) {
  const fs::path dir = Scratch("mtx_round_trip");
  const LinearModel m = TrickyModelBelow1e308();
  WriteMatrixMarket(m, dir);
  ExpectSameModel(m, ReadMatrixMarket(dir));
  const std::string a = ReadText(dir / "A.mtx");
  EXPECT_EQ(a.rfind("%%MatrixMarket matrix array real general\n4 4\n", 0), 0u) << a;
  EXPECT_TRUE(fs::exists(dir / "names.json"));
}

TEST(MatrixMarketIo, EveryDoubleOfManyDecadesRoundTrips) {
  // 4000 random bit patterns (finite, |x| < 1e308) through CHOLMOD's writer
  // and reader: the shortest-%g search in cholmod_write.c must be exact.
  const fs::path dir = Scratch("mtx_many");
  std::mt19937_64 rng(7);
  LinearModel m;
  m.A.resize(40, 40);
  for (Eigen::Index k = 0; k < m.A.size(); ++k) {
    double x;
    do {
      const std::uint64_t bits = rng();
      std::memcpy(&x, &bits, sizeof x);
    } while (!std::isfinite(x) || std::abs(x) >= 1e308);
    m.A.data()[k] = x;
  }
  m.B = m.A.leftCols(2);
  m.C = m.A.topRows(3);
  m.D = m.A.topLeftCorner(3, 2);
  FillDefaultNames(m);
  WriteMatrixMarket(m, dir);
  const LinearModel back = ReadMatrixMarket(dir);
  EXPECT_TRUE(BitwiseEqual(back.A, m.A));
  EXPECT_TRUE(BitwiseEqual(back.D, m.D));
}

TEST(MatrixMarketIo, HugeEntriesRefusedBeforeWriting) {
  const fs::path dir = Scratch("mtx_huge") / "mtx";
  LinearModel m = TrickyModel();  // A(4,4) is the largest double
  EXPECT_EQ(InputErrorOf([&] { WriteMatrixMarket(m, dir); }),
            dir.string() + ": A(4,4) = 1.7976931348623157e+308: Matrix Market (CHOLMOD) stores only |x| < 1e308");
  EXPECT_FALSE(fs::exists(dir));
}

TEST(MatrixMarketIo, OtherToolsFilesWithoutNames) {
  // Coordinate (sparse) and symmetric forms, as scipy.io.mmwrite or MATLAB's
  // mmwrite produce, and no names.json.
  const fs::path dir = Scratch("mtx_other");
  WriteText(dir / "A.mtx",
            "%%MatrixMarket matrix coordinate real symmetric\n% from another tool\n2 2 2\n1 1 -1.5\n2 1 0.25\n");
  WriteText(dir / "B.mtx", "%%MatrixMarket matrix array real general\n2 1\n0\n1\n");
  WriteText(dir / "C.mtx", "%%MatrixMarket matrix coordinate integer general\n1 2 1\n1 2 3\n");
  WriteText(dir / "D.mtx", "%%MatrixMarket matrix coordinate real general\n1 1 0\n");
  const LinearModel m = ReadMatrixMarket(dir);
  EXPECT_EQ(m.A, (Eigen::MatrixXd{{-1.5, 0.25}, {0.25, 0}}));
  EXPECT_EQ(m.C, (Eigen::MatrixXd{{0, 3}}));
  EXPECT_EQ(m.D, Eigen::MatrixXd::Zero(1, 1));
  EXPECT_EQ(m.state_names, (std::vector<std::string>{"x1", "x2"}));
  EXPECT_EQ(m.provenance.source, dir.string());
}

TEST(MatrixMarketIo, BadInputMessages) {
  const fs::path dir = Scratch("mtx_bad");
  WriteMatrixMarket(TrickyModelBelow1e308(), dir);
  fs::remove(dir / "B.mtx");
  EXPECT_EQ(InputErrorOf([&] { ReadMatrixMarket(dir); }), (dir / "B.mtx").string() + ": no such file");
  WriteText(dir / "B.mtx", "%%MatrixMarket matrix array complex general\n1 1\n1 2\n");
  EXPECT_EQ(InputErrorOf([&] { ReadMatrixMarket(dir); }), (dir / "B.mtx").string() + ": complex matrix, must be real");
  WriteText(dir / "B.mtx", "this is not a matrix\n");
  EXPECT_EQ(InputErrorOf([&] { ReadMatrixMarket(dir); }),
            (dir / "B.mtx").string() + ":1: expected the size line 'rows columns entries', got 'this is not a matrix'");
  WriteText(dir / "B.mtx", "");
  const std::string prefix = (dir / "B.mtx").string() + ": not a Matrix Market file (CHOLMOD: ";
  const std::string what = InputErrorOf([&] { ReadMatrixMarket(dir); });
  EXPECT_EQ(what.substr(0, prefix.size()), prefix) << what;
  WriteText(dir / "B.mtx", "%%MatrixMarket matrix array real general\n3 2\n1\n2\n3\n4\n5\n6\n");
  EXPECT_EQ(InputErrorOf([&] { ReadMatrixMarket(dir); }), dir.string() + ": B has 3 rows but A is 4x4");
  EXPECT_EQ(InputErrorOf([&] { ReadMatrixMarket(dir / "nope"); }), (dir / "nope").string() + ": no such folder");
  // names.json of another model: its sizes disagree with the matrices.
  const fs::path other = Scratch("mtx_bad_names");
  WriteMatrixMarket(TrickyModelBelow1e308(), other);
  const fs::path gain = Scratch("mtx_gain");
  WriteMatrixMarket(StaticGain(), gain);
  fs::copy_file(gain / "names.json", other / "names.json", fs::copy_options::overwrite_existing);
  EXPECT_EQ(InputErrorOf([&] { ReadMatrixMarket(other); }),
            (other / "names.json").string() + ": dims say 0 states, 2 inputs, 1 output but the matrices have 4, 2, 3");
}

TEST(MatrixMarketIo, EntryCountsMustMatchTheSizeLine) {
  // CHOLMOD leaked its matrix refusing short files and kept extra lines silently.
  const fs::path dir = Scratch("mtx_counts");
  WriteMatrixMarket(TrickyModelBelow1e308(), dir);
  const std::string b = (dir / "B.mtx").string();
  struct Refused {
    std::string text;     // B.mtx
    std::string message;  // after "B.mtx"
  };
  const std::vector<Refused> refused = {
      {"%%MatrixMarket matrix coordinate real general\n4 2 3\n1 1 1\n",
       ":3: the file ends after 1 entry, the size line (line 2) declares 3"},
      {"%%MatrixMarket matrix array real general\n4 2\n1\n2\n3\n",
       ":5: the file ends after 3 entries, the size line (line 2) declares 8"},
      {"%%MatrixMarket matrix array real general\n% note\n4 1\n1\n2\n3\n4\n5\n",
       ":8: entry 5 is one more than the 4 entries the size line (line 3) declares"},
      {"%%MatrixMarket matrix coordinate real general\n4 2 1\n1 1 1\n2 2 2\n",
       ":4: entry 2 is one more than the 1 entry the size line (line 2) declares"},
      {"%%MatrixMarket matrix array real general\n4 1\n1\nabc\n3\n4\n", ":4: 'abc' is not a number"},
      // Found by fuzzing (tests/fuzz/fuzz_matrix_market): without a banner
      // (here a misspelt one, a comment to CHOLMOD) "rows cols" is CHOLMOD's
      // dense array; the scan took it for a bad coordinate size line and left
      // the file to CHOLMOD, which leaked the matrix it refused at the bad entry.
      {"%%MatrrMixaket matrix array real general\n4 2\n0\n0\n15\n0\n0abc\n0\n0\n0\n", ":7: '0abc' is not a number"},
      {"%%MatrixMarket matrix coordinate real general\n4 2 x\n1 1 1\n",
       ":2: expected the size line 'rows columns entries', got '4 2 x'"},
      {"%%MatrixMarket matrix array real general\n4.0 2\n", ":2: expected the size line 'rows columns', got '4.0 2'"},
      // Found by fuzzing too: words of the banner CHOLMOD refuses only after
      // allocating the matrix (which it then leaked), and a line of NUL bytes,
      // blank to CHOLMOD, before the size line.
      {"%%MatrixMarket matrix coordinate real symmetinfric\n4 2 1\n1 1 1\n",
       ":1: unknown symmetry 'symmetinfric' in the banner (general, symmetric, skew-symmetric or hermitian)"},
      {"%%MatrixMarket matrix\n4 2 1\n1 1 1\n", ":1: the banner has no format (coordinate or array)"},
      {std::string("%%MatrixM#rket matrix coordinate real general\n\0\0\n4 2 1\n1 1 1\n", 61),
       ":2: expected the size line 'rows columns', got '\\x00\\x00'"},
  };
  for (const Refused& r : refused) {
    WriteText(dir / "B.mtx", r.text);
    EXPECT_EQ(InputErrorOf([&] { ReadMatrixMarket(dir); }), b + r.message);
  }
  WriteText(dir / "B.mtx", "% no banner: a dense column-major array\n4 2\n1\n2\n3\n4\n5\n6\n7\n8\n");
  EXPECT_EQ(ReadMatrixMarket(dir).B, (Eigen::MatrixXd{{1, 5}, {2, 6}, {3, 7}, {4, 8}}));
}

TEST(MatrixMarketIo, IndexOutOfRangeNamesTheLine) {
  const fs::path dir = Scratch("mtx_index");
  WriteMatrixMarket(TrickyModelBelow1e308(), dir);
  const std::string b = (dir / "B.mtx").string();
  WriteText(dir / "B.mtx", "%%MatrixMarket matrix coordinate real general\n4 2 2\n1 1 1\n2 3 5\n");
  EXPECT_EQ(InputErrorOf([&] { ReadMatrixMarket(dir); }), b + ":4: column index 3 out of range 1..2 (size on line 2)");
  WriteText(dir / "B.mtx", "%%MatrixMarket matrix coordinate real general\n4 2 1\n0 1 1\n");
  EXPECT_EQ(InputErrorOf([&] { ReadMatrixMarket(dir); }), b + ":3: row index 0 out of range 1..4 (size on line 2)");
}

TEST(MatrixMarketIo, MalformedEntryLinesNameTheLine) {
  // A trailing field used to reach CHOLMOD ("argument missing", no line), and
  // non-finite values were reported only by entry, after reading.
  const fs::path dir = Scratch("mtx_entry");
  WriteMatrixMarket(TrickyModelBelow1e308(), dir);
  const std::string b = (dir / "B.mtx").string();
  WriteText(dir / "B.mtx", "%%MatrixMarket matrix coordinate real general\n4 2 2\n1 1 1\n2 2 5 7\n");
  EXPECT_EQ(InputErrorOf([&] { ReadMatrixMarket(dir); }), b + ":4: expected 'row column value', got '2 2 5 7'");
  WriteText(dir / "B.mtx", "%%MatrixMarket matrix coordinate real general\n4 2 1\n3 1\n");
  EXPECT_EQ(InputErrorOf([&] { ReadMatrixMarket(dir); }), b + ":3: expected 'row column value', got '3 1'");
  WriteText(dir / "B.mtx", "%%MatrixMarket matrix coordinate real general\n4 2 1\n1.5 1 2\n");
  EXPECT_EQ(InputErrorOf([&] { ReadMatrixMarket(dir); }), b + ":3: expected 'row column value', got '1.5 1 2'");
  WriteText(dir / "B.mtx", "%%MatrixMarket matrix coordinate real general\n4 2 1\n3 1 nan\n");
  EXPECT_EQ(InputErrorOf([&] { ReadMatrixMarket(dir); }), b + ":3: 'nan' is not a finite number");
  WriteText(dir / "B.mtx", "%%MatrixMarket matrix array real general\n4 1\n1\n-inf\n3\n4\n");
  EXPECT_EQ(InputErrorOf([&] { ReadMatrixMarket(dir); }), b + ":4: '-inf' is not a finite number");
  WriteText(dir / "B.mtx", "%%MatrixMarket matrix array real general\n4 1\n1\n2\n1e999\n4\n");
  EXPECT_EQ(InputErrorOf([&] { ReadMatrixMarket(dir); }), b + ":5: '1e999' is beyond the range of a double");
  // An underflowing value is a zero, as every reader takes it.
  WriteText(dir / "B.mtx", "%%MatrixMarket matrix array real general\n4 2\n1\n2\n1e-999\n4\n0\n0\n0\n0\n");
  EXPECT_EQ(ReadMatrixMarket(dir).B(2, 0), 0.0);
}

TEST(MatrixMarketIo, HugeHeaderDimensionsRefusedBeforeAllocating) {
  const fs::path dir = Scratch("mtx_huge");
  WriteMatrixMarket(TrickyModelBelow1e308(), dir);
  const std::string a = (dir / "A.mtx").string();
  WriteText(dir / "A.mtx", "%%MatrixMarket matrix array real general\n100000 100000\n1\n");
  EXPECT_EQ(InputErrorOf([&] { ReadMatrixMarket(dir); }),
            a + ":3: the file ends after 1 entry, the size line (line 2) declares 10000000000");
  WriteText(dir / "A.mtx", "%%MatrixMarket matrix coordinate real general\n4 4 1000000000000\n1 1 1\n");
  EXPECT_EQ(InputErrorOf([&] { ReadMatrixMarket(dir); }),
            a + ":3: the file ends after 1 entry, the size line (line 2) declares 1000000000000");
  WriteText(dir / "A.mtx", "%%MatrixMarket matrix coordinate real general\n100000 100000 1\n1 1 1\n");
  EXPECT_EQ(InputErrorOf([&] { ReadMatrixMarket(dir); }),
            a + ":2: the matrix is 100000x100000 (10000000000 entries, sparse), more than lvlin's limit of "
                "100000000 entries per matrix not stored entry by entry");
  WriteText(dir / "A.mtx", "%%MatrixMarket matrix array real general\n0 200000000\n");
  EXPECT_EQ(InputErrorOf([&] { ReadMatrixMarket(dir); }),
            a + ":2: the matrix is 0x200000000, more than lvlin's limit of 1000000 columns per matrix");
}

// ---- CSV -------------------------------------------------------------------

TEST(CsvIo, RoundTripIsBitwiseExact) {
  const fs::path dir = Scratch("csv_round_trip");
  const LinearModel m = TrickyModel();
  WriteCsv(m, dir);
  ExpectSameModel(m, ReadCsvModel(dir));
  const std::string b = ReadText(dir / "B.csv");
  EXPECT_EQ(b.substr(0, b.find('\n')), "state,piston1.cmd,\"wind, gust \"\"1\"\"\"");
  const std::string a = ReadText(dir / "A.csv");
  EXPECT_EQ(a.substr(a.find('\n') + 1, 27), "body.pitch,0.1,0.3333333333") << a;
}

TEST(CsvIo, WithoutNamesFileAndStaticGain) {
  const fs::path dir = Scratch("csv_plain");
  WriteCsv(StaticGain(), dir);
  fs::remove(dir / "names.json");
  const LinearModel g = ReadCsvModel(dir);
  EXPECT_EQ(g.num_states(), 0);
  EXPECT_EQ(g.input_names, (std::vector<std::string>{"u1", "u2"}));
  EXPECT_TRUE(BitwiseEqual(g.D, StaticGain().D));
  // A hand-written file with blanks, '+' and CRLF line ends.
  const fs::path hand = Scratch("csv_hand");
  WriteText(hand / "A.csv", "state,a,b\r\na, 0 ,+1\r\nb,-4,-0.4\r\n");
  WriteText(hand / "B.csv", "state,f\na,0\nb,1\n");
  WriteText(hand / "C.csv", "output,a,b\ny,1,0\n\n");
  WriteText(hand / "D.csv", "output,f\ny,0\n");
  const LinearModel m = ReadCsvModel(hand);
  EXPECT_EQ(m.A, (Eigen::MatrixXd{{0, 1}, {-4, -0.4}}));
  EXPECT_EQ(m.state_names, (std::vector<std::string>{"a", "b"}));
}

TEST(CsvIo, Utf8ByteOrderMarkIsSkipped) {
  // Excel's "CSV UTF-8" starts every file with EF BB BF.
  const fs::path dir = Scratch("csv_bom");
  WriteText(dir / "A.csv", "\xEF\xBB\xBFstate,a,b\r\na,0,1\r\nb,-4,-0.4\r\n");
  WriteText(dir / "B.csv", "\xEF\xBB\xBFstate,f\na,0\nb,1\n");
  WriteText(dir / "C.csv", "\xEF\xBB\xBFoutput,a,b\ny,1,0\n");
  WriteText(dir / "D.csv", "\xEF\xBB\xBFoutput,f\ny,0\n");
  const LinearModel m = ReadCsvModel(dir);
  EXPECT_EQ(m.A, (Eigen::MatrixXd{{0, 1}, {-4, -0.4}}));
  EXPECT_EQ(m.state_names, (std::vector<std::string>{"a", "b"}));
}

TEST(CsvIo, BadInputMessages) {
  const fs::path dir = Scratch("csv_bad");
  WriteCsv(TrickyModel(), dir);
  const std::string b = (dir / "B.csv").string(), a = (dir / "A.csv").string();
  WriteText(dir / "B.csv", "state,piston1.cmd,w\nbody.pitch,1,2\nbody.rate,1,2\nnozzle.pitch,1,2\nmode01.eta,1,2\n");
  EXPECT_EQ(InputErrorOf([&] { ReadCsvModel(dir); }),
            b + ":3: row name 'body.rate' differs from A.csv's 'body.rate.q'");
  WriteText(dir / "B.csv", "state,piston1.cmd,w\nbody.pitch,1,2\nbody.rate.q,1\n");
  EXPECT_EQ(InputErrorOf([&] { ReadCsvModel(dir); }), b + ":3: has 2 fields, expected 3");
  WriteText(dir / "B.csv", "state,piston1.cmd,w\nbody.pitch,1,abc\n");
  EXPECT_EQ(InputErrorOf([&] { ReadCsvModel(dir); }), b + ":2: column 3: 'abc' is not a number");
  WriteText(dir / "B.csv", "x,piston1.cmd\n");
  EXPECT_EQ(InputErrorOf([&] { ReadCsvModel(dir); }), b + ":1: first header field must be 'state', got 'x'");
  WriteText(dir / "B.csv", "state,\"piston1.cmd\n");
  EXPECT_EQ(InputErrorOf([&] { ReadCsvModel(dir); }), b + ":1: unterminated quoted field");
  const fs::path nan_dir = Scratch("csv_nan");
  WriteText(nan_dir / "A.csv", "state,a\na,nan\n");
  WriteText(nan_dir / "B.csv", "state,u\na,1\n");
  WriteText(nan_dir / "C.csv", "output,a\ny,1\n");
  WriteText(nan_dir / "D.csv", "output,u\ny,0\n");
  EXPECT_EQ(InputErrorOf([&] { ReadCsvModel(nan_dir); }), nan_dir.string() + ": A(1,1) is NaN");
  WriteText(nan_dir / "A.csv", "state,a\na,1\n");
  WriteText(nan_dir / "D.csv", "output,v\ny,0\n");
  EXPECT_EQ(InputErrorOf([&] { ReadCsvModel(nan_dir); }),
            (nan_dir / "D.csv").string() + ":1: column name 'v' differs from B.csv's 'u'");
  fs::remove(nan_dir / "C.csv");
  EXPECT_EQ(InputErrorOf([&] { ReadCsvModel(nan_dir); }), (nan_dir / "C.csv").string() + ": no such file");
}

// ---- Export / Import ---------------------------------------------------------

TEST(ModelIo, ExportWritesEveryFormatAndEachImportsBack) {
  const fs::path dir = Scratch("export") / "out";
  const LinearModel m = TrickyModelBelow1e308();
  {
    AtomicOutputDir out(dir);
    ExportLinearModel(m, out.staging());
    out.Commit();
  }
  for (const char* f : {"model.mat", "model.json", "mtx/A.mtx", "mtx/D.mtx", "mtx/names.json", "csv/A.csv",
                        "csv/D.csv", "csv/names.json"})
    EXPECT_TRUE(fs::exists(dir / f)) << f;
  for (const fs::path& p : {dir / "model.mat", dir / "model.json", dir / "mtx", dir / "mtx" / "C.mtx", dir / "csv", dir}) {
    SCOPED_TRACE(p.string());
    ExpectSameModel(m, ImportLinearModel(p));
  }
}

TEST(ModelIo, ModelsWithoutStatesOrInputsRoundTripInEveryForm) {
  LinearModel autonomous;
  autonomous.A = Eigen::MatrixXd{{0, 1}, {-4, -0.4}};
  autonomous.B.resize(2, 0);
  autonomous.C = Eigen::MatrixXd{{1, 0}};
  autonomous.D.resize(1, 0);
  FillDefaultNames(autonomous);
  int k = 0;
  for (const LinearModel& m : {StaticGain(), autonomous}) {
    const fs::path dir = Scratch("export_edge_" + std::to_string(k++));
    ExportLinearModel(m, dir);
    for (const fs::path& p : {dir / "model.mat", dir / "model.json", dir / "mtx", dir / "csv"}) {
      SCOPED_TRACE(p.string());
      ExpectSameModel(m, ImportLinearModel(p), false);
    }
  }
}

TEST(ModelIo, OperatingPointRoundTripsBitForBitInEveryForm) {
  // t_s, x0 (with names and units), u0, y0 and the residual: in model.mat
  // (struct OperatingPoint), model.json and both names.json files.
  LinearModel autonomous;
  autonomous.A = Eigen::MatrixXd{{0, 1}, {-4, -0.4}};
  autonomous.B.resize(2, 0);
  autonomous.C = Eigen::MatrixXd{{1, 0}};
  autonomous.D.resize(1, 0);
  FillDefaultNames(autonomous);
  int k = 0;
  for (const LinearModel& m : {WithOperatingPoint(TrickyModelBelow1e308()), WithOperatingPoint(StaticGain()),
                               WithOperatingPoint(autonomous)}) {
    const fs::path dir = Scratch("export_op_" + std::to_string(k++));
    ExportLinearModel(m, dir);
    for (const fs::path& p : {dir / "model.mat", dir / "model.json", dir / "mtx", dir / "csv", dir}) {
      SCOPED_TRACE(p.string());
      const LinearModel back = ImportLinearModel(p);
      ASSERT_TRUE(back.operating_point.has_value());
      ExpectSameModel(m, back, false);
    }
  }
}

TEST(ModelIo, UnknownFlightTimeAndModelsWithoutOperatingPoint) {
  LinearModel m = WithOperatingPoint(TrickyModelBelow1e308());
  m.operating_point->t_s = std::nan("");
  const fs::path dir = Scratch("export_op_nan");
  ExportLinearModel(m, dir);
  for (const fs::path& p : {dir / "model.mat", dir / "model.json", dir / "mtx", dir / "csv"})
    EXPECT_TRUE(std::isnan(ImportLinearModel(p).operating_point->t_s)) << p;
  // Another tool's model has none, and exports and imports without one.
  const fs::path plain = Scratch("export_op_none");
  ExportLinearModel(TrickyModelBelow1e308(), plain);
  for (const fs::path& p : {plain / "model.mat", plain / "model.json", plain / "mtx", plain / "csv"})
    EXPECT_FALSE(ImportLinearModel(p).operating_point.has_value()) << p;
}

TEST(ModelIo, SubsystemKeepsTheOperatingPointOfItsSignals) {
  const LinearModel m = WithOperatingPoint(TrickyModelBelow1e308());
  const LinearModel sub = SelectSubsystem(m, {"2"}, {"piston1.force", "imu.att.pitch"});
  ASSERT_TRUE(sub.operating_point.has_value());
  EXPECT_EQ(sub.operating_point->u0, (Eigen::VectorXd(1) << m.operating_point->u0(1)).finished());
  EXPECT_EQ(sub.operating_point->y0, (Eigen::VectorXd(2) << m.operating_point->y0(2), m.operating_point->y0(0)).finished());
  EXPECT_TRUE(BitwiseEqual(sub.operating_point->x0, m.operating_point->x0));
}

TEST(ModelIo, OperatingPointOfTheWrongSizeIsRefused) {
  const fs::path dir = Scratch("export_op_bad") / "out";
  LinearModel m = WithOperatingPoint(TrickyModelBelow1e308());
  m.operating_point->u0.resize(1);
  EXPECT_EQ(InputErrorOf([&] { ExportLinearModel(m, dir); }),
            dir.string() + ": operating point u0 has 1 entry for 2 inputs");
  m = WithOperatingPoint(TrickyModelBelow1e308());
  m.operating_point->y0(1) = std::nan("");
  EXPECT_EQ(InputErrorOf([&] { ExportLinearModel(m, dir); }), dir.string() + ": operating point y0(2) is NaN");
  m = WithOperatingPoint(TrickyModelBelow1e308());
  m.operating_point->x0_names.pop_back();
  EXPECT_EQ(InputErrorOf([&] { ExportLinearModel(m, dir); }),
            dir.string() + ": operating point x0 has 5 entries but 4 names and 5 units");
  EXPECT_FALSE(fs::exists(dir));

  // Files: the JSON forms name the key, the .mat form the field.
  ExportLinearModel(WithOperatingPoint(TrickyModelBelow1e308()), dir);
  nlohmann::json j = ReadJsonFile(dir / "model.json");
  j["operating_point"]["u0"] = {1.0};
  WriteText(dir / "bad.json", j.dump());
  EXPECT_EQ(InputErrorOf([&] { ImportLinearModel(dir / "bad.json"); }),
            (dir / "bad.json").string() + ": operating_point.u0: has 1 entry, expected 2");
  j["operating_point"].erase("u0");
  WriteText(dir / "bad.json", j.dump());
  EXPECT_EQ(InputErrorOf([&] { ImportLinearModel(dir / "bad.json"); }),
            (dir / "bad.json").string() + ": no key 'operating_point.u0'");
  j = ReadJsonFile(dir / "mtx" / "names.json");
  j["operating_point"]["residual"][0] = "x";
  WriteText(dir / "mtx" / "names.json", j.dump());
  EXPECT_EQ(InputErrorOf([&] { ImportLinearModel(dir / "mtx"); }),
            (dir / "mtx" / "names.json").string() + ": operating_point.residual[0] is not a number");
}

TEST(ModelIo, ExportRefusesBadModelBeforeWriting) {
  const fs::path dir = Scratch("export_bad") / "out";
  EXPECT_EQ(
      InputErrorOf([&] { ExportLinearModel(TrickyModel(), dir); }),
      (dir / "mtx").string() + ": A(4,4) = 1.7976931348623157e+308: Matrix Market (CHOLMOD) stores only |x| < 1e308");
  LinearModel m = TrickyModelBelow1e308();
  m.C(2, 3) = HUGE_VAL;
  EXPECT_EQ(InputErrorOf([&] { ExportLinearModel(m, dir); }), dir.string() + ": C(3,4) is Inf");
  EXPECT_FALSE(fs::exists(dir));
}

TEST(ModelIo, ImportDispatchErrors) {
  const fs::path dir = Scratch("import_bad");
  EXPECT_EQ(InputErrorOf([&] { ImportLinearModel(dir / "model.mat"); }),
            (dir / "model.mat").string() + ": no such file");
  EXPECT_EQ(InputErrorOf([&] { ImportLinearModel(dir / "x.txt"); }),
            (dir / "x.txt").string() + ": no such file or folder");
  WriteText(dir / "x.txt", "1 2 3");
  EXPECT_EQ(InputErrorOf([&] { ImportLinearModel(dir / "x.txt"); }),
            (dir / "x.txt").string() +
                ": unknown model format (expected a .mat or .json file, or a folder with A.mtx or A.csv)");
  EXPECT_EQ(InputErrorOf([&] { ImportLinearModel(dir); }),
            dir.string() + ": unknown model format (expected a .mat or .json file, or a folder with A.mtx or A.csv)");
  WriteMat(StaticGain(), dir / "UPPER.MAT");
  EXPECT_EQ(ImportLinearModel(dir / "UPPER.MAT").num_inputs(), 2);
}

}  // namespace
}  // namespace lvlin
