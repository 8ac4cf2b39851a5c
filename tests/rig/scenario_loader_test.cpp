// The scenario loader: examples load, and every kind of bad input is reported at its place.
#include "rig/scenario/scenario_loader.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <string>

#include "hikz/units.h"

namespace fs = std::filesystem;
using rig::scenario::Diagnostic;
using rig::scenario::ErrorKind;
using rig::scenario::load_scenario_file;
using rig::scenario::load_scenario_text;
using rig::scenario::LoadOptions;
using rig::scenario::LoadResult;
using rig::scenario::Scenario;

namespace {

using hikz::kRadPerDeg;

const char* kHeader = R"(schema_version: 1
tables:
  linear: {}
mount: {on: linear}
)";

LoadResult load(const std::string& text, const LoadOptions& options = {}) {
  return load_scenario_text(text, "test.yaml", options);
}

/// The first diagnostic whose message contains `needle`, or nullptr.
const Diagnostic* find(const LoadResult& r, const std::string& needle) {
  for (const auto& d : r.errors()) {
    if (d.message.find(needle) != std::string::npos) return &d;
  }
  return nullptr;
}

std::string all_messages(const LoadResult& r) {
  std::string s;
  for (const auto& d : r.errors()) s += d.to_string() + "\n";
  return s;
}

/// Expects a diagnostic containing `needle` at line:column (1-based).
void expect_at(const LoadResult& r, const std::string& needle, int line, int column) {
  ASSERT_FALSE(r.ok()) << "expected a diagnostic containing '" << needle << "'";
  const Diagnostic* d = find(r, needle);
  ASSERT_NE(d, nullptr) << "no diagnostic contains '" << needle << "'; got:\n" << all_messages(r);
  EXPECT_EQ(d->file, "test.yaml");
  EXPECT_EQ(d->line, line) << d->to_string();
  EXPECT_EQ(d->column, column) << d->to_string();
}

/// 1-based line and column where the nth occurrence of `needle` starts in `text`: an oracle for
/// the loader's marks that does not go through the YAML parser.
struct Pos {
  int line = 0;
  int column = 0;
};
Pos at(const std::string& text, const std::string& needle, int nth = 1) {
  std::size_t p = std::string::npos;
  for (int i = 0; i < nth; ++i) p = text.find(needle, p == std::string::npos ? 0 : p + 1);
  if (p == std::string::npos) return {};
  const std::size_t nl = p == 0 ? std::string::npos : text.rfind('\n', p - 1);
  Pos pos;
  pos.line = 1 + static_cast<int>(
                     std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(p), '\n'));
  pos.column = static_cast<int>(nl == std::string::npos ? p + 1 : p - nl);
  return pos;
}
void expect_at(const LoadResult& r, const std::string& needle, Pos pos) {
  ASSERT_GT(pos.line, 0) << "the test's text does not hold its needle";
  expect_at(r, needle, pos.line, pos.column);
}

/// A linear scenario whose steps are the given YAML lines.
std::string linear_with_steps(const std::string& steps) {
  return std::string(kHeader) + "steps:\n  - rest: {duration_s: 3}\n" + steps;
}

}  // namespace

// ---------------------------------------------------------------- examples

class ExampleScenario : public ::testing::TestWithParam<std::string> {};

TEST_P(ExampleScenario, LoadsWithoutDiagnostics) {
  // GIVEN an example from scenarios/examples; the El Centro record is outside the repository
  // and checked by the command test, which lays out the shared data folder beside a copy.
  const fs::path file = fs::path(RIG_SOURCE_DIR) / "scenarios" / "examples" / GetParam();
  LoadOptions options;
  options.check_files = false;
  // WHEN it is loaded
  const LoadResult r = load_scenario_file(file, options);
  // THEN it is valid, starts with a rest and has a name
  ASSERT_TRUE(r.ok()) << all_messages(r);
  EXPECT_FALSE(r.value().name.empty());
  ASSERT_FALSE(r.value().steps.empty());
  EXPECT_TRUE(std::holds_alternative<rig::scenario::RestStep>(r.value().steps.front().action));
  EXPECT_GT(rig::scenario::nominal_duration_s(r.value()), 1.0);
}

