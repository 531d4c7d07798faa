#include "lib/csv_reader.h"

#include <iterator>
#include <utility>

#include "lib/errors.h"
#include "lib/utf8_bom.h"

namespace lvlin {
namespace {

bool Blank(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; }

}  // namespace

std::vector<CsvRecord> SplitCsvRecords(std::string text, const std::string& file, const CsvSyntax& syntax) {
  StripUtf8Bom(text);
  std::vector<CsvRecord> records;
  CsvRecord record{1, {}};
  std::string field;
  std::size_t keep = 0;         // field.size() up to its last character that trimming keeps
  bool quoted = false;          // inside a quoted stretch
  bool field_text = false;      // the field has begun (trim: a non-blank or a quote)
  bool record_started = false;  // the record has a field or has begun one
  int line = 1;
  auto end_field = [&] {
    if (syntax.trim) field.resize(keep);
    record.fields.push_back(std::move(field));
    field.clear();
    keep = 0;
    field_text = false;
  };
  auto end_record = [&] {
    if (record_started) {
      end_field();
      records.push_back(std::move(record));
    }
    record = CsvRecord{line, {}};
    field.clear();
    keep = 0;
    field_text = record_started = false;
  };
  for (std::size_t k = 0; k < text.size(); ++k) {
    const char c = text[k];
    if (quoted) {
      if (c == '"' && k + 1 < text.size() && text[k + 1] == '"') {
        field += '"';
        ++k;
      } else if (c == '"') {
        quoted = false;
      } else {
        if (c == '\n') ++line;
        field += c;
      }
      keep = field.size();
      continue;
    }
    if (syntax.comments && !record_started) {
      std::size_t j = k;
      while (j < text.size() && Blank(text[j])) ++j;
      if (j < text.size() && text[j] == '#') {
        while (k + 1 < text.size() && text[k + 1] != '\n') ++k;  // the '\n' ends the (empty) record
        continue;
      }
    }
    if (c == '"') {
      quoted = field_text = record_started = true;
    } else if (c == ',') {
      end_field();
      record_started = true;
    } else if (c == '\n') {
      ++line;
      end_record();
    } else if (c == '\r') {
      // CR LF: the LF ends the record.
    } else if (syntax.trim && Blank(c)) {
      if (field_text) field += c;  // kept only if text follows
    } else {
      field += c;
      keep = field.size();
      field_text = record_started = true;
    }
  }
  if (quoted) throw InputError(InputLocation{file, record.line, {}}, "unterminated quoted field");
  end_record();
  return records;
}

std::vector<CsvRecord> SplitCsvRecords(std::istream& in, const std::string& file, const CsvSyntax& syntax) {
  return SplitCsvRecords(std::string(std::istreambuf_iterator<char>(in), {}), file, syntax);
}

}  // namespace lvlin
