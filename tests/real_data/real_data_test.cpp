// The real-data suite: every public data set in RIG_SHARED_DATA_DIR replayed through the real
// `rig replay` with its format file from scenarios/formats/, scored by the record's frame-free
// metrics (docs/replay.md, "Scoring a replay"), against bounds that the public implementations'
// numbers set (docs/real-data.md, which holds the table of every pipeline on every set).
// A data set that is not there skips its test with the path it looked for.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "support/rig_command.h"

namespace {

namespace fs = std::filesystem;
const fs::path kData = RIG_SHARED_DATA_DIR;
const fs::path kFormats = fs::path(RIG_SOURCE_DIR) / "scenarios" / "formats";

/// Replays `inputs` with `format` and the given pipelines; the record's algorithms.
class Replay {
 public:
  Replay(const std::string& name, const std::vector<fs::path>& inputs, const std::string& format,
         const std::string& algorithms) {
    dir_ = fs::temp_directory_path() / ("rig_real_data_" + name + "_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    std::string args = "replay";
    for (const auto& in : inputs) args += " --input '" + in.string() + "'";
    args += " --format '" + (kFormats / format).string() + "' --algorithms " + algorithms +
            " --out '" + dir_.string() + "'";
    run_ = rig_test::run_rig(args);
    std::ifstream in(dir_ / "record.json");
    if (in) record_ = nlohmann::json::parse(in, nullptr, false);
  }
  ~Replay() { fs::remove_all(dir_); }
  Replay(const Replay&) = delete;
  Replay& operator=(const Replay&) = delete;

  bool ok() const {
    return run_.exit_code == 0 && record_.is_object() && record_.value("outcome", "") == "PASS";
  }
  std::string output() const { return run_.output; }
  /// algorithms.<alg>.metrics.<metric>.value; NaN when absent
  double metric(const std::string& alg, const std::string& name) const {
    const auto& a = record_["algorithms"];
    if (!a.contains(alg) || !a[alg]["metrics"].contains(name) ||
        !a[alg]["metrics"][name]["value"].is_number())
      return std::nan("");
    return a[alg]["metrics"][name]["value"].get<double>();
  }
  const nlohmann::json& record() const { return record_; }

 private:
  fs::path dir_;
  rig_test::CommandRun run_;
  nlohmann::json record_;
};

bool have(const std::vector<fs::path>& files, std::string& missing) {
  for (const auto& f : files) {
    if (!fs::is_regular_file(f)) {
      missing = f.string();
      return false;
    }
  }
  return true;
}

#define REQUIRE_DATA(...)                                                                          \
  do {                                                                                             \
    std::string missing_;                                                                          \
    if (!have({__VA_ARGS__}, missing_))                                                            \
      GTEST_SKIP() << missing_                                                                     \
                   << " is not there: the public data sets are looked for in RIG_SHARED_DATA_DIR " \
                   << "(cmake -DRIG_SHARED_DATA_DIR=...; default ../shared/data)";                 \
  } while (0)

// ---- OpenShoe foot-mounted walks: closed loops ----------------------------------------------
//
// OpenShoe's own ZUPT-aided INS closes the four walks to 0.77-0.84 m, 0.83-0.92 % of the path
// (docs/real-data.md). Bounds: the closure (3-D: |final - start| over the estimated path length)
// at most 1 % of the path, and the path length within 20 % of OpenShoe's. OpenShoe's path per
// walk is known only through those two numbers, 0.77 m / 0.92 % = 83.7 m to 0.84 m / 0.83 % =
// 101.2 m: a path within 20 % of every length in that range lies in [0.8 * 101.2, 1.2 * 83.7] =
// [81.0, 100.4] m, which is what is asserted (no looser than 20 % of the true one).
constexpr double kWalkPathMin = 0.8 * (0.84 / 0.0083), kWalkPathMax = 1.2 * (0.77 / 0.0092);

class OpenShoeWalk : public ::testing::TestWithParam<int> {};

TEST_P(OpenShoeWalk, EskfClosesTheLoopWithinOnePercentOfThePath) {
  const fs::path file =
      kData / "openshoe_walks" / ("data_inert_" + std::to_string(GetParam()) + ".txt");
  REQUIRE_DATA(file);
  const Replay r("walk" + std::to_string(GetParam()), {file}, "openshoe_walks.yaml", "eskf");
  ASSERT_TRUE(r.ok()) << r.output();
  const double closure = r.metric("eskf", "closure"), path = r.metric("eskf", "path_length");
  std::cout << "walk " << GetParam() << ": eskf closure " << 100 * closure << " % ("
            << r.metric("eskf", "closure_distance") << " m; horizontal "
            << 100 * r.metric("eskf", "horizontal_closure") << " %), path " << path << " m\n";
  EXPECT_LE(closure, 0.01);
  EXPECT_LE(r.metric("eskf", "horizontal_closure"), 0.01);
  EXPECT_GE(path, kWalkPathMin);
  EXPECT_LE(path, kWalkPathMax);
}

INSTANTIATE_TEST_SUITE_P(RealData, OpenShoeWalk, ::testing::Values(3, 30, 31, 32),
                         [](const auto& p) { return "walk" + std::to_string(p.param); });

// ---- RepoIMU: Vicon reference orientation -----------------------------------------------------
//
// orientation_rms_deg: the RMS angle left after fitting the two fixed rotations between the
// estimate and the Vicon frames. Bounds: on the T-stick at most 2.5 deg and at most 1.25 x bare
// gyro integration's (`strapdown`) on the same file: aiding must not hurt; on the pendulum at
// most 1.1 x strapdown's.
struct RepoImuCase {
  const char* file;
  double max_rms_deg;  // absolute bound (0: none)
  double max_over_strapdown;
};

class RepoImu : public ::testing::TestWithParam<RepoImuCase> {};

TEST_P(RepoImu, EskfOrientationAgainstVicon) {
  const RepoImuCase c = GetParam();
  const fs::path file = kData / "repoimu" / (std::string(c.file) + ".csv");
  REQUIRE_DATA(file);
  const Replay r(c.file, {file}, "repoimu.yaml", "strapdown,eskf");
  ASSERT_TRUE(r.ok()) << r.output();
  const double eskf = r.metric("eskf", "orientation_rms_deg"),
               gyro = r.metric("strapdown", "orientation_rms_deg");
  std::cout << c.file << ": orientation RMS eskf " << eskf << " deg, strapdown " << gyro
            << " deg\n";
  ASSERT_FALSE(std::isnan(eskf));
  ASSERT_FALSE(std::isnan(gyro));
  if (c.max_rms_deg > 0.0) {
    EXPECT_LE(eskf, c.max_rms_deg);
  }
  EXPECT_LE(eskf, c.max_over_strapdown * gyro);
}

INSTANTIATE_TEST_SUITE_P(RealData, RepoImu,
                         ::testing::Values(RepoImuCase{"TStick_Test02_Trial2", 2.5, 1.25},
                                           RepoImuCase{"TStick_Test03_Trial1", 2.5, 1.25},
                                           RepoImuCase{"TStick_Test11_Trial2", 2.5, 1.25},
                                           RepoImuCase{"Pendulum_Test03_Trial1_Segment_1", 0.0,
                                                       1.1}),
                         [](const auto& p) { return std::string(p.param.file); });

// ---- MPU6050 at rest for 655 s -------------------------------------------------------------

TEST(RealData, Mpu6050StaticTiltStaysWithinHalfADegree) {
  const fs::path dir = kData / "mpu6050_static_10min";
  const fs::path imu = dir / "unmoved-with-x-pointing-forward-10min_mpu6050.csv";
  const fs::path mag = dir / "unmoved-with-x-pointing-forward-10min_hmc5883l.csv";
  REQUIRE_DATA(imu, mag);
  const Replay r("mpu6050", {imu, mag}, "mpu6050_static_10min.yaml", "eskf");
  ASSERT_TRUE(r.ok()) << r.output();
  const double worst = r.metric("eskf", "static_tilt_max_deg");
  std::cout << "mpu6050 static: eskf tilt against the mean specific force: max " << worst
            << " deg, RMS " << r.metric("eskf", "static_tilt_rms_deg") << " deg\n";
  EXPECT_LE(worst, 0.5);
}

// ---- x-io: no reference; every pipeline replays it ------------------------------------------
// (its heading after three turns is judged in rig_tests,
// Replay.TheXioLogsHeadingReturnsToItsStartAfterTheThreeTurns)

TEST(RealData, XioLogReplaysThroughEveryPipeline) {
  const fs::path file = kData / "xio_fusion_sensor_data" / "sensor_data.csv";
  REQUIRE_DATA(file);
  const Replay r("xio", {file}, "xio_fusion_sensor_data.yaml", "strapdown,ikz,ikz_cf,hikz,eskf");
  ASSERT_TRUE(r.ok()) << r.output();
  EXPECT_EQ(r.record()["algorithms"].size(), 5u);
}

}  // namespace
