// The thesis pack (15 scenarios) with 30 repetitions on the sim rig finishes in about a minute on
// the project's 2-core machine (docs/performance.md). A minute of work, so it runs only when
// asked: RIG_LONG_TESTS=1 build/release/tests/rig_tests --gtest_filter='CampaignPerformance*'
#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "support/rig_command.h"

namespace fs = std::filesystem;

TEST(CampaignPerformance, TheThesisPackWithThirtySeedsTakesAboutAMinuteOnTwoCores) {
  if (std::getenv("RIG_LONG_TESTS") == nullptr)
    GTEST_SKIP() << "set RIG_LONG_TESTS=1 to run (about a minute)";
  const fs::path dir =
      fs::temp_directory_path() / ("rig_campaign_perf_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const std::string pack = (fs::path(RIG_SOURCE_DIR) / "scenarios" / "thesis" / "*.yaml").string();
  const auto t0 = std::chrono::steady_clock::now();
  const auto r =
      rig_test::run_rig("campaign " + pack + " -n 30 -j 2 --quiet -o " + (dir / "c").string() +
                        " --db " + (dir / "results.sqlite").string());
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::ifstream in(dir / "c" / "campaign.json");
  const auto m = nlohmann::json::parse(in);
  EXPECT_EQ(m["state"], "complete");
  EXPECT_EQ(m["runs"].size(), 450u);
  RecordProperty("wall_s", std::to_string(wall_s));
  std::printf("thesis pack x 30 on 2 workers: %.1f s\n", wall_s);
  // "About a minute or less": 90 s leaves room for a machine shared with one other build.
  EXPECT_LT(wall_s, 90.0);
  fs::remove_all(dir);
}
