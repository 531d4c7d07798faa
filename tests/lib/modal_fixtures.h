#pragma once
// Test fixtures for modal data: temporary files and a writer of Nastran punch
// cards in the fixed-field format documented in lib/nastran_punch.h.

#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "tests/utilities/scratch.h"

namespace lvlin::testing {

/// A fresh directory for one test's files, under LVLIN_TEST_TMP (or /tmp).
inline std::filesystem::path FreshTestDir(const std::string& name) { return ScratchDir(name); }

/// Writes 80-column punch cards with sequence numbers in columns 73-80.
class PunchWriter {
 public:
  /// A '$' header card, e.g. "$EIGENVECTOR".
  void Header(const std::string& text) { Card(text); }
  /// The header block Nastran writes before every eigenvector.
  void EigenvectorHeader(const std::string& eigenvalue_text, int mode) {
    Header("$TITLE   = LVLIN TEST BEAM");
    Header("$SUBTITLE=");
    Header("$LABEL   = FIXTURE");
    Header("$EIGENVECTOR");
    Header("$REAL OUTPUT");
    Header("$SUBCASE ID =           1");
    char buf[80];
    std::snprintf(buf, sizeof buf, "$EIGENVALUE = %14s  MODE = %5d", eigenvalue_text.c_str(), mode);
    Header(buf);
  }
  /// A grid card and its -CONT- card; values as the text punched (18 columns each).
  void Grid(int grid, const std::array<std::string, 6>& v) {
    char buf[128];
    std::snprintf(buf, sizeof buf, "%10d%8s%18s%18s%18s", grid, "G", v[0].c_str(), v[1].c_str(), v[2].c_str());
    Card(buf);
    std::snprintf(buf, sizeof buf, "%-18s%18s%18s%18s", "-CONT-", v[3].c_str(), v[4].c_str(), v[5].c_str());
    Card(buf);
  }
  /// A card given verbatim (columns 1-72), for malformed input.
  void Card(const std::string& text) {
    char seq[16];
    std::snprintf(seq, sizeof seq, "%8d", ++seq_);
    std::string card = text;
    card.resize(72, ' ');
    text_ += card + seq + "\n";
  }
  const std::string& text() const { return text_; }
  int lines() const { return seq_; }

 private:
  std::string text_;
  int seq_ = 0;
};

/// A number as Nastran punches it: "%.6E" (e.g. "1.216012E-03").
inline std::string PunchNumber(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6E", v);
  return buf;
}

}  // namespace lvlin::testing