INSTANTIATE_TEST_SUITE_P(Examples, ExampleScenario,
                         ::testing::Values("linear_x_plus.yaml", "rotary_yaw_plus.yaml",
                                           "combined_move_turn.yaml", "shaker_sine.yaml",
                                           "shaker_elcentro.yaml", "tilt_wedge.yaml"),
                         [](const auto& param_info) {
                           return fs::path(param_info.param).stem().string();
                         });

TEST(ScenarioLoader, ExamplesFolderHoldsOnlyTestedFiles) {
  std::size_t n = 0;
  for (const auto& e :
       fs::directory_iterator(fs::path(RIG_SOURCE_DIR) / "scenarios" / "examples")) {
    if (e.path().extension() == ".yaml") ++n;
  }
  EXPECT_EQ(n, 6u) << "add a new example to the ExampleScenario list";
}

TEST(ScenarioLoader, LinearExampleHoldsSiUnits) {
  LoadOptions options;
  options.check_files = false;
  const LoadResult r = load_scenario_file(
      fs::path(RIG_SOURCE_DIR) / "scenarios/examples/linear_x_plus.yaml", options);
  ASSERT_TRUE(r.ok()) << all_messages(r);
  const Scenario& s = r.value();
  EXPECT_EQ(s.name, "linear_x_plus");
  EXPECT_TRUE(s.tables.linear.present);
  EXPECT_FALSE(s.tables.rotary.present);
  EXPECT_EQ(s.repetitions, 5);
  EXPECT_EQ(s.seed, 42u);
  EXPECT_EQ(s.imu.errors.seed, 42u);
  ASSERT_EQ(s.steps.size(), 3u);
  EXPECT_EQ(s.steps[1].label, "X+ move");
  EXPECT_EQ(s.steps[1].where.line, 15);
  const auto& mv = std::get<rig::scenario::MoveStep>(s.steps[1].action);
  EXPECT_DOUBLE_EQ(mv.distance_m, 0.2);
  EXPECT_EQ(mv.profile, rig::kinematics::ProfileShape::kSCurve);
  ASSERT_EQ(s.limits.size(), 2u);
  EXPECT_EQ(s.limits[0].algorithm, "hikz");
  EXPECT_FALSE(s.limits[0].min.has_value());
  EXPECT_DOUBLE_EQ(*s.limits[0].max, 0.15);
  EXPECT_EQ(s.limits[1].algorithm, "*");
  // 2026-07-01 is day 182 of 365: 2026 + 181/365.
  EXPECT_NEAR(s.site.decimal_year, 2026.0 + 181.0 / 365.0, 1e-12);
}

TEST(ScenarioLoader, ConvertsDegreesAndMillimetresToSi) {
  const LoadResult r = load(R"(tables:
  rotary: {max_rate_dps: 90}
  shaker: {stroke_limit_mm: 40}
  tilt: {}
mount: {on: rotary, yaw_deg: 90, table_heading_deg: 45}
steps:
  - rest: {duration_s: 2}
  - turn: {angle_deg: 180, rate_dps: 30, accel_dps2: 60}
)");
  ASSERT_TRUE(r.ok()) << all_messages(r);
  const Scenario& s = r.value();
  EXPECT_NEAR(s.tables.rotary.max_rate_radps, 90 * kRadPerDeg, 1e-12);
  EXPECT_NEAR(s.tables.shaker.stroke_limit_m, 0.040, 1e-12);
  EXPECT_NEAR(s.mount.rpy_rad.z(), 90 * kRadPerDeg, 1e-12);
  EXPECT_NEAR(s.mount.table_heading_rad, 45 * kRadPerDeg, 1e-12);
  const auto& tu = std::get<rig::scenario::TurnStep>(s.steps[1].action);
  EXPECT_NEAR(tu.angle_rad, std::numbers::pi, 1e-12);
  EXPECT_NEAR(tu.rate_radps, 30 * kRadPerDeg, 1e-12);
  // Defaults the struct gives stay when the keys are absent.
  EXPECT_EQ(s.algorithms.size(), 5u);
  EXPECT_EQ(s.repetitions, 1);
  EXPECT_EQ(s.name, "test");  // the file's stem
}

