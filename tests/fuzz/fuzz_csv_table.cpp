// libFuzzer target: the CSV tables of a case (lib/table.h): ReadCsv, then
// the first column against the second (Table1DFromCsv) and against all the
// others (TableVecFromCsv), and the same bytes as a grid (Table2DFromGridCsv).

#include <string>
#include <vector>

#include "lib/table.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace lvlin;
  const auto file = fuzz::WriteBytes(fuzz::ScratchFolder() / "table.csv", fuzz::Bytes(data, size));
  fuzz::Expect([&] {
    const CsvData csv = ReadCsv(file, "table.csv");
    if (csv.header.size() < 2) return;
    fuzz::Expect([&] { Table1DFromCsv(csv, csv.header[0], csv.header[1]); });
    const std::vector<std::string> y(csv.header.begin() + 1, csv.header.end());
    fuzz::Expect([&] { TableVecFromCsv(csv, csv.header[0], y); });
  });
  return fuzz::Expect([&] { Table2DFromGridCsv(file, "table.csv"); });
}
