#include "protocols/messages.h"

#include <gtest/gtest.h>

using namespace protocols;

namespace {
template <typename P, typename D>
void round_trip(const P& p, D decode, std::size_t expected_len, bool fixed_length = true) {
  const Frame f = make_frame(p, 77);
  EXPECT_EQ(f.payload.size(), expected_len);
  const auto bytes = encode_frame(f);
  FrameDecoder d;
  const auto got = d.push(bytes);
  ASSERT_EQ(got.size(), 1u);
  const auto back = decode(got[0]);
  ASSERT_TRUE(back.has_value());
  EXPECT_EQ(*back, p);
  // a frame of another length is refused, not misread
  if (!fixed_length) return;  // HELLO's name has a variable length
  Frame shorter = f;
  shorter.payload.pop_back();
  EXPECT_FALSE(decode(shorter).has_value());
}
}  // namespace

TEST(Messages, EveryPayloadRoundTripsWithItsSpecifiedLength) {
  round_trip(HelloPayload{0x0102, RIG_DEVICE_TABLE, 1, 4, 2, 0x5A5A, 16000000, 63, "table_ctrl"},
             decode_hello, 13 + 10, false);
  round_trip(AckPayload{255, RIG_CODE_SOFT_LIMIT, 0, 0, 65535}, decode_ack, 6);
  round_trip(StatusPayload{0xFFFFFFFFu,
                           RIG_STATE_ALARM,
                           RIG_CODE_ALARM_DEADMAN,
                           0x0A,
                           0x11,
                           {{{INT32_MIN, -27000}, {INT32_MAX, 27000}}}},
             decode_status, 24);
  round_trip(EventPayload{1, RIG_EVENT_ABORTED, 1, 200, RIG_CODE_ALARM_ESTOP, -5, 0xFFFFFFFFu},
             decode_event, 16);
  round_trip(ClockPayload{0x80000001u}, decode_clock, 4);
  ImuSamplePayload imu{0xDEADBEEFu, 4321, {}};
  for (std::size_t i = 0; i < 14; ++i) imu.regs[i] = static_cast<std::uint8_t>(i * 19);
  round_trip(imu, decode_imu_sample, 20);
  round_trip(MagSamplePayload{12, {0xFF, 0x7F, 0x00, 0x80, 0x34, 0x12, 0x18}}, decode_mag_sample,
             11);
  round_trip(ImuConfigPayload{3, 3, 6, 1, 6, 14, {1, 2, 255}, 0x71, 0x48}, decode_imu_config, 11);
}

TEST(Messages, FieldsAreLittleEndianAtTheirSpecifiedOffsets) {
  const auto p = encode_payload(EventPayload{0x04030201u, 9, 1, 3, 4, 0x08070605, 0x0C0B0A09u});
  const std::vector<std::uint8_t> want{1, 2, 3, 4, 9, 1, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12};
  EXPECT_EQ(p, want);
  const auto h = encode_payload(HelloPayload{0x0100, 1, 2, 3, 4, 0xBBAA, 0x000F4240u, 64, "t"});
  const std::vector<std::uint8_t> hw{0x00, 0x01, 1,    2,    3,    4,  0xAA,
                                     0xBB, 0x40, 0x42, 0x0F, 0x00, 64, 't'};
  EXPECT_EQ(h, hw);
  EXPECT_EQ(protocol_version_string(0x0103), "1.3");
}
