// The table writer (app/table.h): one set of rows as Markdown and as CSV.
#include <gtest/gtest.h>

#include <stdexcept>

#include "app/table.h"

using penumbra::app::Align;
using penumbra::app::Table;

TEST(Table, MarkdownHasHeaderRuleAndRows) {
  Table t({"algo", "ms"});
  t.add({"pcf", "1.50"});
  t.add({"sv-zfail", ""});
  EXPECT_EQ(t.markdown(), "| algo | ms |\n|---|---|\n| pcf | 1.50 |\n| sv-zfail |  |\n");
  EXPECT_EQ(t.size(), 2u);
  EXPECT_EQ(t.columns(), 2u);
}

TEST(Table, MarkdownAlignmentRule) {
  Table t({"a", "b", "c", "d"}, {Align::None, Align::Left, Align::Right, Align::Center});
  EXPECT_EQ(t.markdown(), "| a | b | c | d |\n|---|:---|---:|:---:|\n");
}

TEST(Table, MarkdownEscapesPipesAndLineBreaks) {
  Table t({"what"});
  t.add({"a|b\nc"});
  EXPECT_EQ(t.markdown(), "| what |\n|---|\n| a\\|b c |\n");
}

TEST(Table, CsvQuotesCommasQuotesAndLineBreaks) {
  Table t({"name", "note"});
  t.add({"plain", "a, b"});
  t.add({"say \"hi\"", "two\nlines"});
  t.add({"", "x"});
  EXPECT_EQ(t.csv(), "name,note\nplain,\"a, b\"\n\"say \"\"hi\"\"\",\"two\nlines\"\n,x\n");
}

TEST(Table, CsvAndMarkdownFromTheSameRows) {
  Table t({"k", "v"});
  t.add({"--pcf", "5"});
  EXPECT_EQ(t.csv(), "k,v\n--pcf,5\n");
  EXPECT_EQ(t.markdown(), "| k | v |\n|---|---|\n| --pcf | 5 |\n");
}

TEST(Table, RowOfTheWrongWidthThrows) {
  Table t({"a", "b"});
  EXPECT_THROW(t.add({"1"}), std::invalid_argument);
  EXPECT_THROW(t.add({"1", "2", "3"}), std::invalid_argument);
  EXPECT_NO_THROW(t.add({"1", "2"}));
  EXPECT_EQ(t.size(), 1u);
}

TEST(Table, HeaderAndAlignmentMustAgree) {
  EXPECT_THROW(Table({}), std::invalid_argument);
  EXPECT_THROW(Table({"a", "b"}, {Align::Left}), std::invalid_argument);
}

TEST(Table, NumbersAsAStreamWritesThem) {
  EXPECT_EQ(penumbra::app::stream_number(0.5), "0.5");
  EXPECT_EQ(penumbra::app::stream_number(3.0), "3");
  EXPECT_EQ(penumbra::app::stream_number(1.0 / 3.0), "0.333333");
  EXPECT_EQ(penumbra::app::csv_line({"a", "b,c"}), "a,\"b,c\"");
}
