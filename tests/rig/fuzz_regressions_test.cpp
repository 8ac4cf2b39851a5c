// The file-reader fuzz targets (tests/fuzz/) built with the normal compiler and run on their
// seeds and on every input that once failed (tests/fuzz/regressions/).
#define RIG_FUZZ_REPLAY
#include <gtest/gtest.h>

#include "tests/fuzz/fuzz_calibration.cpp"
#include "tests/fuzz/fuzz_log_format.cpp"
#include "tests/fuzz/fuzz_replay_csv.cpp"
#include "tests/fuzz/fuzz_scenario.cpp"
#include "tests/support/fuzz_replay.h"

TEST(FuzzRegressions, ScenarioInputsKeepTheirProperties) {
  rig_test::expect_fuzz_inputs_pass("scenario", rig_fuzz_scenario);
}
TEST(FuzzRegressions, LogFormatInputsKeepTheirProperties) {
  rig_test::expect_fuzz_inputs_pass("log_format", rig_fuzz_log_format);
}
TEST(FuzzRegressions, ReplayCsvInputsKeepTheirProperties) {
  rig_fuzz_init_replay_csv();
  rig_test::expect_fuzz_inputs_pass("replay_csv", rig_fuzz_replay_csv);
}
TEST(FuzzRegressions, CalibrationInputsKeepTheirProperties) {
  rig_fuzz_init_calibration();
  rig_test::expect_fuzz_inputs_pass("calibration", rig_fuzz_calibration);
}
