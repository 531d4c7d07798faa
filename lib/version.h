#pragma once
// The lvlin version string, set by CMake from project(VERSION).
namespace lvlin {
inline constexpr const char* kVersion = LVLIN_VERSION;
}
