// The code table of protocols/README.md section 8 must be RIG_CODES of rig_protocol.h, row by
// row, and the verb tables of sections 6 and 7 the verbs of RIG_TABLE_VERBS and RIG_IMU_VERBS:
// the firmware, the host and the document share one table.
#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <regex>
#include <set>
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

/// The verbs named in the first cell of the table rows of README section `section` ("6.").
std::set<std::string> verbs_in_readme(const std::string& section) {
  std::ifstream in(std::string(RIG_SOURCE_DIR) + "/protocols/README.md");
  std::set<std::string> verbs;
  std::string line;
  bool in_section = false;
  const std::regex first_cell(R"(^\|([^|]*)\|)");
  const std::regex verb("`([A-Z][A-Z0-9]*)`");
  while (std::getline(in, line)) {
    if (line.rfind("## ", 0) == 0) in_section = line.rfind("## " + section, 0) == 0;
    std::smatch m;
    if (!in_section || !std::regex_search(line, m, first_cell)) continue;
    const std::string cell = m[1];
    for (auto it = std::sregex_iterator(cell.begin(), cell.end(), verb);
         it != std::sregex_iterator(); ++it)
      verbs.insert((*it)[1]);
  }
  return verbs;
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
    ASSERT_TRUE(doc.count(value)) << "code " << value << " (" << row.name
                                  << ") missing from README section 8";
    EXPECT_EQ(doc.at(value).name, row.name) << "code " << value;
    EXPECT_EQ(doc.at(value).text, row.text) << "code " << value;
    EXPECT_EQ(protocols::code_name(static_cast<std::uint8_t>(value)), row.name);
  }
  for (const auto& [value, row] : doc)
    EXPECT_TRUE(header.count(value)) << "README code " << value << " not in RIG_CODES";
}

TEST(CodeTable, ReadmeFrameTypeTableAgreesWithRigFrameTypes) {
  std::ifstream in(std::string(RIG_SOURCE_DIR) + "/protocols/README.md");
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string doc = ss.str();
#define RIG_FT_(value, name, text)                                     \
  {                                                                    \
    char cell[32];                                                     \
    std::snprintf(cell, sizeof cell, "| 0x%02X | %s |", value, #name); \
    EXPECT_NE(doc.find(cell), std::string::npos) << cell;              \
  }
  RIG_FRAME_TYPES(RIG_FT_)
#undef RIG_FT_
}

TEST(CodeTable, ReadmeVerbTablesListExactlyTheVerbsOfEachFirmware) {
#define RIG_VERB_ROW_(name) std::string(RIG_VERB_##name),
  const std::set<std::string> table{RIG_TABLE_VERBS(RIG_VERB_ROW_)};
  const std::set<std::string> imu{RIG_IMU_VERBS(RIG_VERB_ROW_)};
#undef RIG_VERB_ROW_
  EXPECT_EQ(verbs_in_readme("6."), table) << "section 6 (table controller) against RIG_TABLE_VERBS";
  EXPECT_EQ(verbs_in_readme("7."), imu) << "section 7 (IMU streamer) against RIG_IMU_VERBS";
#define RIG_VERB_NAME_(name) EXPECT_STREQ(RIG_VERB_##name, #name);
  RIG_TABLE_VERBS(RIG_VERB_NAME_)
  RIG_IMU_VERBS(RIG_VERB_NAME_)
#undef RIG_VERB_NAME_
}
