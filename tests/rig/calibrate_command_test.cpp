// `rig calibrate` end to end: logs recorded by the simulated rig (register-level MPU-9250 with
// the error model's biases, scale factors and iron) go through the command, and what it writes
// is compared with the errors the model injected; the Allan deviation of a real MPU-6050 log is
// compared with the chip's datasheet; bad input gets a message with file, line and column.
#include <gtest/gtest.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>

#include "hikz/imu_noise.h"
#include "hikz/units.h"
#include "rig/calibration/calibration_file.h"
#include "rig/devices/mpu9250_decoder.h"
#include "rig/env/site.h"
#include "rig/kinematics/trajectory.h"
#include "rig/run/run_writer.h"
#include "rig/scenario/scenario_loader.h"
#include "rig/sim/imu_error_model.h"
#include "rig/sim/simulated_imu.h"
#include "support/rig_command.h"

namespace fs = std::filesystem;
using hikz::Mat3;
using hikz::Vec3;

namespace {

using hikz::kRadPerDeg;
const char* kSite = "--site 32.62,-115.45,0,2026-07-02";

rig::env::Site test_site() {
  rig::env::Site s;
  s.latitude_deg = 32.62;
  s.longitude_deg = -115.45;
  s.height_m = 0.0;
  s.decimal_year = hikz::decimal_year_from_date(2026, 7, 2);
  return s;
}

Vec3 vec(const YAML::Node& n) { return {n[0].as<double>(), n[1].as<double>(), n[2].as<double>()}; }
Mat3 mat(const YAML::Node& n) {
  Mat3 m;
  for (int r = 0; r < 3; ++r) m.row(r) = vec(n[r]).transpose();
  return m;
}

class Calibrate : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("rig_calibrate_" + std::to_string(getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path write(const std::string& name, const std::string& text) {
    const fs::path p = dir_ / name;
    std::ofstream(p) << text;
    return p;
  }
  rig_test::CommandRun calibrate(const std::string& args) {
    return rig_test::run_rig("calibrate " + args + " -o " + (dir_ / "calibration.yaml").string());
  }
  YAML::Node result() { return YAML::LoadFile((dir_ / "calibration.yaml").string()); }
  fs::path dir_;
};

/// The default mount: body = [x, -y, -z]_chip. The error model acts on the chip's axes.
const Mat3 kC_bc = rig::devices::ChipMount::flat_x_forward_z_up().C_bc;

}  // namespace

TEST_F(Calibrate, ImuBiasOfASimulatedLevelRestRecoversTheInjectedBiases) {
  // GIVEN 60 s of a level, still MPU-9250 at 200 Hz with the datasheet error model (gyro turn-on
  // bias 1 deg/s, accel 3 mg, 1-sigma) recorded as a run folder's imu.csv
  rig::sim::ImuErrorSettings errors;
  errors.seed = 5;
  rig::kinematics::Trajectory traj;
  traj.rest(60.0);
  const auto env = rig::env::make_environment(test_site());
  const rig::Recording rec = rig::sim::record_trajectory(traj, env, errors, {200.0, 100.0});
  write("imu.csv", rig::run::imu_csv(rec));
  // WHEN `rig calibrate imu-bias` reads it, told the heading so that it removes the Earth rate
  const auto r = calibrate("imu-bias " + dir_.string() + " --heading-deg 0 " + kSite);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const YAML::Node bias = result()["imu_bias"];
  ASSERT_TRUE(bias) << r.output;
  // THEN the gyro bias is the model's turn-on bias in body axes. Bound: 4 sigma of the mean of
  // 12000 samples (the 184 Hz DLPF's noise aliases into the 100 Hz band: sigma = N sqrt(pi / 2 *
  // 184 Hz) = 3.0e-3 rad/s, 2.7e-5 rad/s for the mean) and of the bias-instability state the
  // model adds (Gauss-Markov, 0.005 deg/s steady state, 100 s correlation: it does not average
  // out over 60 s).
  const rig::sim::ImuErrorModel truth(errors);
  const double sigma_g_mean = hikz::mpu9250::kGyroNoiseDensity *
                              std::sqrt(std::numbers::pi / 2 * 184.0) / std::sqrt(12000.0);
  const double bound_g = 4.0 * std::hypot(sigma_g_mean, errors.gyro.bias_instability_sigma);
  const Vec3 gyro_truth = kC_bc * truth.gyro().bias();
  const Vec3 gyro_est = vec(bias["gyro_bias_radps"]);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(gyro_est(i), gyro_truth(i), bound_g) << "gyro axis " << i;
  // (the bound is well below the injected biases: the test would fail on an uncorrected log)
  EXPECT_GT(gyro_truth.norm(), 10 * bound_g);
  // AND the accel bias is what a static log can see: b + (M - I) g up, since a level log cannot
  // tell the vertical axis' scale error from its bias (the six-position test can). Same bound
  // construction: 218 Hz DLPF, 0.05 mg instability.
  const Mat3 M_b = kC_bc * truth.accel().gain() * kC_bc.transpose();
  const Vec3 up(0, 0, -1);
  const Vec3 accel_truth =
      kC_bc * truth.accel().bias() + (M_b - Mat3::Identity()) * (env.gravity_mps2 * up);
  const double sigma_a_mean = hikz::mpu9250::kAccelNoiseDensity *
                              std::sqrt(std::numbers::pi / 2 * 218.1) / std::sqrt(12000.0);
  const double bound_a = 4.0 * std::hypot(sigma_a_mean, errors.accel.bias_instability_sigma);
  const Vec3 accel_est = vec(bias["accel_bias_mps2"]);
  for (int i = 0; i < 3; ++i)
    EXPECT_NEAR(accel_est(i), accel_truth(i), bound_a) << "accel axis " << i;
  EXPECT_EQ(bias["up_axis"].as<std::string>(), "-z");
  EXPECT_NEAR(bias["gravity_mps2"].as<double>(), env.gravity_mps2, 1e-9);
}

TEST_F(Calibrate, SixPositionOfTheSimulatedGimbalRecoversBiasAndScalePerAxis) {
  // GIVEN the six-position scenario run on the sim rig (an uncalibrated accelerometer: 20 mg
  // bias and 1 % scale error, 1-sigma)
  const fs::path scenario = fs::path(RIG_SOURCE_DIR) / "scenarios/calibration/six_position.yaml";
  const auto run =
      rig_test::run_rig("run " + scenario.string() + " --results " + (dir_ / "results").string());
  ASSERT_EQ(run.exit_code, 0) << run.output;
  fs::path run_dir;
  for (const auto& e : fs::directory_iterator(dir_ / "results"))
    if (fs::exists(e.path() / "record.json")) run_dir = e.path();  // not results.sqlite
  // WHEN `rig calibrate six-position` reads the run folder (one log with six rests)
  const auto r = calibrate("six-position " + run_dir.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const YAML::Node six = result()["six_position"];
  ASSERT_TRUE(six) << r.output;
  // THEN bias, scale and the whole gain matrix are the model's, in body axes
  const auto loaded = rig::scenario::load_scenario_file(scenario);
  ASSERT_TRUE(loaded);
  rig::sim::ImuErrorSettings errors = loaded.value().imu.errors;
  errors.seed = loaded.value().seed;  // repetition 0
  const rig::sim::ImuErrorModel truth(errors);
  const Mat3 M_b = kC_bc * truth.accel().gain() * kC_bc.transpose();
  const Vec3 b_b = kC_bc * truth.accel().bias();
  // Bounds from the noise: each rest is ~11 s (12 s less the trimmed ends) at 200 Hz, n ~ 2200,
  // per-sample sigma N sqrt(pi / 2 * 218 Hz) = 0.054 m/s^2, so a rest's mean has sigma_m =
  // 1.2e-3 m/s^2; the bias instability (0.05 mg) moves between rests. The bias averages six
  // rests, a gain column is the difference of two over 2 g.
  const double sigma_sample =
      hikz::mpu9250::kAccelNoiseDensity * std::sqrt(std::numbers::pi / 2 * 218.1);
  const double sigma_m = sigma_sample / std::sqrt(2200.0),
               sigma_gm = errors.accel.bias_instability_sigma;
  const double g = six["gravity_mps2"].as<double>();
  const double bound_b = 4.0 * std::hypot(sigma_m / std::sqrt(6.0), sigma_gm);
  const double bound_m = 4.0 * std::sqrt(2.0) * std::hypot(sigma_m, sigma_gm) / (2.0 * g);
  const Vec3 b_est = vec(six["accel_bias_mps2"]), s_est = vec(six["accel_scale"]);
  const Mat3 M_est = mat(six["accel_gain"]);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(b_est(i), b_b(i), bound_b) << "bias axis " << i;
    EXPECT_NEAR(s_est(i), M_b(i, i), bound_m) << "scale axis " << i;
    for (int j = 0; j < 3; ++j)
      EXPECT_NEAR(M_est(i, j), M_b(i, j), bound_m) << "gain " << i << "," << j;
  }
  // AND the injected errors are far outside those bounds (an identity answer would fail)
  EXPECT_GT(b_b.cwiseAbs().maxCoeff(), 10 * bound_b);
  EXPECT_GT((M_b - Mat3::Identity()).diagonal().cwiseAbs().maxCoeff(), 10 * bound_m);
  EXPECT_EQ(six["rests"].size(), 6u);
}

TEST_F(Calibrate, MagOfASimulatedTumbleRecoversHardAndSoftIron) {
  // GIVEN a tumble on a two-axis gimbal under a rotary plate (a full turn at each of ten tilts)
  // with 25/-12/40 uT of hard iron and a symmetric soft-iron matrix, AK8963 noise 0.3 uT
  rig::sim::ImuErrorSettings errors;
  errors.seed = 9;
  errors.mag_hard_iron_T = Vec3(25e-6, -12e-6, 40e-6);
  errors.mag_soft_iron << 1.05, 0.03, -0.02, 0.03, 0.97, 0.04, -0.02, 0.04, 1.01;
  errors.mag_residual_hard_iron_sigma_T = 0.0;  // exactly the stated iron
  errors.mag_residual_soft_iron_sigma = 0.0;
  rig::kinematics::Trajectory traj;
  traj.rest(2.0);
  const double tilts[10][2] = {{0, 0},  {45, 0},  {90, 0},  {135, 0}, {180, 0},
                               {0, 45}, {0, -45}, {-45, 0}, {-90, 0}, {-135, 0}};
  for (const auto& t : tilts) {
    traj.tilt(t[0] * kRadPerDeg, t[1] * kRadPerDeg, 1.0, 2.0);
    traj.turn(2 * std::numbers::pi, 1.5, 3.0);
  }
  const auto env = rig::env::make_environment(test_site());
  const rig::Recording rec = rig::sim::record_trajectory(traj, env, errors, {100.0, 100.0});
  write("mag.csv", rig::run::mag_csv(rec));
  // WHEN `rig calibrate mag` reads it
  const auto r = calibrate("mag " + (dir_ / "mag.csv").string() + " " + kSite);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const YAML::Node mag = result()["mag"];
  ASSERT_TRUE(mag) << r.output;
  const double F = env.field.total_T;
  EXPECT_NEAR(mag["reference_field_T"].as<double>(), F, 1e-12);
  // THEN the ellipsoid fit finds the hard iron and K = W^-1 (W symmetric: the fit's symmetric K
  // is then unique). Bounds: the centre of a sphere fitted to n readings spread over the sphere
  // has a standard error sigma sqrt(3 / n) per axis (sigma = 0.3 uT noise with the 0.15 uT
  // quantisation, n ~ 6000: 7e-3 uT); a tumble covers only part of the sphere, which we allow
  // for with a factor 10 on top of 4 sigma.
  ASSERT_EQ(mag["ellipsoid"]["status"].as<std::string>(), "ok");
  const double n = static_cast<double>(rec.mag.size());
  const double sigma = std::hypot(0.3e-6, 0.15e-6 / std::sqrt(12.0));
  const double bound_o = 10 * 4 * sigma * std::sqrt(3.0 / n);
  const Vec3 o_est = vec(mag["ellipsoid"]["offset_T"]);
  for (int i = 0; i < 3; ++i)
    EXPECT_NEAR(o_est(i), errors.mag_hard_iron_T(i), bound_o) << "offset axis " << i;
  // The soft-iron matrix's error is the relative version of that: sigma / F sqrt(3 / n) per term.
  const Mat3 KW = mat(mag["ellipsoid"]["soft_iron"]) * errors.mag_soft_iron;
  EXPECT_LT((KW - Mat3::Identity()).cwiseAbs().maxCoeff(), 10 * 4 * sigma / F * std::sqrt(3.0 / n));
  // AND its quality: calibrated magnitudes scatter about F by the noise alone (1.5 x sigma / F
  // leaves room for the quantisation and the ASA rounding), and the tumble covers half the sphere
  const YAML::Node q = mag["ellipsoid"]["quality"];
  EXPECT_LT(q["magnitude_rms_error_ratio"].as<double>(), 1.5 * sigma / F);
  EXPECT_GE(q["coverage"].as<double>(), 0.5);
  EXPECT_TRUE(q["acceptable"].as<bool>());
  // AND the min/max method, which cannot see the off-diagonal soft iron, scores worse
  EXPECT_GT(mag["min_max"]["quality"]["magnitude_rms_error_ratio"].as<double>(),
            q["magnitude_rms_error_ratio"].as<double>());
  EXPECT_EQ(mag["recommended"].as<std::string>(), "ellipsoid");
}

TEST_F(Calibrate, AllanDeviationOfTheRealMpu6050LogMatchesItsDatasheet) {
  // GIVEN the 655 s static MPU-6050 log (accel in g, gyro in deg/s, ~99.3 Hz; README.txt)
  const fs::path log = fs::path(RIG_SHARED_DATA_DIR) /
                       "mpu6050_static_10min/unmoved-with-x-pointing-forward-10min_mpu6050.csv";
  ASSERT_TRUE(fs::exists(log)) << "missing data set " << log << " (RIG_SHARED_DATA_DIR)";
  // WHEN `rig calibrate allan` reads it through a column mapping
  const auto r = calibrate(
      "allan " + log.string() +
      " --columns t=time_s,fx=acc_x_g,fy=acc_y_g,fz=acc_z_g,wx=gyr_x_dps,wy=gyr_y_dps,wz=gyr_z_dps"
      " --accel-unit g --gyro-unit deg/s");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const YAML::Node allan = result()["allan"];
  ASSERT_TRUE(allan) << r.output;
  // THEN the white-noise densities are those of the datasheet (InvenSense PS-MPU-6000A-00 rev.
  // 3.4, tables 6.1-6.2): gyro rate noise spectral density 0.005 deg/s/sqrt(Hz), accelerometer
  // noise power spectral density 400 ug/sqrt(Hz), both typical values at 10 Hz; one-sided
  // (hikz/imu_noise.h). The bound is [0.5, 4] x typical: the datasheet gives no spread, and a
  // chip run at its power-on DLPF_CFG 0 (gyro 256 Hz, accel 260 Hz bandwidth) and read at
  // 100 Hz folds its noise up to 256 Hz into the 50 Hz output band, which alone raises the
  // output density by up to sqrt((pi / 2 * 256) / 49.7) = 2.85.
  const double gyro_ds = 0.005 * kRadPerDeg, accel_ds = 400e-6 * 9.80665;
  for (const char* axis : {"x", "y", "z"}) {
    const double ng = allan["gyro"][axis]["noise_density_one_sided_radps_rthz"].as<double>();
    const double na = allan["accel"][axis]["noise_density_one_sided_mps2_rthz"].as<double>();
    EXPECT_GT(ng, 0.5 * gyro_ds) << axis;
    EXPECT_LT(ng, 4.0 * gyro_ds) << axis;
    EXPECT_GT(na, 0.5 * accel_ds) << axis;
    EXPECT_LT(na, 4.0 * accel_ds) << axis;
    // AND the angle random walk in deg/sqrt(h) is the same figure (N_ieee in deg/s/sqrt(Hz) x 60)
    EXPECT_NEAR(allan["gyro"][axis]["angle_random_walk_deg_rth"].as<double>(),
                ng / std::sqrt(2.0) / kRadPerDeg * 60.0, 1e-9);
  }
  // AND the rate is the log's samples per second (65067 samples over 655.1 s)
  EXPECT_NEAR(allan["rate_hz"].as<double>(), 99.32, 0.01);
  // AND the CSV has one row per octave tau and the plot is a standalone SVG
  std::ifstream csv(dir_ / "allan.csv");
  std::string line;
  int rows = -1;
  while (std::getline(csv, line)) ++rows;
  EXPECT_EQ(rows, 15);  // m = 1 ... 16384 <= 65067 / 2
  std::stringstream svg;
  svg << std::ifstream(dir_ / "allan.svg").rdbuf();
  EXPECT_EQ(svg.str().rfind("<svg", 0), 0u);
  EXPECT_NE(svg.str().find("</svg>"), std::string::npos);
  EXPECT_NE(svg.str().find("stroke-dasharray"), std::string::npos);  // the fitted lines
}

TEST_F(Calibrate, SectionsMergeIntoOneFile) {
  // GIVEN a calibration file written by `imu-bias`
  rig::kinematics::Trajectory traj;
  traj.rest(20.0);
  const auto env = rig::env::make_environment(test_site());
  write("imu.csv", rig::run::imu_csv(rig::sim::record_trajectory(
                       traj, env, rig::sim::ImuErrorSettings{}, {200.0, 100.0})));
  ASSERT_EQ(calibrate("imu-bias " + dir_.string() + " " + kSite).exit_code, 0);
  const Vec3 first = vec(result()["imu_bias"]["gyro_bias_radps"]);
  // WHEN `allan` writes into the same file
  const auto r = calibrate("allan " + (dir_ / "imu.csv").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  // THEN both sections are there, the first unchanged
  const YAML::Node doc = result();
  EXPECT_EQ(doc["schema"].as<std::string>(), "hikz-rig/calibration");
  EXPECT_EQ(doc["schema_version"].as<int>(), 1);
  EXPECT_EQ(vec(doc["imu_bias"]["gyro_bias_radps"]), first);
  EXPECT_TRUE(doc["allan"]);
  // AND the corrections load back for the scenario runner
  const auto c = rig::calibration::load_imu_correction(dir_ / "calibration.yaml");
  ASSERT_TRUE(c) << c.error().to_string();
  ASSERT_TRUE(c.value().gyro_bias_radps);
  EXPECT_EQ(*c.value().gyro_bias_radps, first);
}

TEST_F(Calibrate, ABadCellIsReportedWithFileLineAndColumn) {
  const fs::path f =
      write("imu.csv", "t,fx,fy,fz,wx,wy,wz\n0,0,0,-9.8,0,0,0\n0.01,0,abc,-9.8,0,0,0\n");
  const auto r = calibrate("imu-bias " + f.string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find(f.string() + ": line 3, column 3: 'abc' in 'fy' is not a number"),
            std::string::npos)
      << r.output;
}

TEST_F(Calibrate, TimeThatGoesBackIsReportedWithItsLine) {
  const fs::path f = write("mag.csv", "t,mx,my,mz\n0,1e-5,0,0\n0.02,1e-5,0,0\n0.01,1e-5,0,0\n");
  const auto r = calibrate("mag " + f.string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(
      r.output.find("line 4, column 1: time 0.01 does not increase (previous 0.02 on line 3)"),
      std::string::npos)
      << r.output;
}

TEST_F(Calibrate, AForeignHeaderWithoutAMappingSaysHowToMapIt) {
  const fs::path f = write("log.csv", "time_s,acc_x_g\n0,1\n");
  const auto r = calibrate("allan " + f.string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("no column named 'fx' (header: 'time_s', 'acc_x_g')"), std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("--columns"), std::string::npos) << r.output;
}

TEST_F(Calibrate, BadMappingsAndUnitsAreRejected) {
  const fs::path f = write("log.csv", "time_s,a,b,c\n0,1,2,3\n1,1,2,3\n");
  auto r = calibrate("mag " + f.string() + " --columns t=time_s,mx=a,my=b");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("give all three of mx, my, mz"), std::string::npos) << r.output;
  r = calibrate("mag " + f.string() + " --columns t=time_s,qx=a");
  EXPECT_NE(r.output.find("unknown key 'qx'"), std::string::npos) << r.output;
  r = calibrate("mag " + f.string() + " --columns t=time_s,mx=a,my=b,mz=9");
  EXPECT_NE(r.output.find("column 9 requested but the widest row has 4 column(s)"),
            std::string::npos)
      << r.output;
  r = calibrate("mag " + f.string() + " --columns t=time_s,mx=a,my=b,mz=c --mag-unit tesla");
  EXPECT_NE(r.output.find("unknown unit 'tesla' (known: T, mT, uT, nT, G, gauss, mG)"),
            std::string::npos)
      << r.output;
  r = calibrate("mag " + f.string() + " --columns t=time_s,mx=a,my=b,mz=c --site 95,0");
  EXPECT_NE(r.output.find("--site: latitude '95' is not a number in [-90, 90]"), std::string::npos)
      << r.output;
}

TEST_F(Calibrate, SixPositionWithoutSixOrientationsNamesWhatIsMissing) {
  // GIVEN one level rest only
  rig::kinematics::Trajectory traj;
  traj.rest(20.0);
  const auto env = rig::env::make_environment(test_site());
  write("imu.csv", rig::run::imu_csv(rig::sim::record_trajectory(
                       traj, env, rig::sim::ImuErrorSettings{}, {200.0, 100.0})));
  const auto r = calibrate("six-position " + dir_.string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("no rest with +x, -x, +y, -y, +z up"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("-> -z"), std::string::npos) << r.output;  // the rest it did find
}

TEST_F(Calibrate, AnExistingFileThatIsNotACalibrationIsLeftAlone) {
  const std::string other = "name: my_scenario\nsteps: []\n";
  write("calibration.yaml", other);
  const fs::path f =
      write("imu.csv", "t,fx,fy,fz,wx,wy,wz\n0,0,0,-9.8,0,0,0\n0.01,0,0,-9.8,0,0,0\n");
  const auto r = calibrate("imu-bias " + f.string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("is not a calibration file"), std::string::npos) << r.output;
  std::stringstream now;
  now << std::ifstream(dir_ / "calibration.yaml").rdbuf();
  EXPECT_EQ(now.str(), other);
}

TEST_F(Calibrate, AScenarioCanNameACalibrationFileAndAMissingOneIsAnErrorAtItsKey) {
  const std::string text =
      "schema_version: 1\nname: c\ntables: {linear: {}}\nsteps:\n  - rest: {duration_s: "
      "2}\ncalibration: nowhere.yaml\n";
  const auto bad = rig::scenario::load_scenario_text(text, (dir_ / "c.yaml").string());
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.errors().front().line, 6);
  EXPECT_NE(bad.errors().front().message.find("nowhere.yaml: no such file"), std::string::npos)
      << bad.errors().front().message;
}

namespace {
/// px of the last row of an estimates CSV.
double final_px(const fs::path& csv) {
  std::ifstream in(csv);
  std::string line, last;
  while (std::getline(in, line))
    if (!line.empty()) last = line;
  std::stringstream ss(last);
  std::string cell;
  std::getline(ss, cell, ',');  // t
  std::getline(ss, cell, ',');  // px
  return std::stod(cell);
}
}  // namespace

TEST_F(Calibrate, AScenarioCalibrationCorrectsTheEstimatorsInputAndNotTheRecording) {
  // GIVEN a 0.2 m move along x, run once as it is and once with a calibration file saying the
  // x accelerometer reads 10 % high (accel_gain diag(1.1, 1, 1), no bias)
  write("cal.yaml",
        "schema: hikz-rig/calibration\nschema_version: 1\nsix_position:\n"
        "  accel_bias_mps2: [0, 0, 0]\n  gyro_bias_radps: [0, 0, 0]\n"
        "  accel_gain: [[1.1, 0, 0], [0, 1, 0], [0, 0, 1]]\n");
  const std::string body =
      "schema_version: 1\ntables: {linear: {}}\nmount: {on: linear}\nimu: {rate_hz: 200}\n"
      "steps:\n  - rest: {duration_s: 2}\n  - move: {axis: x, distance_m: 0.2}\n  - rest: "
      "{duration_s: 1}\n"
      "algorithms: [eskf]\nseed: 3\n";
  write("plain.yaml", "name: plain\n" + body);
  write("calibrated.yaml", "name: calibrated\n" + body + "calibration: cal.yaml\n");
  for (const char* s : {"plain", "calibrated"}) {
    const auto r = rig_test::run_rig("run " + (dir_ / (std::string(s) + ".yaml")).string() +
                                     " --results " + (dir_ / s).string());
    ASSERT_EQ(r.exit_code, 0) << r.output;
  }
  // the run's folder (the results folder also holds the results database)
  const auto run_dir = [&](const char* s) {
    for (const auto& e : fs::directory_iterator(dir_ / s))
      if (fs::exists(e.path() / "record.json")) return e.path();
    return fs::path();
  };
  // THEN the recorded readings are the same (same seed, raw data kept)
  std::stringstream a, b;
  a << std::ifstream(run_dir("plain") / "imu.csv").rdbuf();
  b << std::ifstream(run_dir("calibrated") / "imu.csv").rdbuf();
  EXPECT_EQ(a.str(), b.str());
  // AND an estimator that tracks the move (eskf: within 1 cm of the 0.2 m) reports 1 / 1.1 of it
  // when its input is divided by 1.1 along x: to within a tenth of the correction's effect (the
  // rest of the estimate, gravity and the bias the filter takes from the rest, is not scaled)
  const double plain = final_px(run_dir("plain") / "estimates_eskf.csv");
  const double calibrated = final_px(run_dir("calibrated") / "estimates_eskf.csv");
  EXPECT_NEAR(plain, 0.2, 0.01);
  EXPECT_NEAR(calibrated, plain / 1.1, 0.1 * (plain - plain / 1.1));
  // AND the record names the file
  std::stringstream rec;
  rec << std::ifstream(run_dir("calibrated") / "record.json").rdbuf();
  EXPECT_NE(rec.str().find("\"calibration\""), std::string::npos);
}

TEST_F(Calibrate, AMagLogThatDoesNotTumbleIsRejected) {
  // GIVEN the real HMC5883L log of a sensor that did not move (README.txt: |m| 0.47-0.485 G)
  const fs::path log = fs::path(RIG_SHARED_DATA_DIR) /
                       "mpu6050_static_10min/unmoved-with-x-pointing-forward-10min_hmc5883l.csv";
  ASSERT_TRUE(fs::exists(log)) << "missing data set " << log << " (RIG_SHARED_DATA_DIR)";
  const auto r = calibrate(
      "mag " + log.string() +
      " --columns t=time_s,mx=mag_x_gauss,my=mag_y_gauss,mz=mag_z_gauss --mag-unit gauss");
  // THEN it is not calibrated: a static log's noise would be scaled up to the field strength
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("not a tumble"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir_ / "calibration.yaml"));
}

// ------------------------------------------------------------------ one description of a log

namespace {
const fs::path kMpuDir = fs::path(RIG_SHARED_DATA_DIR) / "mpu6050_static_10min";
const fs::path kMpuImu = kMpuDir / "unmoved-with-x-pointing-forward-10min_mpu6050.csv";
const fs::path kMpuMag = kMpuDir / "unmoved-with-x-pointing-forward-10min_hmc5883l.csv";
const fs::path kMpuFormat =
    fs::path(RIG_SOURCE_DIR) / "scenarios/formats/mpu6050_static_10min.yaml";
/// What the format file says, as a column mapping: its accelerometer axes [-x, -y, -z] and gyro
/// axes [-x, +y, +z], then sensor_to_body [+x, -y, -z].
const char* kMpuColumns =
    " --columns "
    "t=time_s,fx=-acc_x_g,fy=acc_y_g,fz=acc_z_g,wx=-gyr_x_dps,wy=-gyr_y_dps,wz=-gyr_z_dps"
    " --accel-unit g --gyro-unit deg/s";
}  // namespace

TEST_F(Calibrate, MagOfTheTwoFileMpu6050LogThroughItsFormatSaysTheStaticLogIsNoTumble) {
  ASSERT_TRUE(fs::exists(kMpuMag)) << "missing data set " << kMpuMag << " (RIG_SHARED_DATA_DIR)";
  // GIVEN the MPU6050 log and its HMC5883L file, described by the format file `rig replay` reads
  // them with (magnetometer: file: second, gauss)
  // WHEN `rig calibrate mag --format` reads them
  const auto r = calibrate("mag --format " + kMpuFormat.string() + " " + kMpuImu.string() + " " +
                           kMpuMag.string());
  // THEN every row of the magnetometer file is read (50401, as the replay reads it) and the log
  // is refused as the --columns reading of the same file is: a sensor that did not turn cannot
  // be calibrated, and nothing is written
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find(kMpuMag.string() + ": the 50401 readings span"), std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("not a tumble"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("no calibration written"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir_ / "calibration.yaml"));
  const auto columns = calibrate(
      "mag " + kMpuMag.string() +
      " --columns t=time_s,mx=mag_x_gauss,my=mag_y_gauss,mz=mag_z_gauss --mag-unit gauss");
  EXPECT_EQ(columns.exit_code, 2);
  EXPECT_EQ(r.output, columns.output);  // the same readings, spans and field
  // AND the magnetometer file alone is not the log the format describes: it comes second
  const auto alone = calibrate("mag --format " + kMpuFormat.string() + " " + kMpuMag.string());
  EXPECT_EQ(alone.exit_code, 2);
  EXPECT_NE(alone.output.find("magnetometer is in a second file"), std::string::npos)
      << alone.output;
}

TEST_F(Calibrate, ImuBiasAndAllanOfTheMpu6050LogThroughItsFormatAreInTheBodyFrame) {
  ASSERT_TRUE(fs::exists(kMpuImu)) << "missing data set " << kMpuImu << " (RIG_SHARED_DATA_DIR)";
  // GIVEN the same two files and format WHEN `imu-bias --format` reads them
  const auto r = calibrate("imu-bias --format " + kMpuFormat.string() + " " + kMpuImu.string() +
                           " " + kMpuMag.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const YAML::Node bias = result()["imu_bias"];
  ASSERT_TRUE(bias) << r.output;
  EXPECT_EQ(bias["source"]["samples"].as<int>(), 65067);
  EXPECT_EQ(bias["source"]["file"].as<std::string>(), kMpuImu.string());
  // THEN the gyro bias is the README's (4.54, 0.05, 1.12) deg/s of the raw axes, in the body
  // frame: the format flips the gyro's x (its own sign convention) and y, z (sensor_to_body)
  const Vec3 gyro = vec(bias["gyro_bias_radps"]) / kRadPerDeg;
  EXPECT_NEAR(gyro.x(), -4.54, 0.05);
  EXPECT_NEAR(gyro.y(), -0.05, 0.05);
  EXPECT_NEAR(gyro.z(), -1.12, 0.05);
  // AND the specific force is up, along -z of the body (the device reports gravity), so the
  // default level FRD rest leaves only the README's extra 0.037 g on z
  EXPECT_EQ(bias["up_axis"].as<std::string>(), "-z");
  EXPECT_NEAR(vec(bias["accel_bias_mps2"]).z(), -0.037 * 9.80665, 0.05);
  // AND the same numbers come from the column mapping that says what the format says
  const fs::path other = dir_ / "columns.yaml";
  const auto c = rig_test::run_rig("calibrate imu-bias " + kMpuImu.string() + kMpuColumns + " -o " +
                                   other.string());
  ASSERT_EQ(c.exit_code, 0) << c.output;
  const YAML::Node by_columns = YAML::LoadFile(other.string())["imu_bias"];
  for (const char* key :
       {"gyro_bias_radps", "accel_bias_mps2", "gyro_noise_std_radps", "accel_noise_std_mps2"})
    EXPECT_TRUE(vec(bias[key]).isApprox(vec(by_columns[key]), 1e-12)) << key;

  // WHEN `allan --format` reads the IMU file alone (the magnetometer file is not needed)
  const auto a = calibrate("allan --format " + kMpuFormat.string() + " " + kMpuImu.string());
  ASSERT_EQ(a.exit_code, 0) << a.output;
  const YAML::Node allan = result()["allan"];
  ASSERT_TRUE(allan) << a.output;
  // THEN the rate and the densities are those of the column mapping of the existing test
  EXPECT_NEAR(allan["rate_hz"].as<double>(), 99.32, 0.01);
  const auto m = rig_test::run_rig("calibrate allan " + kMpuImu.string() + kMpuColumns + " -o " +
                                   other.string());
  ASSERT_EQ(m.exit_code, 0) << m.output;
  const YAML::Node allan_columns = YAML::LoadFile(other.string())["allan"];
  for (const char* axis : {"x", "y", "z"}) {
    EXPECT_NEAR(allan["gyro"][axis]["noise_density_one_sided_radps_rthz"].as<double>(),
                allan_columns["gyro"][axis]["noise_density_one_sided_radps_rthz"].as<double>(),
                1e-12)
        << axis;
    EXPECT_NEAR(allan["accel"][axis]["noise_density_one_sided_mps2_rthz"].as<double>(),
                allan_columns["accel"][axis]["noise_density_one_sided_mps2_rthz"].as<double>(),
                1e-12)
        << axis;
  }
}

TEST_F(Calibrate, TheColumnShorthandAndAFormatFileShareOneUnitTable) {
  // GIVEN a level rest logged with time in ms, acceleration in mg and rate in dps: unit names
  // of the --columns options, which a format file now reads from the same table
  std::string csv = "ms;a1;a2;a3;r1;r2;r3\n";
  for (int k = 0; k < 400; ++k)
    csv += std::to_string(5 * k) + ";" + (k % 2 ? "3" : "1") + ";-2;-1000;0.5;" +
           (k % 2 ? "-0.25" : "-0.35") + ";1\n";
  const fs::path log = write("log.csv", csv);
  const fs::path format = write("dev.yaml",
                                "delimiter: semicolon\n"
                                "time: {column: ms, unit: ms}\n"
                                "accelerometer: {columns: [a1, a2, a3], unit: mg}\n"
                                "gyroscope: {columns: [r1, r2, r3], unit: dps}\n");
  // WHEN imu-bias reads it through each
  const auto f = calibrate("imu-bias --format " + format.string() + " " + log.string());
  ASSERT_EQ(f.exit_code, 0) << f.output;
  const YAML::Node by_format = result()["imu_bias"];
  const fs::path other = dir_ / "columns.yaml";
  const auto c =
      rig_test::run_rig("calibrate imu-bias " + log.string() +
                        " --delimiter semicolon --columns t=ms,fx=a1,fy=a2,fz=a3,wx=r1,wy=r2,wz=r3"
                        " --time-unit ms --accel-unit mg --gyro-unit dps -o " +
                        other.string());
  ASSERT_EQ(c.exit_code, 0) << c.output;
  const YAML::Node by_columns = YAML::LoadFile(other.string())["imu_bias"];
  // THEN both read 1 mg as 9.80665e-3 m/s^2, 1 dps as pi/180 rad/s and 5 ms steps as 200 Hz
  EXPECT_NEAR(by_format["rate_hz"].as<double>(), 200.0, 1e-9);
  EXPECT_NEAR(vec(by_format["accel_bias_mps2"]).x(), 2e-3 * 9.80665, 1e-12);
  EXPECT_NEAR(vec(by_format["gyro_bias_radps"]).x(), 0.5 * kRadPerDeg, 1e-12);
  for (const char* key :
       {"gyro_bias_radps", "accel_bias_mps2", "gyro_noise_std_radps", "accel_noise_std_mps2"})
    EXPECT_TRUE(vec(by_format[key]).isApprox(vec(by_columns[key]), 1e-12)) << key;
  EXPECT_EQ(by_format["rate_hz"].as<double>(), by_columns["rate_hz"].as<double>());
}

TEST_F(Calibrate, AFormatFileOrItsLogWithAProblemIsReportedAtFileLineAndColumn) {
  const fs::path log = write(
      "log.csv", "t,fx,fy,fz,wx,wy,wz\n0,0,0,-9.8,0,0,0\n0.01,0,0,-9.8,0,0,0\n0.02,0,0,x,0,0,0\n");
  // GIVEN a format whose accelerometer unit is misspelt (line 3)
  const fs::path bad = write("bad.yaml",
                             "time: {column: t, unit: s}\n"
                             "gyroscope: {columns: [wx, wy, wz], unit: rad/s}\n"
                             "accelerometer: {columns: [fx, fy, fz], unit: mps}\n");
  auto r = calibrate("imu-bias --format " + bad.string() + " " + log.string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find(bad.string() + ":3:"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("unit 'mps' is not one of m/s^2, mps2, g, mg; did you mean 'mps2'?"),
            std::string::npos)
      << r.output;
  // AND a good format on a log with a bad cell: the log's file, line and column
  const fs::path good = write("good.yaml",
                              "time: {column: t, unit: s}\n"
                              "gyroscope: {columns: [wx, wy, wz], unit: rad/s}\n"
                              "accelerometer: {columns: [fx, fy, fz], unit: m/s^2}\n");
  r = calibrate("imu-bias --format " + good.string() + " " + log.string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find(log.string() + ": line 4, column 4: 'x' in 'fz' is not a number"),
            std::string::npos)
      << r.output;
  // AND a format with the column shorthand would be two descriptions of one log
  r = calibrate("imu-bias --format " + good.string() + " " + log.string() +
                " --columns t=t,fx=fx,fy=fy,fz=fz");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("--format excludes --columns"), std::string::npos) << r.output;
  // AND a second file is only ever the magnetometer file of a format that has one there
  r = calibrate("imu-bias " + log.string() + " " + log.string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("imu-bias takes one static log"), std::string::npos) << r.output;
  r = calibrate("imu-bias --format " + good.string() + " " + log.string() + " " + log.string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(
      r.output.find("a second input was given but the format has no magnetometer in a second file"),
      std::string::npos)
      << r.output;
}
