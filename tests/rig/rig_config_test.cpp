// The serial rig's bench file (rig/serial/rig_config.h, docs/serial.md): units converted to SI,
// every bad key or value refused at its file, line and column.
#include "rig/serial/rig_config.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>

namespace fs = std::filesystem;
using rig::serial::load_rig_config;

namespace {

class RigConfigFile : public ::testing::Test {
 protected:
  void SetUp() override {
    file_ = fs::temp_directory_path() / ("rig-config-" + std::to_string(::getpid()) + ".yaml");
  }
  void TearDown() override { fs::remove(file_); }
  std::string write(const std::string& text) {
    std::ofstream(file_) << text;
    return file_.string();
  }
  /// The message of the RigError the file gives (empty when it loads).
  std::string error_of(const std::string& text) {
    try {
      load_rig_config(write(text));
    } catch (const rig::RigError& e) {
      return e.what();
    }
    return "";
  }
  fs::path file_;
};

TEST_F(RigConfigFile, ReadsPortsAndAxesInSiUnits) {
  const auto c = load_rig_config(write(
      "table_port: /dev/rig-table\nimu_port: ABC123\naxes:\n"
      "  linear_x: {axis: 0, steps_per_m: 80000, min_m: -0.05, max_m: 0.25, max_speed_mps: 0.2,\n"
      "             max_accel_mps2: 1.0, home_switch: true, limit_switches: true, home_speed_mps: "
      "0.04}\n"
      "  rotary: {axis: 1, steps_per_rev: 3200, min_deg: -90, max_deg: 90, max_rate_dps: 180,\n"
      "           max_accel_dps2: 360, home_rate_dps: 45}\n"));
  EXPECT_EQ(c.table_port, "/dev/rig-table");
  EXPECT_EQ(c.imu_port, "ABC123");
  ASSERT_TRUE(c.linear_x && c.rotary);
  EXPECT_FALSE(c.linear_y || c.shaker);
  EXPECT_TRUE(c.linear_x->has_home && c.linear_x->has_limits);
  EXPECT_DOUBLE_EQ(c.linear_x->home_rate, 0.04);
  EXPECT_EQ(c.linear_x->to_steps(c.linear_x->min), -4000);
  const double deg = std::numbers::pi / 180.0;
  EXPECT_NEAR(c.rotary->steps_per_unit, 3200.0 / (2.0 * std::numbers::pi), 1e-9);
  EXPECT_NEAR(c.rotary->min, -90.0 * deg, 1e-12);
  EXPECT_NEAR(c.rotary->home_rate, 45.0 * deg, 1e-12);
  EXPECT_EQ(c.rotary->to_steps(c.rotary->max), 800);  // a quarter turn
  EXPECT_FALSE(c.rotary->has_home);
}

TEST_F(RigConfigFile, BadKeysAndValuesAreRefusedAtTheirLineAndColumn) {
  const std::string head = "axes:\n  linear_x: {axis: 0, steps_per_m: 80000, ";
  const std::string f = file_.string();
  // an unknown key names the keys an axis has
  auto e = error_of(head + "home_speed: 0.1}\n");
  EXPECT_NE(e.find(f + ":2:"), std::string::npos) << e;
  EXPECT_NE(e.find("unknown key 'home_speed'"), std::string::npos) << e;
  EXPECT_NE(e.find("home_speed_mps"), std::string::npos) << e;
  // a home speed beyond the axis's rate limit
  e = error_of(head + "max_speed_mps: 0.2, home_speed_mps: 0.5}\n");
  EXPECT_NE(e.find(f + ":2:13:"), std::string::npos) << e;
  EXPECT_NE(e.find("'home_speed_mps' must lie between 0"), std::string::npos) << e;
  // a home switch on an axis whose travel does not hold its start (0)
  e = error_of(head + "min_m: 0.05, max_m: 0.3, home_switch: true}\n");
  EXPECT_NE(e.find("min must be <= 0 <= max"), std::string::npos) << e;
  // a rotary axis takes degrees, not metres
  e = error_of("axes:\n  rotary: {axis: 1, steps_per_rev: 3200, home_speed_mps: 0.1}\n");
  EXPECT_NE(e.find(f + ":2:42:"), std::string::npos) << e;
  EXPECT_NE(e.find("home_rate_dps"), std::string::npos) << e;
  // no step scale
  e = error_of("axes:\n  linear_x: {axis: 0, min_m: -0.1}\n");
  EXPECT_NE(e.find("missing 'steps_per_m'"), std::string::npos) << e;
  // not a boolean
  e = error_of(head + "home_switch: maybe}\n");
  EXPECT_NE(e.find("'home_switch' must be true or false"), std::string::npos) << e;
}

}  // namespace
