#include "app/case_criteria.h"

#include <string>

#include "lib/toml_reader.h"

namespace lvlin {

CsiCriteria ReadCsiCriteria(const TomlTable& t) {
  CsiCriteria c;
  for (std::string_view field : CsiCriteria::FieldNames()) {
    const std::string key(field);
    if (t.Has(key)) c.Set(field, t.Number(key, NumberRule::kPositive));
  }
  return c;
}

}  // namespace lvlin
