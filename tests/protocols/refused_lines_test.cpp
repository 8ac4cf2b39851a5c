// Lines the host's encoder refuses (found by the line_window fuzz target, tests/fuzz/): they are
// refused before they reach the device, and they leave the window's sequence as it was, so the
// next line is the one the device expects.
#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "protocols/command_line.h"
#include "protocols/line_window.h"
#include "tests/support/reliability_log.h"

namespace {

using namespace protocols;  // NOLINT(google-build-using-namespace)

TEST(RefusedLines, AnEmptyPdataBlockIsRefusedAsTheDeviceWouldRefuseIt) {
  // The device's parser refuses a PDATA line without samples (two spaces before the CRC)...
  const std::vector<std::int16_t> none;
  const std::string body = "5 PDATA 0  ";
  EXPECT_EQ(parse_line(body + "*" + line_crc_hex(body) + "\n").status, LineStatus::kSyntax);
  // ...so the host's encoder does not write one.
  EXPECT_THROW(encode_pdata_hex(none), std::invalid_argument);
  EXPECT_THROW(encode_pdata_line(5, 0, none), std::invalid_argument);
  LineWindow w;
  w.reset(5);
  EXPECT_THROW(w.queue_pdata(0, none), std::invalid_argument);
  EXPECT_TRUE(w.idle());
  rig_test::record_outcome("fuzz", "PDATA block with no samples (line_window target)", 1,
                           "refused by the encoder (std::invalid_argument), nothing queued",
                           !HasFailure());
}

TEST(RefusedLines, ARefusedLineTakesNoSeqSoTheNextLineIsTheOneTheDeviceExpects) {
  // GIVEN a device that has executed HELLO with seq 0 (it expects 1)
  DeviceSequencer device;
  device.on_line(parse_line(encode_line(0, "HELLO", std::array<std::int32_t, 1>{1})));
  LineWindow w;
  w.reset(1);
  // WHEN the host tries a line longer than RIG_MAX_LINE (8 arguments of 11 characters)
  std::array<std::int32_t, 8> wide{};
  wide.fill(std::numeric_limits<std::int32_t>::min());
  EXPECT_THROW(w.queue("MOVE", wide), std::invalid_argument);
  // THEN the window's next seq is still 1 and the next line is executed, not refused SEQUENCE
  EXPECT_EQ(w.next_seq(), 1);
  const std::uint8_t seq = w.queue("STOP", std::array<std::int32_t, 1>{0});
  EXPECT_EQ(seq, 1);
  const auto lines = w.to_send(0.0);
  ASSERT_EQ(lines.size(), 1u);
  const SequencerDecision d = device.on_line(parse_line(lines.front()));
  EXPECT_EQ(d.disposition, LineDisposition::kExecute);
  EXPECT_EQ(device.expected(), 2);
  rig_test::record_outcome(
      "fuzz", "line longer than RIG_MAX_LINE queued (line_window target)", 1,
      std::string("refused; next seq stays ") + std::to_string(w.next_seq() - 1) +
          ", the next line executes (" +
          (d.disposition == LineDisposition::kExecute ? "EXECUTE" : "not executed") + ")",
      !HasFailure());
}

}  // namespace
