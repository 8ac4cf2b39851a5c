#include "protocols/line_window.h"

#include <gtest/gtest.h>

#include "protocols/command_line.h"

using namespace protocols;

namespace {
/// A device for the window: parses each line, applies the sequencer, answers ACK OK.
struct Device {
  DeviceSequencer seq;
  int executed = 0;
  AckPayload feed(const std::string& text) {
    const auto p = parse_line(text);
    const auto d = seq.on_line(p);
    if (d.disposition == LineDisposition::kExecute) {
      ++executed;
      seq.remember_ack(RIG_CODE_OK, 0);
    }
    return AckPayload{p.seq.value_or(0), d.code, d.next_expected_seq, 0, 0};
  }
};
LineWindowSettings settings(std::size_t rx = 64) {
  LineWindowSettings s;
  s.rx_buffer_bytes = rx;
  return s;
}
}  // namespace

TEST(LineWindow, KeepsTheLinesInFlightWithinTheReceiveBuffer) {
  // GIVEN a 200-byte receive buffer and PDATA lines of 16 samples (81 bytes each)
  LineWindow w(settings(200));
  const std::vector<std::int16_t> samples(16, -1234);
  for (int i = 0; i < 10; ++i) w.queue_pdata(i * 16, samples);
  const auto first = w.to_send(0.0);
  std::size_t bytes = 0;
  for (const auto& l : first) bytes += l.size();
  EXPECT_LE(bytes, 200u);
  EXPECT_EQ(first.size(), 2u);  // several PDATA in flight, as many as fit
  // an ACK frees room for the next
  Device dev;
  dev.seq.on_line(parse_line(encode_line(255, "HELLO")));
  const auto done = w.on_ack(dev.feed(first[0]), 0.001);
  ASSERT_EQ(done.size(), 1u);
  EXPECT_EQ(done[0].ack.code, RIG_CODE_OK);
  EXPECT_EQ(w.to_send(0.001).size(), 1u);
}

TEST(LineWindow, ALostAckIsRecoveredByTimeoutWithoutExecutingTheLineTwice) {
  LineWindow w(settings());
  Device dev;
  dev.seq.on_line(parse_line(encode_line(255, "HELLO")));
  w.reset(0);
  w.queue("MOVE", std::vector<std::int32_t>{0, 1000, 100, 100});
  const auto l = w.to_send(0.0);
  ASSERT_EQ(l.size(), 1u);
  dev.feed(l[0]);                        // executed, but its ACK is lost
  EXPECT_TRUE(w.to_send(0.05).empty());  // not yet timed out
  const double timeout = 0.1 + static_cast<double>(l[0].size()) * 10.0 / RIG_BAUD;
  const auto again = w.to_send(timeout + 1e-6);
  ASSERT_EQ(again.size(), 1u);
  EXPECT_EQ(again[0], l[0]);
  const auto done = w.on_ack(dev.feed(again[0]), timeout + 0.002);
  ASSERT_EQ(done.size(), 1u);
  EXPECT_EQ(done[0].transmissions, 2);
  EXPECT_EQ(dev.executed, 1);  // the MOVE once
  EXPECT_EQ(w.stats().retransmissions, 1u);
  EXPECT_TRUE(w.idle());
}

TEST(LineWindow, ACorruptedLineIsSentAgainWithTheLinesBehindItAndEachRunsOnce) {
  LineWindow w(settings(200));
  Device dev;
  dev.seq.on_line(parse_line(encode_line(9, "HELLO")));
  w.reset(10);
  for (int i = 0; i < 4; ++i) w.queue("STOP", std::vector<std::int32_t>{i});
  auto lines = w.to_send(0.0);
  ASSERT_EQ(lines.size(), 4u);
  lines[1][3] ^= 0x01;  // corrupted on the wire
  std::vector<LineCompletion> done;
  double t = 0.001;
  for (const auto& l : lines) {
    auto d = w.on_ack(dev.feed(l), t);
    done.insert(done.end(), d.begin(), d.end());
    t += 0.001;
  }
  // the first one is done; the CRC NAK asked for lines 11.. again
  for (int round = 0; round < 3 && !w.idle(); ++round) {
    for (const auto& l : w.to_send(t)) {
      auto d = w.on_ack(dev.feed(l), t);
      done.insert(done.end(), d.begin(), d.end());
      t += 0.001;
    }
  }
  EXPECT_TRUE(w.idle());
  ASSERT_EQ(done.size(), 4u);
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(done[i].seq, 10 + i);
    EXPECT_EQ(done[i].ack.code, RIG_CODE_OK);
  }
  EXPECT_EQ(dev.executed, 4);
  EXPECT_GE(w.stats().naks, 1u);
}

TEST(LineWindow, DeclaresTheLinkLostAfterFiveRetries) {
  LineWindow w(settings());
  w.queue("STATUS");
  double t = 0.0;
  int writes = 0;
  for (int i = 0; i < 20 && !w.lost(); ++i, t += 0.2)
    writes += static_cast<int>(w.to_send(t).size());
  EXPECT_TRUE(w.lost());
  EXPECT_EQ(writes, 6);  // the first transmission and 5 retries
  ASSERT_TRUE(w.lost_line().has_value());
  EXPECT_NE(w.lost_line()->find("STATUS"), std::string::npos);
}

TEST(LineWindow, ALaterAckImpliesTheEarlierLinesWhoseAcksWereLost) {
  LineWindow w(settings(200));
  Device dev;
  dev.seq.on_line(parse_line(encode_line(255, "HELLO")));
  w.reset(0);
  w.queue("STOP", std::vector<std::int32_t>{0});
  w.queue("STOP", std::vector<std::int32_t>{1});
  const auto l = w.to_send(0.0);
  dev.feed(l[0]);  // ACK lost
  const auto done = w.on_ack(dev.feed(l[1]), 0.002);
  ASSERT_EQ(done.size(), 2u);
  EXPECT_TRUE(done[0].implied);
  EXPECT_FALSE(done[1].implied);
}
