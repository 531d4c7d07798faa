#pragma once
// The one CSV tokenizer of lvlin. Every CSV file lvlin reads is split into
// records here, and its reader gives the records their meaning:
//   lib/table.h       ReadCsv: numeric columns under a header (mass, thrust,
//                     atmosphere, wind, slice and grid tables)
//   lib/modal_data.h  ReadModalCsv: one row per field, one column per mode
//   lib/csv_io.h      ReadCsvModel: the A, B, C, D matrices of a linear model
//
// Records follow RFC 4180: fields separated by commas; a field in double
// quotes may hold commas, line breaks and quotes (written twice, "");
// LF and CR LF both end a record; a leading UTF-8 byte-order mark (Excel's
// "CSV UTF-8") is skipped, and so are empty lines. A record remembers the
// 1-based line it starts on, for messages. Two choices are the reader's:
//   comments  a line whose first non-blank character is '#' is skipped
//             (case data: tables and modal data);
//   trim      blanks around a field's unquoted text are dropped, and a line
//             of blanks is an empty line (case data, written by hand).
// A linear model's CSV keeps both off: its names are exact, a name may
// start with '#' or with a space (lib/csv_io.cpp quotes such names).
//
// Throws InputError "file:line: unterminated quoted field" at the line where
// the open quote's record starts.

#include <istream>
#include <string>
#include <vector>

namespace lvlin {

struct CsvRecord {
  int line = 0;                     ///< 1-based line the record starts on
  std::vector<std::string> fields;  ///< at least one (an empty line is no record)
};

struct CsvSyntax {
  bool comments = false;  ///< skip lines whose first non-blank character is '#'
  bool trim = false;      ///< drop blanks around each field's unquoted text
};

/// The records of a CSV file's text; `file` names it in messages.
std::vector<CsvRecord> SplitCsvRecords(std::string text, const std::string& file, const CsvSyntax& syntax);
/// The same for the whole of an open stream (the readers' files, opened
/// binary so that CR LF reaches the tokenizer; each reader words its own
/// "cannot open").
std::vector<CsvRecord> SplitCsvRecords(std::istream& in, const std::string& file, const CsvSyntax& syntax);

}  // namespace lvlin
