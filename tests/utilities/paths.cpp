// The configured paths of tests/utilities/paths.h: tests/CMakeLists.txt
// defines LVLIN_CONFIGURED_SOURCE_DIR and LVLIN_CONFIGURED_EXE on this file only.
#include "tests/utilities/paths.h"

namespace lvlin::testing {

constinit const char* const kSourceDir = LVLIN_CONFIGURED_SOURCE_DIR;
constinit const char* const kLvlinExe = LVLIN_CONFIGURED_EXE;

}  // namespace lvlin::testing