TEST(ScenarioLoader, ReadsReferencesAndImuErrors) {
  const LoadResult r = load(std::string(kHeader) + R"(imu:
  errors:
    gyro: {noise_density_dps_rthz: 0.02, scale_factor_percent: 1}
    accel: {noise_density_mg_rthz: 0.3, turn_on_bias_mg: 5}
    mag_hard_iron_uT: [10, -5, 2]
    mag_soft_iron: [[1.1, 0, 0], [0, 0.9, 0], [0, 0, 1]]
    mag_residual_hard_iron_uT: 0.25
    mag_residual_soft_iron_percent: 2
steps:
  - rest: {duration_s: 2}
references:
  - {source: "thesis Table 4.1", algorithm: ikz, metric: final_position_error, value: 0.5, unit: m}
)");
  ASSERT_TRUE(r.ok()) << all_messages(r);
  const Scenario& s = r.value();
  EXPECT_NEAR(s.imu.errors.gyro.noise_density, 0.02 * kRadPerDeg, 1e-15);
  EXPECT_NEAR(s.imu.errors.gyro.scale_factor_sigma, 0.01, 1e-15);
  EXPECT_NEAR(s.imu.errors.accel.noise_density, 0.3e-3 * 9.80665, 1e-15);
  EXPECT_NEAR(s.imu.errors.accel.turn_on_bias_sigma, 5e-3 * 9.80665, 1e-15);
  EXPECT_NEAR(s.imu.errors.mag_hard_iron_T.y(), -5e-6, 1e-18);
  EXPECT_DOUBLE_EQ(s.imu.errors.mag_soft_iron(1, 1), 0.9);
  EXPECT_NEAR(s.imu.errors.mag_residual_hard_iron_sigma_T, 0.25e-6, 1e-18);
  EXPECT_NEAR(s.imu.errors.mag_residual_soft_iron_sigma, 0.02, 1e-15);
  ASSERT_EQ(s.references.size(), 1u);
  EXPECT_EQ(s.references[0].source, "thesis Table 4.1");
  EXPECT_EQ(s.references[0].unit, "m");
}

// ---------------------------------------------------------------- schema errors

TEST(ScenarioLoader, UnknownKeySuggestsTheClosestKnownKey) {
  const LoadResult r = load(linear_with_steps("  - rest: {duraton_s: 3}\n"));
  // Line 7: "  - rest: {duraton_s: 3}", the key starts in column 12.
  expect_at(r, "unknown key 'duraton_s'", 7, 12);
  EXPECT_NE(find(r, "did you mean 'duration_s'?"), nullptr) << all_messages(r);
}

TEST(ScenarioLoader, UnknownTopLevelKeyAndStepTypeSuggest) {
  const LoadResult r =
      load(std::string(kHeader) + "stepz: []\nsteps:\n  - rest: {duration_s: 3}\n  - mvoe: {}\n");
  expect_at(r, "unknown key 'stepz'", 5, 1);
  EXPECT_NE(find(r, "did you mean 'steps'?"), nullptr);
  expect_at(r, "unknown step type 'mvoe'", 8, 5);
  EXPECT_NE(find(r, "did you mean 'move'?"), nullptr);
}

TEST(ScenarioLoader, NoSuggestionForAWordFarFromEveryKey) {
  const LoadResult r =
      load(std::string(kHeader) + "xylophone: 1\nsteps:\n  - rest: {duration_s: 3}\n");
  const Diagnostic* d = find(r, "unknown key 'xylophone'");
  ASSERT_NE(d, nullptr);
  EXPECT_EQ(d->message.find("did you mean"), std::string::npos) << d->message;
  EXPECT_NE(d->message.find("allowed:"), std::string::npos);
}

TEST(ScenarioLoader, WrongTypeIsReportedAtTheValue) {
  const std::string text =
      linear_with_steps("  - move: {distance_m: far}\n  - move: {distance_m: \"0.1\"}\n");
  const LoadResult r = load(text);
  expect_at(r, "distance_m must be a number, found 'far'", 7, 24);
  expect_at(r, "distance_m must be a number, found '0.1'", at(text, "\"0.1\""));
}

TEST(ScenarioLoader, MissingRequiredKeysAreNamed) {
  const LoadResult r = load("schema_version: 1\nsteps:\n  - rest: {duration_s: 3}\n");
  expect_at(r, "needs the key 'tables'", 1, 1);
  const LoadResult r2 = load(linear_with_steps("  - move: {axis: x}\n"));
  expect_at(r2, "needs the key 'distance_m'", 7, 11);
}

TEST(ScenarioLoader, DuplicateKeysAreRejected) {
  const LoadResult r =
      load(std::string(kHeader) + "seed: 1\nseed: 2\nsteps:\n  - rest: {duration_s: 3}\n");
  expect_at(r, "duplicate key 'seed'", 6, 1);
}

