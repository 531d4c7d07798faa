// libFuzzer target: the case file reader of the vehicle (models/case_loader.h ReadCaseFile)
// on TOML text. The case sits in a folder holding copies of the shipped
// cases' CSV files, so `csv = "liftoff_mass.csv"` and the modal conditions
// of the seeds resolve and their readers run too.

#include <filesystem>

#include "models/case_loader.h"
#include "tests/fuzz/fuzz_support.h"

namespace {

const std::filesystem::path& CaseFolder() {
  static const std::filesystem::path folder = [] {
    const std::filesystem::path f = lvlin::fuzz::ScratchFolder() / "case";
    std::filesystem::create_directories(f);
    for (const auto& entry : std::filesystem::directory_iterator(LVLIN_FUZZ_CASES_DIR))
      if (entry.path().extension() == ".csv") std::filesystem::copy_file(entry.path(), f / entry.path().filename());
    return f;
  }();
  return folder;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto file = lvlin::fuzz::WriteBytes(CaseFolder() / "case.toml", lvlin::fuzz::Bytes(data, size));
  return lvlin::fuzz::Expect([&] { lvlin::ReadCaseFile(file, "case.toml"); });
}
