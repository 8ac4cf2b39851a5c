#include <gtest/gtest.h>

#include <string>

#include "support/rig_command.h"

TEST(RigCli, PrintsItsVersion) {
  const auto r = rig_test::run_rig("version", false);
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_EQ(r.output.rfind("rig ", 0), 0u);
}

TEST(RigCli, AnUnknownCommandIsAUsageError) {
  const auto r = rig_test::run_rig("frobnicate");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("frobnicate"), std::string::npos);
}

TEST(RigCli, RunRejectsAnInvalidScenarioWithItsLocation) {
  const std::string file = ::testing::TempDir() + "/rig_cli_bad.yaml";
  {
    FILE* f = fopen(file.c_str(), "w");
    ASSERT_NE(f, nullptr);
    fputs(
        "schema_version: 1\nname: bad\ntables: {linear: {}}\nsteps:\n  - rest: {duration_s: 3}\n  "
        "- move: {axis: x, distance_m: 5}\n",
        f);
    fclose(f);
  }
  const auto r = rig_test::run_rig("run " + file + " --results " + ::testing::TempDir());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find(":6:"), std::string::npos) << r.output;  // the move's line
}