TEST(ScenarioLoader, NanInfAndHugeNumbersAreRejected) {
  const std::string text = linear_with_steps(
      "  - move: {distance_m: .nan}\n  - move: {distance_m: -.inf}\n  - move: {distance_m: 1e400}\n"
      "  - move: {distance_m: 1e300}\n");
  const LoadResult r = load(text);
  expect_at(r, "finite number, found '.nan'", at(text, ".nan"));
  expect_at(r, "finite number, found '-.inf'", at(text, "-.inf"));
  expect_at(r, "distance_m = 1e400 is too large", at(text, "1e400"));
  expect_at(r, "distance_m = 1e300 is too large", at(text, "1e300"));
}

TEST(ScenarioLoader, SyntaxErrorsCarryTheParserPosition) {
  const LoadResult r = load("tables: {linear: {}\nsteps: [\n");
  ASSERT_FALSE(r.ok());
  const Diagnostic& d = r.errors().front();
  EXPECT_NE(d.message.find("YAML syntax error"), std::string::npos) << d.message;
  EXPECT_GE(d.line, 1);
  EXPECT_GE(d.column, 1);
}

TEST(ScenarioLoader, EmptyFileIsAnError) {
  const LoadResult r = load("# nothing here\n");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(find(r, "empty"), nullptr) << all_messages(r);
}

TEST(ScenarioLoader, DiagnosticPrintsLikeACompiler) {
  Diagnostic d;
  d.file = "a.yaml";
  d.line = 3;
  d.column = 7;
  d.message = "bad";
  EXPECT_EQ(d.to_string(), "a.yaml:3:7: error: bad");
  d.line = 0;
  EXPECT_EQ(d.to_string(), "a.yaml: error: bad");
}

TEST(ScenarioLoader, EditDistanceCountsSingleEdits) {
  EXPECT_EQ(rig::scenario::edit_distance("duration_s", "duration_s"), 0u);
  EXPECT_EQ(rig::scenario::edit_distance("duraton_s", "duration_s"), 1u);
  EXPECT_EQ(rig::scenario::edit_distance("kitten", "sitting"), 3u);
  EXPECT_EQ(rig::scenario::edit_distance("", "abc"), 3u);
}

// ---------------------------------------------------------------- tables and travel

TEST(ScenarioLoader, SpeedAndAccelerationAboveTheTableLimitsAreRejected) {
  const std::string text =
      linear_with_steps("  - move: {distance_m: 0.1, speed_mps: 0.5, accel_mps2: 3}\n");
  const LoadResult r = load(text);
  expect_at(r, "speed_mps = 0.5 is out of range (allowed: 0 < speed_mps <= 0.2", at(text, "0.5"));
  expect_at(r, "accel_mps2 = 3 is out of range (allowed: 0 < accel_mps2 <= 1", at(text, "3}", 2));
}

TEST(ScenarioLoader, CumulativeLinearTravelBeyondTheRailIsRejectedAtTheStep) {
  // GIVEN a rail of +-0.3 m and three +0.15 m moves: the third ends at 0.45 m
  const LoadResult r = load(linear_with_steps(
      "  - move: {distance_m: 0.15}\n  - move: {distance_m: 0.15}\n  - label: too far\n"
      "    move: {distance_m: 0.15}\n"));
  // THEN the third move is reported at its distance (line 10: "    move: {distance_m: 0.15}"),
  // with where the axis was and where it would go
  expect_at(r, "step 4 ('too far') moves the linear table's x axis from 0.3 m to 0.45 m", 10, 24);
  EXPECT_EQ(r.errors().size(), 1u) << all_messages(r);
}

TEST(ScenarioLoader, MovesThatReturnStayWithinTravel) {
  const LoadResult r = load(linear_with_steps(
      "  - move: {distance_m: 0.3}\n  - move: {distance_m: -0.6}\n  - move: {distance_m: 0.3}\n"));
  EXPECT_TRUE(r.ok()) << all_messages(r);
}

TEST(ScenarioLoader, RotaryTravelAndRateAreChecked) {
  const std::string text = R"(tables:
  rotary: {max_angle_deg: 180, min_angle_deg: -180}
mount: {on: rotary}
steps:
  - rest: {duration_s: 3}
  - turn: {angle_deg: 90}
  - turn: {angle_deg: 120, rate_dps: 500}
)";
  const LoadResult r = load(text);
  expect_at(r, "turns the rotary table from 90 deg to 210 deg", at(text, "120"));
  expect_at(r, "rate_dps = 500 is out of range (allowed: 0 < rate_dps <= 180", at(text, "500"));
}

