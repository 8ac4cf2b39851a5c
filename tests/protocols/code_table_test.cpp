// The code table of protocols/README.md section 8 must be RIG_CODES of rig_protocol.h, row by
// row: the firmware, the host and the document share one table.
#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <regex>
#include <sstream>
#include <string>

#include "protocols/command_line.h"
#include "protocols/rig_protocol.h"

namespace {
struct Row {
  std::string name, text;
};

std::map<int, Row> codes_in_readme() {
  std::ifstream in(std::string(RIG_SOURCE_DIR) + "/protocols/README.md");
  std::map<int, Row> rows;
  std::string line;
  bool in_section = false;
  const std::regex row(R"(^\|\s*(\d+)\s*\|\s*([A-Z_]+)\s*\|\s*(.*?)\s*\|\s*$)");
  while (std::getline(in, line)) {
    if (line.rfind("## ", 0) == 0) in_section = line.rfind("## 8.", 0) == 0;
    std::smatch m;
    if (in_section && std::regex_match(line, m, row)) rows[std::stoi(m[1])] = {m[2], m[3]};
  }
  return rows;
}
}  // namespace

TEST(CodeTable, ReadmeSection8ListsExactlyTheCodesOfRigProtocolH) {
  std::map<int, Row> header;
#define RIG_ROW_(value, name, text) header[value] = {#name, text};
  RIG_CODES(RIG_ROW_)
#undef RIG_ROW_
  const auto doc = codes_in_readme();
  ASSERT_FALSE(doc.empty()) << "no code table found in section 8 of protocols/README.md";
  EXPECT_EQ(doc.size(), header.size());
  for (const auto& [value, row] : header) {
    ASSERT_TRUE(doc.count(value)) << "code " << value << " (" << row.name << ") missing from README section 8";
    EXPECT_EQ(doc.at(value).name, row.name) << "code " << value;
    EXPECT_EQ(doc.at(value).text, row.text) << "code " << value;
    EXPECT_EQ(protocols::code_name(static_cast<std::uint8_t>(value)), row.name);
  }
  for (const auto& [value, row] : doc) EXPECT_TRUE(header.count(value)) << "README code " << value << " not in RIG_CODES";
}

TEST(CodeTable, ReadmeFrameTypeTableAgreesWithRigFrameTypes) {
  std::ifstream in(std::string(RIG_SOURCE_DIR) + "/protocols/README.md");
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string doc = ss.str();
#define RIG_FT_(value, name, text)                                                                   \
  {                                                                                                  \
    char cell[32];                                                                                   \
    std::snprintf(cell, sizeof cell, "| 0x%02X | %s |", value, #name);                               \
    EXPECT_NE(doc.find(cell), std::string::npos) << cell;                                            \
  }
  RIG_FRAME_TYPES(RIG_FT_)
#undef RIG_FT_
}
