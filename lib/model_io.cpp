#include "lib/model_io.h"

#include <algorithm>
#include <cctype>
#include <string>

#include "lib/errors.h"
#include "lib/linear_model_ops.h"

namespace lvlin {
namespace fs = std::filesystem;

void ExportLinearModel(const LinearModel& model, const fs::path& dir) {
  ValidateLinearModel(model, dir.string());
  // Refuse what one format cannot hold before writing any (matrix_market_io.h).
  CheckMatrixMarketRange(model, (dir / "mtx").string());
  fs::create_directories(dir);
  WriteMat(model, dir / "model.mat");
  WriteJson(model, dir / "model.json");
  WriteMatrixMarket(model, dir / "mtx");
  WriteCsv(model, dir / "csv");
}

LinearModel ImportLinearModel(const fs::path& path) {
  std::error_code ec;
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  if (fs::is_directory(path, ec)) {
    if (fs::exists(path / "A.mtx", ec)) return ReadMatrixMarket(path);
    if (fs::exists(path / "A.csv", ec)) return ReadCsvModel(path);
    if (fs::exists(path / "model.json", ec)) return ReadJson(path / "model.json");
    if (fs::exists(path / "model.mat", ec)) return ReadMat(path / "model.mat");
  } else if (ext == ".mat") {
    return ReadMat(path);
  } else if (ext == ".json") {
    return ReadJson(path);
  } else if (ext == ".mtx") {
    return ReadMatrixMarket(path.has_parent_path() ? path.parent_path() : fs::path("."));
  } else if (!fs::exists(path, ec)) {
    throw InputError(InputLocation{path.string(), std::nullopt, {}}, "no such file or folder");
  }
  throw InputError(InputLocation{path.string(), std::nullopt, {}},
                   "unknown model format (expected a .mat or .json file, or a folder with A.mtx or A.csv)");
}

}  // namespace lvlin