TEST(ScenarioLoader, StepNeedingAnAbsentTableIsRejected) {
  const LoadResult r = load(linear_with_steps(
      "  - turn: {angle_deg: 90}\n  - sine: {frequency_hz: 1, stroke_mm: 5, cycles: 2}\n"));
  expect_at(r, "a turn step needs the rotary table, which is not present", 7, 5);
  expect_at(r, "a sine step needs the shaker table", 8, 5);
}

TEST(ScenarioLoader, MountOnAnAbsentTableIsRejected) {
  const LoadResult r = load("tables:\n  shaker: {}\nsteps:\n  - rest: {duration_s: 3}\n");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(find(r, "mount.on is linear (the default) but tables has no linear table"), nullptr)
      << all_messages(r);
}

TEST(ScenarioLoader, MissingAxisOfTheLinearTableIsRejected) {
  const std::string text = linear_with_steps("  - move: {axis: z, distance_m: 0.1}\n");
  const LoadResult r = load(text);
  expect_at(r, "the linear table has no z axis", at(text, "z,"));
}

TEST(ScenarioLoader, ShakerStrokeAndStepRateLimitsAreChecked) {
  const std::string text = R"(tables:
  shaker: {stroke_limit_mm: 30}
mount: {on: shaker}
steps:
  - rest: {duration_s: 3}
  - sine: {frequency_hz: 2, stroke_mm: 40, cycles: 4}
  - sine: {frequency_hz: 20, stroke_mm: 25, cycles: 40}
  - sine: {frequency_hz: 1, stroke_mm: 10, cycles: 1, ramp_s: 0.6}
  - playback: {file: quake.csv, scale_to_stroke_mm: 35}
)";
  LoadOptions o;
  o.check_files = false;
  const LoadResult r = load(text, o);
  expect_at(r,
            "stroke_mm = 40 is out of range (allowed: 0 < stroke_mm <= 30, the limit of "
            "tables.shaker.stroke_limit_mm)",
            at(text, "40,"));
  // 20 Hz x 25 mm: peak pi x 20 x 0.025 = 1.571 m/s; x 3200 microsteps / 0.04 m = 125664 /s.
  expect_at(r, "needs 125664 microsteps/s, above tables.shaker.stepper.max_step_rate_hz 40000",
            at(text, "20,"));
  expect_at(r, "the ramps (2 x ramp_s = 1.2 s) are longer than the sine", at(text, "0.6"));
  expect_at(r, "scale_to_stroke_mm = 35 is out of range", at(text, "35"));
}

TEST(ScenarioLoader, TiltBeyondTheStageIsRejected) {
  const LoadResult r = load(R"(tables:
  tilt: {max_tilt_deg: 30}
mount: {on: tilt}
steps:
  - rest: {duration_s: 3}
  - tilt: {pitch_deg: 40}
  - tilt: {roll_deg: 25, pitch_deg: 25}
)");
  expect_at(r, "pitch_deg = 40 is out of range (allowed: -30 <= pitch_deg <= 30", 6, 23);
  // Both 25 deg: the plate is tilted acos(cos^2 25 deg) = 34.775 deg from level.
  expect_at(r, "tilts the stage by 34.7754 deg", 7, 11);
}

