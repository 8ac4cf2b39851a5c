#include "rig/io/csv_table.h"

#include <gtest/gtest.h>

using namespace rig::io;

TEST(CsvTable, AutoDetectsAHeaderTrimsCellsAndSkipsBlankAndCommentLines) {
  const auto t = parse_csv("\xEF\xBB\xBF# log v1\n time , ax \r\n\n 0.0 , 1.5\r\n  \n0.002,+2e-1\n",
                           "log.csv");
  ASSERT_TRUE(t.ok());
  ASSERT_TRUE(t.value().has_header());
  EXPECT_EQ(t.value().header_line(), 2u);
  EXPECT_EQ(t.value().header()[1], "ax");
  ASSERT_EQ(t.value().rows().size(), 2u);
  EXPECT_EQ(t.value().rows()[0].line, 4u);
  EXPECT_EQ(t.value().rows()[1].line, 6u);
  const auto ax = t.value().numeric_column(t.value().find_column("AX").value());
  ASSERT_TRUE(ax.ok());
  EXPECT_DOUBLE_EQ(ax.value()[1], 0.2);
}

TEST(CsvTable, NumericFirstLineIsData) {
  const auto t = parse_csv("1 2\n3   4\n", "x", {' ', HeaderMode::kAuto});
  ASSERT_TRUE(t.ok());
  EXPECT_FALSE(t.value().has_header());
  EXPECT_EQ(t.value().rows().size(), 2u);
  EXPECT_EQ(t.value().find_column("2").value(), 1u);
  EXPECT_FALSE(t.value().find_column("ax").ok());
  EXPECT_FALSE(t.value().find_column("0").ok());
  EXPECT_FALSE(t.value().find_column("3").ok());
}

TEST(CsvTable, ErrorsNameTheLineAndColumn) {
  const auto t = parse_csv("t,a\n0,1\n\n1,oops\n2\n3,nan\n", "f.csv");
  ASSERT_TRUE(t.ok());
  const auto a = t.value().numeric_column(1);
  ASSERT_FALSE(a.ok());
  EXPECT_EQ(a.error().line, 4u);
  EXPECT_EQ(a.error().column, 2u);
  EXPECT_EQ(a.error().to_string(), "f.csv: line 4, column 2: 'oops' in 'a' is not a number");
  const auto t2 = parse_csv("0,1\n2\n", "g.csv");
  const auto short_row = t2.value().numeric_column(1);
  ASSERT_FALSE(short_row.ok());
  EXPECT_EQ(short_row.error().line, 2u);
  const auto t3 = parse_csv("0,nan\n", "h.csv");
  EXPECT_FALSE(t3.value().numeric_column(1).ok());
  EXPECT_TRUE(t3.value().numeric_column(1, NonFinite::kAccept).ok());
}

TEST(CsvTable, MissingFileIsASystemFailure) {
  const auto t = read_csv("/nonexistent/dir/x.csv");
  ASSERT_FALSE(t.ok());
  EXPECT_EQ(t.error().kind, ErrorKind::kSystemFailure);
  EXPECT_NE(t.error().to_string().find("/nonexistent/dir/x.csv"), std::string::npos);
}
