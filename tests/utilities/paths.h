#pragma once
// Where the tests find the shipped data and the built command.
//
//   LoadCase(std::string(LVLIN_SOURCE_DIR) + "/cases/liftoff.toml");
//   std::system((std::string(LVLIN_EXE) + " check case.toml").c_str());
//
// Both are `const char*` values compiled into tests/utilities/paths.cpp
// alone, so no other test object depends on where the checkout or the build
// lives (a moved checkout recompiles one file; ccache can share the rest).
// tests/CMakeLists.txt puts this header into every test program's
// precompiled header, so test sources use the two names without including it.
// They are not string literals: write std::string(LVLIN_EXE) + "...", not
// LVLIN_EXE "...".

namespace lvlin::testing {

/// The source tree (cases/, docs/, ...), absolute.
extern const char* const kSourceDir;
/// The built `lvlin` command, absolute.
extern const char* const kLvlinExe;

}  // namespace lvlin::testing

#define LVLIN_SOURCE_DIR (::lvlin::testing::kSourceDir)
#define LVLIN_EXE (::lvlin::testing::kLvlinExe)