TEST(ScenarioLoader, PlaybackFileResolvesAgainstTheScenarioFolder) {
  // GIVEN a scenario in a folder with a record beside it
  const fs::path dir = fs::temp_directory_path() / ("rig_loader_" + std::to_string(getpid()));
  fs::create_directories(dir / "records");
  std::ofstream(dir / "records" / "quake.csv") << "time_s,acc_g\n0,0\n0.01,0.1\n0.02,0\n";
  const std::string text = R"(tables: {shaker: {}}
mount: {on: shaker}
steps:
  - rest: {duration_s: 3}
  - playback: {file: records/quake.csv, column: acc_g}
  - playback: {file: records/missing.csv}
)";
  std::ofstream(dir / "s.yaml") << text;
  // WHEN it is loaded from another working folder
  const LoadResult r = load_scenario_file(dir / "s.yaml");
  // THEN the present record resolves beside the scenario and the missing one is reported
  const Diagnostic* d = find(r, "cannot read the record 'records/missing.csv'");
  ASSERT_NE(d, nullptr) << all_messages(r);
  EXPECT_EQ(d->kind, ErrorKind::kSystemFailure);
  EXPECT_EQ(d->line, 6);
  EXPECT_EQ(d->column, 22);
  EXPECT_EQ(r.errors().size(), 1u) << all_messages(r);
  fs::remove(dir / "records" / "quake.csv");
  std::ofstream(dir / "records" / "missing.csv") << "t,a\n0,0\n1,0\n";
  std::ofstream(dir / "records" / "quake.csv") << "t,a\n0,0\n2,0\n";
  const LoadResult ok = load_scenario_file(dir / "s.yaml");
  ASSERT_TRUE(ok.ok()) << all_messages(ok);
  const auto& pb = std::get<rig::scenario::PlaybackStep>(ok.value().steps[1].action);
  EXPECT_EQ(fs::path(pb.file), (dir / "records" / "quake.csv").lexically_normal());
  EXPECT_EQ(pb.column, "acc_g");
  // 3 s rest + two records of 2 s and 1 s.
  EXPECT_NEAR(rig::scenario::nominal_duration_s(ok.value()), 6.0, 1e-9);
  fs::remove_all(dir);
}

// ---------------------------------------------------------------- IMU

TEST(ScenarioLoader, ImuSettingsTheMpu9250LacksAreRejected) {
  const LoadResult r = load(std::string(kHeader) + R"(imu:
  accel_range_g: 6
  gyro_range_dps: 300
  dlpf_config: 8
  mag_rate_hz: 50
steps:
  - rest: {duration_s: 3}
)");
  expect_at(r, "no accel range of 6 g (allowed: 2, 4, 8, 16)", 6, 18);
  expect_at(r, "no gyro range of 300 dps (allowed: 250, 500, 1000, 2000)", 7, 19);
  expect_at(r, "dlpf_config = 8 is out of range (allowed: 0 <= dlpf_config <= 7)", 8, 16);
  expect_at(r, "no continuous rate of 50 Hz", 9, 16);
}

TEST(ScenarioLoader, SampleRatesMustComeFromTheDivider) {
  // 1 kHz / (1 + SMPLRT_DIV): 333.33 and 300 are not reachable, 200 and 125 are.
  const LoadResult bad =
      load(std::string(kHeader) + "imu: {rate_hz: 300}\nsteps:\n  - rest: {duration_s: 3}\n");
  expect_at(bad, "cannot output rate_hz 300", 5, 16);
  for (const char* rate : {"200", "125", "1000", "3.90625"}) {
    const LoadResult ok = load(std::string(kHeader) + "imu: {rate_hz: " + rate +
                               "}\nsteps:\n  - rest: {duration_s: 3}\n");
    EXPECT_TRUE(ok.ok()) << rate << "\n" << all_messages(ok);
  }
  // DLPF_CFG 0 and 7 bypass the divider: the gyro runs at 8 kHz.
  const std::string text =
      std::string(kHeader) +
      "imu: {dlpf_config: 7, rate_hz: 500}\nsteps:\n  - rest: {duration_s: 3}\n";
  expect_at(load(text), "outputs 8000 Hz and ignores its rate divider", at(text, "500"));
}

// ---------------------------------------------------------------- algorithms and judging

TEST(ScenarioLoader, UnknownAlgorithmIsRejectedWithASuggestion) {
  const LoadResult r = load(linear_with_steps("") + "algorithms: [ikz, hikx]\n");
  // Line 7: "algorithms: [ikz, hikx]"
  expect_at(r, "unknown algorithm 'hikx'; did you mean 'hikz'?", 7, 19);
}

TEST(ScenarioLoader, MetricLimitWithMinAboveMaxIsRejected) {
  const std::string text =
      linear_with_steps("") + "metrics:\n  - {name: position_rmse, min: 0.5, max: 0.1}\n";
  expect_at(load(text), "min 0.5 is greater than max 0.1", at(text, "0.5"));
}

TEST(ScenarioLoader, MetricLimitForAnAlgorithmNotRunIsRejected) {
  const std::string text =
      linear_with_steps("") +
      "algorithms: [ikz]\nmetrics:\n  - {name: position_rmse, algorithm: hikz, max: 1}\n";
  expect_at(load(text), "algorithm 'hikz' is not run by this scenario", at(text, "hikz"));
}

