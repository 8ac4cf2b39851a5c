// Link-layer rules of the table controller firmware, run in simavr: handshake, ACK/seq,
// duplicates, CRC errors, overlong lines.
#include <gtest/gtest.h>

#include "firmware/table_device.h"

namespace rig_test {
namespace {

TEST(FirmwareTableLink, HelloReportsVersionsAndResetsTheFrameCounter) {
  TableDevice dev;
  dev.seq = 42;
  const std::size_t from = dev.sim.frames().size();
  const Ack ack = dev.command("HELLO 256");
  EXPECT_EQ(ack.code, RIG_CODE_OK);
  EXPECT_EQ(ack.next_expected, 43);
  const auto h = dev.sim.wait_frame(RIG_FRAME_HELLO, from, 5000);
  ASSERT_TRUE(h.has_value());
  const Frame& f = dev.sim.frames()[*h];
  EXPECT_EQ(dev.sim.frames()[ack.index].seq, 0)
      << "HELLO resets the frame counter: its ACK is frame 0";
  EXPECT_EQ(f.seq, 1);
  const auto hello = protocols::decode_hello(f);  // its 13 fixed bytes, a name of up to 16
  ASSERT_TRUE(hello.has_value()) << f.payload.size() << " bytes";
  EXPECT_EQ(hello->protocol_version, RIG_PROTOCOL_VERSION);
  EXPECT_EQ(hello->device_kind, RIG_DEVICE_TABLE);
  EXPECT_EQ(hello->fw_major, 1);  // firmware 1.x
  EXPECT_EQ(hello->fw_minor, 2);  // 1.2: the scheduled start
  EXPECT_EQ(hello->clock_hz, RIG_DEVICE_CLOCK_HZ);
  EXPECT_EQ(hello->rx_buffer_bytes, 128);  // receive buffer
  EXPECT_EQ(hello->name, "table_controller");
  EXPECT_EQ(f.payload.size(), 13u + hello->name.size()) << "the name ends the payload";
  EXPECT_EQ(dev.sim.stray_bytes(), 0u);
}

TEST(FirmwareTableLink, HelloWithANewerMinorOrOtherMajorIsRefused) {
  TableDevice dev;
  EXPECT_EQ(dev.command("HELLO " + std::to_string((1 << 8) | 1)).code, RIG_CODE_VERSION);
  EXPECT_EQ(dev.command("HELLO " + std::to_string(2 << 8)).code, RIG_CODE_VERSION);
  EXPECT_EQ(dev.command("HELLO 256").code, RIG_CODE_OK);
}

TEST(FirmwareTableLink, SequenceDuplicateAndCrcRules) {
  TableDevice dev;
  dev.hello();  // seq 0 -> expects 1
  // expected seq: executed
  const Ack a1 = dev.command("DEADMAN 500");  // seq 1
  EXPECT_EQ(a1.code, RIG_CODE_OK);
  EXPECT_EQ(a1.next_expected, 2);
  // a repeat of the last one: same ACK again, not executed again (an invalid value proves it:
  // re-executing "DEADMAN 500" would give OK too, so repeat a refused line instead)
  const Ack bad = dev.command("DEADMAN 70000");  // seq 2: RANGE
  EXPECT_EQ(bad.code, RIG_CODE_RANGE);
  std::size_t from = dev.sim.frames().size();
  dev.sim.send(command_line(2, "DEADMAN 500"));  // same seq, different body: a retransmission
  auto dup = dev.wait_ack(from);
  ASSERT_TRUE(dup);
  EXPECT_EQ(dup->seq, 2);
  EXPECT_EQ(dup->code, RIG_CODE_RANGE) << "a duplicate gets the stored ACK, it is not executed";
  EXPECT_EQ(dup->next_expected, 3);
  // a seq from elsewhere: SEQUENCE with the expected one
  from = dev.sim.frames().size();
  dev.sim.send(command_line(9, "STATUS"));
  auto wrong = dev.wait_ack(from);
  ASSERT_TRUE(wrong);
  EXPECT_EQ(wrong->code, RIG_CODE_SEQUENCE);
  EXPECT_EQ(wrong->next_expected, 3);
  // a corrupted CRC: not executed, ACK CRC
  from = dev.sim.frames().size();
  std::string line = command_line(3, "ENABLE 1");
  line[3] = 'X';  // "3 EXABLE..." with the old CRC
  dev.sim.send(line);
  auto crc = dev.wait_ack(from);
  ASSERT_TRUE(crc);
  EXPECT_EQ(crc->code, RIG_CODE_CRC);
  EXPECT_EQ(crc->next_expected, 3);
  // the retransmission goes through; an unknown verb is SYNTAX; exactly one ACK per line
  EXPECT_EQ(dev.command("ENABLE 1").code, RIG_CODE_OK);
  EXPECT_EQ(dev.command("FROBNICATE 1").code, RIG_CODE_SYNTAX);
  EXPECT_EQ(dev.command("MOVE 0 1").code, RIG_CODE_SYNTAX);
  dev.sim.run_for_us(5000);
  std::size_t acks = 0;
  for (const Frame& f : dev.sim.frames()) acks += f.type == RIG_FRAME_ACK;
  EXPECT_EQ(acks, 9u);  // HELLO, 2 DEADMAN, duplicate, SEQUENCE, CRC, ENABLE, 2 SYNTAX
  // frame counter: consecutive from the HELLO on
  const auto& frames = dev.sim.frames();
  for (std::size_t i = 1; i < frames.size(); ++i) EXPECT_EQ(frames[i].seq, frames[i - 1].seq + 1);
}

TEST(FirmwareTableLink, OverlongLineGetsOverflowAndTheNextLineWorks) {
  TableDevice dev;
  dev.hello();
  std::size_t from = dev.sim.frames().size();
  dev.sim.send("1 STATUS " + std::string(150, '1') + " *0000\n");
  auto ack = dev.wait_ack(from, 50000);
  ASSERT_TRUE(ack);
  EXPECT_EQ(ack->code, RIG_CODE_OVERFLOW);
  EXPECT_EQ(dev.command("STATUS").code, RIG_CODE_OK);
}

TEST(FirmwareTableLink, ClockAndStatus) {
  TableDevice dev;
  dev.hello();
  std::size_t from = dev.sim.frames().size();
  const double t0 = dev.sim.now_us();
  dev.command("CLOCK");
  auto c = dev.sim.wait_frame(RIG_FRAME_CLOCK, from, 5000);
  ASSERT_TRUE(c);
  const Frame& clock = dev.sim.frames()[*c];
  // device microseconds against the emulated cycle counter: Timer1 counts from boot
  const auto clock_payload = protocols::decode_clock(clock);
  ASSERT_TRUE(clock_payload.has_value());
  const double device_us = clock_payload->t_us;
  EXPECT_NEAR(device_us, t0, 2000.0 + (dev.sim.now_us() - t0));
  from = dev.sim.frames().size();
  dev.sim.send_byte(RIG_RT_STATUS);
  auto s = dev.sim.wait_frame(RIG_FRAME_STATUS, from, 2000);
  ASSERT_TRUE(s);
  const Frame& st = dev.sim.frames()[*s];
  const auto status = protocols::decode_status(st);  // 24 bytes
  ASSERT_TRUE(status.has_value()) << st.payload.size() << " bytes";
  EXPECT_EQ(status->state, RIG_STATE_IDLE);
  EXPECT_EQ(status->alarm_code, 0);
  EXPECT_EQ(status->switches, 0) << "all switches open";
}

}  // namespace
}  // namespace rig_test
