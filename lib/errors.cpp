#include "lib/errors.h"

namespace lvlin {

std::string FormatInputLocation(const InputLocation& where, const std::string& message) {
  std::string out;
  if (!where.file.empty()) {
    out += where.file;
    if (where.line) out += ":" + std::to_string(*where.line);
    out += ": ";
  }
  if (!where.key.empty()) out += where.key + ": ";
  out += message;
  return out;
}

void ThrowFileError(const std::string& file, const std::string& message) {
  throw InputError(InputLocation{file, std::nullopt, {}}, message);
}

InputError::InputError(const std::string& message)
    : std::runtime_error(message), problem_(message) {}

InputError::InputError(const InputLocation& where, const std::string& message)
    : std::runtime_error(FormatInputLocation(where, message)), where_(where), problem_(message) {}

PoleError::PoleError(std::complex<double> s, const std::string& message)
    : std::runtime_error(message), s_(s) {}

}  // namespace lvlin