TEST(ScenarioLoader, RepetitionsBelowOneAreRejected) {
  const LoadResult r = load(linear_with_steps("") + "repetitions: 0\n");
  expect_at(r, "repetitions = 0 is out of range (allowed: 1 <= repetitions", 7, 14);
  const LoadResult r2 = load(linear_with_steps("") + "repetitions: 2.5\n");
  expect_at(r2, "repetitions must be a whole number", 7, 14);
}

// ---------------------------------------------------------------- the opening rest

TEST(ScenarioLoader, FirstStepMustBeARest) {
  const LoadResult r = load(std::string(kHeader) + "steps:\n  - move: {distance_m: 0.1}\n");
  expect_at(r, "the first step must be a rest of at least 1 s (found move)", 6, 5);
}

TEST(ScenarioLoader, OpeningRestMustLastOneSecond) {
  const LoadResult r = load(std::string(kHeader) + "steps:\n  - rest: {duration_s: 0.5}\n");
  expect_at(r, "the first step must be a rest of at least 1 s (duration_s 0.5)", 6, 24);
  EXPECT_TRUE(load(std::string(kHeader) + "steps:\n  - rest: {duration_s: 1}\n").ok());
}

// ---------------------------------------------------------------- hostile input

TEST(ScenarioLoader, AliasesAreRejectedNotExpanded) {
  // A "billion laughs" document: each alias would multiply the one before.
  const LoadResult r = load(std::string(kHeader) + R"(steps:
  - rest: &r {duration_s: 3}
  - rest: *r
lol: &a [x, x, x, x, x, x, x, x, x]
lol2: &b [*a, *a, *a, *a, *a, *a, *a, *a, *a]
lol3: [*b, *b, *b, *b, *b, *b, *b, *b, *b]
)");
  expect_at(r, "YAML anchors (&r) are not supported", 6, 11);
  expect_at(r, "YAML aliases (*name) are not supported", 7, 11);
  for (const auto& d : r.errors()) {
    if (d.message.find("alias") != std::string::npos) {
      EXPECT_EQ(d.kind, ErrorKind::kNotSupported);
    }
  }
}

TEST(ScenarioLoader, DeepNestingIsRejectedWithoutACrash) {
  // 10000 nested flow lists, and 10000 nested block lists.
  const std::string flow = std::string(10000, '[') + std::string(10000, ']') + "\n";
  const LoadResult r = load(flow);
  ASSERT_FALSE(r.ok());
  expect_at(r, "nests deeper than 16 levels", 1, 17);
  EXPECT_EQ(r.errors().front().kind, ErrorKind::kNotSupported);

  std::string block;
  for (int i = 0; i < 10000; ++i) block += "- ";
  block += "x\n";
  const LoadResult r2 = load(block);
  ASSERT_FALSE(r2.ok());
  EXPECT_NE(find(r2, "nests deeper than"), nullptr) << all_messages(r2);
}

TEST(ScenarioLoader, DocumentsLargerThanTheLimitAreRejected) {
  LoadOptions o;
  o.limits.max_bytes = 1000;
  const std::string big = linear_with_steps("") + "# " + std::string(2000, 'x') + "\n";
  const LoadResult r = load(big, o);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(find(r, "more than the limit of 1000 bytes"), nullptr) << all_messages(r);
}

TEST(ScenarioLoader, TooManyStepsAreRejected) {
  LoadOptions o;
  o.limits.max_steps = 3;
  std::string steps;
  for (int i = 0; i < 4; ++i) steps += "  - rest: {duration_s: 1}\n";
  const LoadResult r = load(std::string(kHeader) + "steps:\n" + steps, o);
  expect_at(r, "more than the limit of 3", 6, 3);
}

TEST(ScenarioLoader, MoreThanOneDocumentIsRejected) {
  const LoadResult r = load(linear_with_steps("") + "---\nseed: 2\n");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(find(r, "more than one YAML document"), nullptr) << all_messages(r);
}

TEST(ScenarioLoader, MissingFileIsASystemFailure) {
  const LoadResult r = load_scenario_file("/nonexistent/scenario.yaml");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.errors().front().kind, ErrorKind::kSystemFailure);
  EXPECT_EQ(r.errors().front().file, "/nonexistent/scenario.yaml");
}
