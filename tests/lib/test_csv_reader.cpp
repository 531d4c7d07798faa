// The CSV tokenizer every reader shares (lib/csv_reader.h): RFC 4180 quoting,
// line endings, the byte-order mark, the line each record starts on, and the
// two choices of case data (comments, trimming) against a linear model's
// exact names.

#include "lib/csv_reader.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "tests/utilities/input_error.h"

namespace lvlin {
namespace {

using testing::InputErrorOf;
using Fields = std::vector<std::string>;

constexpr CsvSyntax kCaseData{.comments = true, .trim = true};

TEST(CsvReader, QuotedFieldsHoldCommasQuotesAndLineBreaks) {
  const std::vector<CsvRecord> r =
      SplitCsvRecords("name,value\n\"wind, gust \"\"1\"\"\",2\n\"two\nlines\",3\nlast,4", "m.csv", {});
  ASSERT_EQ(r.size(), 4u);
  EXPECT_EQ(r[0].fields, (Fields{"name", "value"}));
  EXPECT_EQ(r[1].fields, (Fields{"wind, gust \"1\"", "2"}));
  EXPECT_EQ(r[2].fields, (Fields{"two\nlines", "3"}));
  EXPECT_EQ(r[3].fields, (Fields{"last", "4"}));  // no final line break
  EXPECT_EQ(r[0].line, 1);
  EXPECT_EQ(r[1].line, 2);
  EXPECT_EQ(r[2].line, 3);
  EXPECT_EQ(r[3].line, 5);  // the quoted line break counts
}

TEST(CsvReader, CrLfByteOrderMarkAndEmptyLinesAndFields) {
  const std::vector<CsvRecord> r = SplitCsvRecords("\xEF\xBB\xBFx,y\r\n\r\n1,\r\n,2\r\n", "t.csv", {});
  ASSERT_EQ(r.size(), 3u);
  EXPECT_EQ(r[0].fields, (Fields{"x", "y"}));
  EXPECT_EQ(r[1].fields, (Fields{"1", ""}));
  EXPECT_EQ(r[2].fields, (Fields{"", "2"}));
  EXPECT_EQ(r[1].line, 3);
  EXPECT_EQ(r[2].line, 4);
}

TEST(CsvReader, CaseDataSkipCommentsAndTrimBlanksButKeepQuotedOnes) {
  const std::string text =
      "# mass table\n"
      "  time_s , mass_kg\t\n"
      "   \n"
      "  # a comment after blanks\n"
      " 0 , 1.5e5 \n"
      "\" 10 s \" ,  \"a, b\"  \n"
      "x y , z\n";
  const std::vector<CsvRecord> r = SplitCsvRecords(text, "mass.csv", kCaseData);
  ASSERT_EQ(r.size(), 4u);
  EXPECT_EQ(r[0].fields, (Fields{"time_s", "mass_kg"}));
  EXPECT_EQ(r[0].line, 2);
  EXPECT_EQ(r[1].fields, (Fields{"0", "1.5e5"}));
  EXPECT_EQ(r[1].line, 5);
  EXPECT_EQ(r[2].fields, (Fields{" 10 s ", "a, b"}));
  EXPECT_EQ(r[3].fields, (Fields{"x y", "z"}));  // inner blanks stay
  // A linear model's names are exact: no comment, no trimming.
  const std::vector<CsvRecord> exact = SplitCsvRecords("#x, y \n", "A.csv", {});
  ASSERT_EQ(exact.size(), 1u);
  EXPECT_EQ(exact[0].fields, (Fields{"#x", " y "}));
}

TEST(CsvReader, AnUnterminatedQuoteNamesTheLineItOpensOn) {
  EXPECT_EQ(InputErrorOf([] { SplitCsvRecords("a,b\n1,\"open\n2,3\n", "m.csv", {}); }),
            "m.csv:2: unterminated quoted field");
  EXPECT_EQ(InputErrorOf([] { SplitCsvRecords("# \"not a quote\n\"x", "c.csv", kCaseData); }),
            "c.csv:2: unterminated quoted field");
}

}  // namespace
}  // namespace lvlin
