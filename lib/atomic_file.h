#pragma once
// Whole files: WriteFileAtomically, a file that appears complete or not at
// all (written beside its final name, then renamed), so a campaign
// interrupted at any moment leaves only whole files behind; ReadFileBytes,
// the bytes of a file.

#include <filesystem>
#include <string>
#include <string_view>

namespace lvlin {

/// Writes `bytes` to `path` through a temporary file in the same folder and
/// a rename. Throws std::runtime_error when the folder cannot be written.
void WriteFileAtomically(const std::filesystem::path& path, std::string_view bytes);

/// The bytes of `path` ("" when it cannot be read: callers check existence).
std::string ReadFileBytes(const std::filesystem::path& path);

}  // namespace lvlin
