// The protocol fuzz targets (tests/fuzz/) built with the normal compiler and run on their seeds
// and on every input that once failed (tests/fuzz/regressions/), so that a fixed bug stays fixed
// in the ordinary test run, without clang or libFuzzer.
#define RIG_FUZZ_REPLAY
#include <gtest/gtest.h>

#include "tests/fuzz/fuzz_clock_sync.cpp"
#include "tests/fuzz/fuzz_command_line.cpp"
#include "tests/fuzz/fuzz_frame_decoder.cpp"
#include "tests/fuzz/fuzz_line_window.cpp"
#include "tests/support/fuzz_replay.h"

TEST(FuzzRegressions, CommandLineInputsKeepTheirProperties) {
  rig_test::expect_fuzz_inputs_pass("command_line", rig_fuzz_command_line);
}
TEST(FuzzRegressions, FrameDecoderInputsKeepTheirProperties) {
  rig_test::expect_fuzz_inputs_pass("frame_decoder", rig_fuzz_frame_decoder);
}
TEST(FuzzRegressions, ClockSyncInputsKeepTheirProperties) {
  rig_test::expect_fuzz_inputs_pass("clock_sync", rig_fuzz_clock_sync);
}
TEST(FuzzRegressions, LineWindowInputsKeepTheirProperties) {
  rig_test::expect_fuzz_inputs_pass("line_window", rig_fuzz_line_window);
}
