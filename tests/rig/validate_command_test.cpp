// End-to-end: `rig validate` on the example scenarios and on a bad file.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "support/rig_command.h"

namespace fs = std::filesystem;

namespace {

using rig_test::CommandRun;

CommandRun run_rig(const std::string& args) { return rig_test::run_rig(args, true); }

std::string quoted(const fs::path& p) {
  std::string s = p.string();
  s.insert(s.begin(), '\'');
  s.push_back('\'');
  return s;
}

class ValidateCommand : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("rig_validate_" + std::to_string(getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  /// Copies the examples to DIR/repo/scenarios/examples and puts the shared data folder at
  /// DIR/shared/data, the layout of a checkout beside its data, whatever this checkout's is.
  fs::path stage_examples() {
    const fs::path examples = dir_ / "repo" / "scenarios" / "examples";
    fs::create_directories(examples);
    for (const auto& e :
         fs::directory_iterator(fs::path(RIG_SOURCE_DIR) / "scenarios" / "examples")) {
      if (e.path().extension() == ".yaml") fs::copy_file(e.path(), examples / e.path().filename());
    }
    fs::create_directories(dir_ / "shared");
    fs::create_directory_symlink(fs::absolute(RIG_SHARED_DATA_DIR), dir_ / "shared" / "data");
    return examples;
  }
  fs::path write(const std::string& name, const std::string& text) {
    const fs::path p = dir_ / name;
    std::ofstream(p) << text;
    return p;
  }
  fs::path dir_;
};

const char* kBad = R"(tables:
  linear: {}
steps:
  - rest: {duration_s: 3}
  - move: {distance_m: 0.2, sped_mps: 0.1}
  - move: {distance_m: 0.2}
)";

}  // namespace

TEST_F(ValidateCommand, AcceptsEveryExample) {
  // GIVEN the examples laid out beside the shared data (the El Centro record is referenced, not
  // copied)
  const fs::path examples = stage_examples();
  ASSERT_TRUE(fs::exists(dir_ / "shared/data/elcentro_1940/elCentro_qstring_orig.AT2"));
  std::string args = "validate";
  std::size_t n = 0;
  for (const auto& e : fs::directory_iterator(examples)) {
    args += std::string(" ") + quoted(e.path());
    ++n;
  }
  // WHEN they are validated
  const CommandRun r = run_rig(args);
  // THEN each is OK and the exit code is 0
  EXPECT_EQ(r.exit_code, 0) << r.output;
  std::size_t oks = 0;
  for (std::size_t pos = r.output.find(": OK ("); pos != std::string::npos;
       pos = r.output.find(": OK (", pos + 1))
    ++oks;
  EXPECT_EQ(oks, n) << r.output;
  EXPECT_EQ(r.output.find("error"), std::string::npos) << r.output;
  // El Centro: 2 s + the whole 1560 x 0.02 s record + 2 s.
  EXPECT_NE(r.output.find("shaker_elcentro.yaml: OK (3 steps, 35.2 s)"), std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("linear_x_plus.yaml: OK (3 steps, "), std::string::npos) << r.output;
}

TEST_F(ValidateCommand, ReportsEachProblemAsFileLineColumn) {
  const fs::path bad = write("bad.yaml", kBad);
  const CommandRun r = run_rig(std::string("validate ") + quoted(bad));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  const std::string f = bad.string();
  // The default mount is the linear table; the second move would end at 0.4 m on a +-0.3 m rail.
  // Line 6 is "  - move: {distance_m: 0.2}": the distance starts in column 24.
  EXPECT_NE(r.output.find(
                f + ":5:29: error: unknown key 'sped_mps' in move step; did you mean 'speed_mps'?"),
            std::string::npos)
      << r.output;
  EXPECT_NE(
      r.output.find(f + ":6:24: error: step 3 moves the linear table's x axis from 0.2 m to 0.4 m"),
      std::string::npos)
      << r.output;
}

TEST_F(ValidateCommand, OneBadFileAmongGoodOnesFailsTheRun) {
  const fs::path examples = stage_examples();
  const fs::path bad = write("bad.yaml", kBad);
  const CommandRun r = run_rig(std::string("validate ") + quoted(examples / "linear_x_plus.yaml") +
                               std::string(" ") + quoted(bad));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("linear_x_plus.yaml: OK"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("bad.yaml:5:29: error:"), std::string::npos) << r.output;
}

TEST_F(ValidateCommand, JsonListsDiagnosticsWithTheirPlace) {
  const fs::path bad = write("bad.yaml", kBad);
  const fs::path good =
      write("good.yaml",
            "tables: {rotary: {}}\nmount: {on: rotary}\nsteps:\n  - rest: {duration_s: 2}\n");
  const CommandRun r =
      run_rig(std::string("validate --json ") + quoted(good) + std::string(" ") + quoted(bad));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  const auto j = nlohmann::json::parse(r.output);
  ASSERT_TRUE(j.is_array());
  ASSERT_EQ(j.size(), 2u);
  EXPECT_TRUE(j[0]["ok"].get<bool>());
  EXPECT_EQ(j[0]["steps"].get<int>(), 1);
  EXPECT_DOUBLE_EQ(j[0]["duration_s"].get<double>(), 2.0);
  EXPECT_FALSE(j[1]["ok"].get<bool>());
  const auto& diags = j[1]["diagnostics"];
  ASSERT_EQ(diags.size(), 2u) << r.output;
  EXPECT_EQ(diags[0]["file"], bad.string());
  EXPECT_EQ(diags[0]["line"], 5);
  EXPECT_EQ(diags[0]["column"], 29);
  EXPECT_EQ(diags[0]["severity"], "error");
  EXPECT_EQ(diags[0]["kind"], "invalid_input");
  EXPECT_NE(diags[0]["message"].get<std::string>().find("did you mean 'speed_mps'"),
            std::string::npos);
}

TEST_F(ValidateCommand, MissingFileIsReportedAndFails) {
  const CommandRun r = run_rig(std::string("validate ") + quoted(dir_ / "absent.yaml"));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("absent.yaml: error: no such file"), std::string::npos) << r.output;
}

TEST_F(ValidateCommand, NeedsAtLeastOneFile) {
  const CommandRun r = run_rig("validate");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.exit_code, 2) << "a usage error is not an invalid scenario";
}
