#include "rig/io/csv_table.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

using namespace rig::io;

TEST(CsvTable, AutoDetectsAHeaderTrimsCellsAndSkipsBlankAndCommentLines) {
  const auto t = parse_csv("\xEF\xBB\xBF# log v1\n time , ax \r\n\n 0.0 , 1.5\r\n  \n0.002,+2e-1\n",
                           "log.csv");
  ASSERT_TRUE(t.ok());
  ASSERT_TRUE(t.value().has_header());
  EXPECT_EQ(t.value().header_line(), 2u);
  EXPECT_EQ(t.value().header()[1], "ax");
  ASSERT_EQ(t.value().row_count(), 2u);
  EXPECT_EQ(t.value().line(0), 4u);
  EXPECT_EQ(t.value().line(1), 6u);
  EXPECT_EQ(t.value().cell(1, 1), "+2e-1");
  EXPECT_EQ(t.value().cell(1, 2), "");
  const auto ax = t.value().numeric_column(t.value().find_column("AX").value());
  ASSERT_TRUE(ax.ok());
  EXPECT_DOUBLE_EQ(ax.value()[1], 0.2);
}

TEST(CsvTable, NumericFirstLineIsData) {
  const auto t = parse_csv("1 2\n3   4\n", "x", {' ', HeaderMode::kAuto});
  ASSERT_TRUE(t.ok());
  EXPECT_FALSE(t.value().has_header());
  EXPECT_EQ(t.value().row_count(), 2u);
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

TEST(CsvReader, StreamsAFileRowByRowWithTheLinesOfTheFile) {
  const auto file = std::filesystem::temp_directory_path() / "rig_csv_reader_test.csv";
  {
    std::ofstream out(file, std::ios::binary);
    out << "\xEF\xBB\xBFpreamble, not a table\r\n# comment\r\nt;ax;ay\r\n\r\n0;1;2\r\n0.5;+3; 4 "
           "\r\n1;5\r\n";
  }
  CsvOptions opt;
  opt.delimiter = ';';
  opt.skip_lines = 1;
  auto reader = CsvReader::open(file, opt);
  ASSERT_TRUE(reader.ok()) << reader.error().to_string();
  CsvReader& r = reader.value();
  ASSERT_EQ(r.header(), (std::vector<std::string>{"t", "ax", "ay"}));
  EXPECT_EQ(r.header_line(), 3u);
  EXPECT_EQ(r.find_column("AY").value(), 2u);
  EXPECT_EQ(r.find_column("3").value(), 2u);
  EXPECT_FALSE(r.find_column("4").ok());
  CsvRowView row;
  std::vector<std::size_t> lines;
  std::vector<std::vector<std::string>> cells;
  while (r.next(row)) {
    lines.push_back(row.line);
    cells.emplace_back(row.cells.begin(), row.cells.end());
  }
  EXPECT_FALSE(r.error().has_value());
  EXPECT_EQ(lines, (std::vector<std::size_t>{5, 6, 7}));
  ASSERT_EQ(cells.size(), 3u);
  EXPECT_EQ(cells[1], (std::vector<std::string>{"0.5", "+3", "4"}));
  EXPECT_EQ(cells[2], (std::vector<std::string>{"1", "5"}));
  // The whole-table reader sees the same rows, and its errors name the file's lines.
  const auto table = read_csv(file, opt);
  ASSERT_TRUE(table.ok());
  ASSERT_EQ(table.value().row_count(), 3u);
  EXPECT_EQ(table.value().line(2), 7u);
  EXPECT_EQ(table.value().width(2), 2u);
  const auto ay = table.value().numeric_column(2);
  ASSERT_FALSE(ay.ok());
  EXPECT_EQ(ay.error().line, 7u);
  EXPECT_EQ(ay.error().column, 3u);
  std::filesystem::remove(file);
}

TEST(CsvReader, ATableOfOnlyAHeaderOrNothingHasNoRows) {
  for (const char* text : {"", "\n\n# only comments\n", "a,b\n"}) {
    auto r = CsvReader::over_text(text, "x");
    CsvRowView row;
    EXPECT_FALSE(r.next(row)) << text;
    EXPECT_FALSE(r.next(row)) << text;
    EXPECT_EQ(parse_csv(text, "x").value().row_count(), 0u) << text;
  }
}
