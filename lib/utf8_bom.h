#pragma once
// The UTF-8 byte-order mark (EF BB BF) that spreadsheet programs (Excel's
// "CSV UTF-8") put at the start of a text file. The CSV readers strip it
// from the first line, so it never becomes part of the first header name.

#include <string>

namespace lvlin {

/// Removes a leading UTF-8 byte-order mark from `text`; true if there was one.
inline bool StripUtf8Bom(std::string& text) {
  if (text.rfind("\xEF\xBB\xBF", 0) != 0) return false;
  text.erase(0, 3);
  return true;
}

}  // namespace lvlin
