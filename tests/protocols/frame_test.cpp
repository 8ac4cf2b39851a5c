#include "protocols/frame.h"

#include <gtest/gtest.h>

#include <random>

#include "protocols/messages.h"

using namespace protocols;

namespace {
/// One frame of every type with payloads that use every byte position, SEQ from first_seq.
std::vector<Frame> corpus(std::uint16_t first_seq) {
  std::vector<Frame> out;
  std::uint16_t seq = first_seq;
  HelloPayload h{RIG_PROTOCOL_VERSION, RIG_DEVICE_IMU, 1, 2, 3, 0xBEEF, 1000000, 128,
                 "imu_streamer"};
  out.push_back(make_frame(h, seq++));
  out.push_back(make_frame(AckPayload{7, RIG_CODE_BUSY, 8, 0, 0x1234}, seq++));
  StatusPayload st{
      0xA5A5A5A5u, RIG_STATE_MOVING, RIG_CODE_OK, 0x05, 0x13, {{{-16000, 8000}, {0x7FFFFFFF, -1}}}};
  out.push_back(make_frame(st, seq++));
  out.push_back(make_frame(
      EventPayload{4000000000u, RIG_EVENT_MOTION_DONE, 1, 42, 0, -123456, 654321}, seq++));
  out.push_back(make_frame(ClockPayload{0xFFFFFFF0u}, seq++));
  ImuSamplePayload imu{123456, 65535, {}};
  for (int i = 0; i < 14; ++i)
    imu.regs[static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(0xA5 + i);
  out.push_back(make_frame(imu, seq++));
  out.push_back(make_frame(MagSamplePayload{99, {1, 2, 3, 0xA5, 5, 6, 0x10}}, seq++));
  out.push_back(
      make_frame(ImuConfigPayload{1, 1, 1, 1, 6, 16, {170, 171, 160}, 0x71, 0x48}, seq++));
  out.push_back(Frame{RIG_FRAME_LOG, seq++, std::vector<std::uint8_t>{'b', 'o', 'o', 't'}});
  out.push_back(
      Frame{RIG_FRAME_LOG, seq++, std::vector<std::uint8_t>(RIG_FRAME_MAX_PAYLOAD, 0xA5)});
  return out;
}

std::vector<std::uint8_t> stream_of(const std::vector<Frame>& fs) {
  std::vector<std::uint8_t> s;
  for (const auto& f : fs) {
    const auto b = encode_frame(f);
    s.insert(s.end(), b.begin(), b.end());
  }
  return s;
}
}  // namespace

TEST(FrameDecoder, DecodesACorpusFedOneByteAtATime) {
  const auto fs = corpus(65530);  // SEQ wraps inside the corpus
  const auto bytes = stream_of(fs);
  FrameDecoder d;
  std::vector<Frame> got;
  for (auto b : bytes) {
    auto out = d.push(std::span(&b, 1));
    got.insert(got.end(), out.begin(), out.end());
  }
  EXPECT_EQ(got, fs);
  EXPECT_EQ(d.stats().frames, fs.size());
  EXPECT_EQ(d.stats().lost, 0u);
  EXPECT_EQ(d.stats().crc_errors, 0u);
}

TEST(FrameDecoder, EverySingleBitErrorIsDetectedAndNoCorruptFrameIsDelivered) {
  // GIVEN a corpus with a trailing frame (so that the loss of the last one shows as a gap)
  const auto fs = corpus(100);
  const auto bytes = stream_of(fs);
  std::size_t flips = 0;
  for (std::size_t i = 0; i < bytes.size(); ++i) {
    for (int b = 0; b < 8; ++b) {
      auto bad = bytes;
      bad[i] = static_cast<std::uint8_t>(bad[i] ^ (1u << b));
      FrameDecoder d;
      d.expect_sequence(100);  // after HELLO the host knows the first SEQ
      const auto got = d.push(bad);
      ++flips;
      // THEN every delivered frame is one of the originals, unaltered, and exactly one is missing,
      // counted as lost (the one the flipped bit belongs to)
      for (const auto& g : got) {
        const auto k = static_cast<std::size_t>(static_cast<std::uint16_t>(g.seq - 100));
        ASSERT_LT(k, fs.size()) << "byte " << i << " bit " << b;
        ASSERT_EQ(g, fs[k]) << "corrupt frame delivered: byte " << i << " bit " << b;
      }
      const bool last = i >= bytes.size() - encode_frame(fs.back()).size();
      if (last) {
        EXPECT_EQ(got.size(), fs.size() - 1);
      } else {
        EXPECT_EQ(got.size(), fs.size() - 1) << "byte " << i << " bit " << b;
        EXPECT_EQ(d.stats().lost, 1u) << "byte " << i << " bit " << b;
      }
      EXPECT_GE(d.stats().crc_errors + d.stats().bad_length + d.stats().skipped_bytes, 1u);
    }
  }
  EXPECT_EQ(flips, bytes.size() * 8);
}

TEST(FrameDecoder, CountsEveryDroppedAndDuplicatedFrame) {
  // GIVEN a stream of 300 frames with random drops and repeats (SEQ wraps)
  std::mt19937 rng(7);
  std::vector<std::uint8_t> s;
  std::uint64_t dropped = 0, repeated = 0, sent = 0;
  std::uint16_t seq = 65400;
  std::vector<std::uint8_t> prev;
  for (int i = 0; i < 300; ++i, ++seq) {
    const auto f = encode_frame(make_frame(ClockPayload{static_cast<std::uint32_t>(i)}, seq));
    // never drop the last one: a loss shows when the next frame arrives
    if (i > 0 && i < 299 && rng() % 7 == 0) {
      ++dropped;
      continue;
    }
    s.insert(s.end(), f.begin(), f.end());
    ++sent;
    if (rng() % 9 == 0) {
      s.insert(s.end(), f.begin(), f.end());
      ++repeated;
    }
    if (!prev.empty() && rng() % 11 == 0) {  // an older frame repeated late
      s.insert(s.end(), prev.begin(), prev.end());
      ++repeated;
    }
    prev = f;
  }
  FrameDecoder d;
  const auto got = d.push(s);
  EXPECT_EQ(got.size(), sent);
  EXPECT_EQ(d.stats().lost, dropped);
  EXPECT_EQ(d.stats().duplicates, repeated);
  EXPECT_GT(dropped, 10u);
  EXPECT_GT(repeated, 10u);
}

TEST(FrameDecoder, ATapDeliversARepeatedSeqAndCountsOnFromIt) {
  // GIVEN frames 5, 6, 7, then the device's counter restarting at HELLO: 0, 1
  std::vector<std::uint8_t> s;
  for (const std::uint16_t seq : std::initializer_list<std::uint16_t>{5, 6, 7, 0, 1}) {
    const auto f = encode_frame(make_frame(ClockPayload{seq}, seq));
    s.insert(s.end(), f.begin(), f.end());
  }
  // THEN the host's decoder drops the restart as repeats, a tap keeps every frame as sent
  FrameDecoder host;
  EXPECT_EQ(host.push(s).size(), 3u);
  EXPECT_EQ(host.stats().duplicates, 2u);
  FrameDecoder tap(RepeatedSeq::kDeliver);
  const auto got = tap.push(s);
  ASSERT_EQ(got.size(), 5u);
  EXPECT_EQ(got[3].seq, 0u);
  EXPECT_EQ(got[4].seq, 1u);
  EXPECT_EQ(tap.stats().frames, 5u);
  EXPECT_EQ(tap.stats().duplicates, 1u) << "the restart, counted; 1 follows it";
  EXPECT_EQ(tap.stats().lost, 0u);
}

TEST(FrameDecoder, ResyncsOnAFrameHiddenBehindAFalseSyncAndSkipsGarbage) {
  const auto f = encode_frame(make_frame(ClockPayload{5}, 0));
  std::vector<std::uint8_t> s{0x00,           0x13, RIG_FRAME_SYNC, 61 /* LEN too long */,
                              RIG_FRAME_SYNC, 3};  // false syncs
  s.insert(s.end(), f.begin(), f.end());
  FrameDecoder d;
  const auto got = d.push(s);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(decode_clock(got[0])->t_us, 5u);
  EXPECT_EQ(d.stats().bad_length, 1u);
  EXPECT_GE(d.stats().crc_errors, 1u);
}

TEST(FrameEncoder, RefusesAPayloadLongerThanSixtyBytes) {
  EXPECT_THROW(encode_frame(RIG_FRAME_LOG, 0, std::vector<std::uint8_t>(61, 0)),
               std::invalid_argument);
}
