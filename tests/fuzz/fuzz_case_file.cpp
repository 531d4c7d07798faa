// libFuzzer target: the case file readers on TOML text: the [analysis]
// request (app/analysis_request.h ReadAnalysisRequest), then the vehicle's
// sections (models/case_loader.h ReadCaseDocument), as app/case_file.cpp
// reads them, without building the plant. The case sits in a folder holding copies of the shipped
// cases' CSV files, so `csv = "liftoff_mass.csv"` and the modal conditions
// of the seeds resolve and their readers run too.

#include <filesystem>
#include <optional>
#include <vector>

#include "app/analysis_request.h"
#include "lib/toml_reader.h"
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
  return lvlin::fuzz::Expect([&] {
    lvlin::TomlDocument doc = lvlin::TomlDocument::Load(file, "case.toml");
    std::vector<lvlin::SignalNameUse> names;
    if (const std::optional<lvlin::TomlTable> a = doc.root().OptionalTable("analysis"))
      lvlin::ReadAnalysisRequest(*a, 0.0, names);
    for (const char* section : {"criteria", "sweep", "montecarlo"}) doc.root().SkipSection(section);
    lvlin::ReadCaseDocument(doc, "case");
  });
}
