#pragma once
// What every libFuzzer target of tests/fuzz/ shares (README, "Fuzzing and
// sanitizers").
//
// A target hands the fuzzer's bytes to one reader through files in a scratch
// folder of its own process, exactly as a user's file reaches it. An
// InputError is the reader's normal answer to bad bytes; anything else is a
// finding: another exception (std::terminate, reported by libFuzzer as a
// deadly signal with the exception's what()), a crash, a hang (-timeout), an
// allocation beyond -malloc_limit_mb, a leak or a sanitizer report.
//
// Readers of a folder (the CSV and Matrix Market model forms) get one input
// split into files at the byte kFileSeparator (0x1e, ASCII "record
// separator", which no text form uses): the first part is the first file
// of the list, and so on; files without a part are absent.

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>
#include <vector>

#include "lib/errors.h"

namespace lvlin::fuzz {

inline constexpr char kFileSeparator = '\x1e';

/// An empty folder of this process under $TMPDIR (or /tmp), removed at exit.
inline const std::filesystem::path& ScratchFolder() {
  static const std::filesystem::path folder = [] {
    const char* env = std::getenv("TMPDIR");
    std::string pattern = std::string(env && *env ? env : "/tmp") + "/lvlin_fuzz_XXXXXX";
    if (!mkdtemp(pattern.data())) std::abort();
    std::atexit([] {
      std::error_code ignored;
      std::filesystem::remove_all(ScratchFolder(), ignored);
    });
    return std::filesystem::path(pattern);
  }();
  return folder;
}

/// Writes the bytes to `file` (replacing it) and returns `file`.
inline std::filesystem::path WriteBytes(const std::filesystem::path& file, std::string_view bytes) {
  std::ofstream(file, std::ios::binary | std::ios::trunc).write(bytes.data(),
                                                                static_cast<std::streamsize>(bytes.size()));
  return file;
}

inline std::string_view Bytes(const uint8_t* data, size_t size) {
  return {reinterpret_cast<const char*>(data), size};
}

/// Writes the parts of `bytes` (split at kFileSeparator) to `folder`/names[i]
/// and removes the files of `names` that get no part (extra parts are
/// dropped). Returns `folder`.
inline std::filesystem::path WriteFiles(const std::filesystem::path& folder, std::string_view bytes,
                                        const std::vector<std::string>& names) {
  std::filesystem::create_directories(folder);
  size_t i = 0;
  for (; i < names.size(); ++i) {
    const size_t end = bytes.find(kFileSeparator);
    WriteBytes(folder / names[i], bytes.substr(0, end));
    if (end == std::string_view::npos) break;
    bytes.remove_prefix(end + 1);
  }
  for (++i; i < names.size(); ++i) std::filesystem::remove(folder / names[i]);
  return folder;
}

/// Runs `read`; an InputError is a normal outcome, anything else escapes.
template <class Read>
int Expect(Read&& read) {
  try {
    read();
  } catch (const InputError&) {
  }
  return 0;
}

}  // namespace lvlin::fuzz
