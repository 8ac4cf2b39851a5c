// Soak: an hour of the IMU streamer's output (500 Hz IMU_SAMPLE, 100 Hz MAG_SAMPLE, frames as
// the firmware frames them) with a byte-error rate of 1e-4, compressed in time, and every
// frame accounted for: delivered + counted missing = sent, and the frames missing are exactly
// the frames an error hit (none of them delivered). Once through the pure decoder
// (protocols::FrameDecoder, in random read sizes), once through the host's DeviceLink reading
// a pseudo-terminal written at full speed.
//
// CI runs 60 s of stream (decoder) and 20 s (pty); RIG_LONG_TESTS=1 runs the full hour of both.
#include <fcntl.h>
#include <fmt/core.h>
#include <gtest/gtest.h>
#include <pty.h>
#include <termios.h>
#include <unistd.h>

#include <boost/asio/io_context.hpp>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <random>
#include <set>
#include <thread>
#include <vector>

#include "protocols/frame.h"
#include "rig/serial/device_link.h"
#include "support/reliability_log.h"
#include "support/watchdog.h"

namespace {

bool long_tests() {
  const char* v = std::getenv("RIG_LONG_TESTS");
  return v && std::string(v) == "1";
}

/// The byte stream of `seconds` of streaming, with every frame's extent, and the errors.
struct Stream {
  std::vector<std::uint8_t> bytes;
  std::vector<std::size_t> frame_start;  ///< byte offset of frame k (SEQ = k mod 65536)
  std::vector<std::vector<std::uint8_t>> payloads;
  std::vector<bool> hit;  ///< frame k has at least one flipped bit
  std::size_t flipped_bytes = 0;
};

Stream make_stream(double seconds, double byte_error_rate, std::uint64_t seed) {
  Stream s;
  std::mt19937_64 rng(seed);
  const auto n_imu = static_cast<std::size_t>(std::llround(seconds * 500.0));
  s.bytes.reserve(n_imu * 27 + n_imu / 5 * 18 + 64);
  std::uint16_t seq = 0;
  auto add = [&](std::uint8_t type, std::vector<std::uint8_t> payload) {
    const auto f = protocols::encode_frame(type, seq++, payload);
    s.frame_start.push_back(s.bytes.size());
    s.bytes.insert(s.bytes.end(), f.begin(), f.end());
    s.payloads.push_back(std::move(payload));
  };
  for (std::size_t i = 0; i < n_imu; ++i) {
    const auto t_us =
        static_cast<std::uint32_t>(i * 2000u);  // wraps after 71.6 min, as the device's
    std::vector<std::uint8_t> p(20);
    for (int k = 0; k < 4; ++k)
      p[static_cast<std::size_t>(k)] = static_cast<std::uint8_t>(t_us >> (8 * k));
    p[4] = static_cast<std::uint8_t>(i), p[5] = static_cast<std::uint8_t>(i >> 8);
    for (std::size_t k = 6; k < 20; ++k)
      p[k] = static_cast<std::uint8_t>(rng());  // register noise: every value occurs
    add(RIG_FRAME_IMU_SAMPLE, std::move(p));
    if (i % 5 == 4) {
      std::vector<std::uint8_t> m(11);
      for (auto& b : m) b = static_cast<std::uint8_t>(rng());
      add(RIG_FRAME_MAG_SAMPLE, std::move(m));
    }
  }
  // one clean frame closes the stream, so that a hit on the last data frame is counted too
  const std::size_t clean_from = s.bytes.size();
  add(RIG_FRAME_CLOCK, {0, 0, 0, 0});
  s.hit.assign(s.payloads.size(), false);
  // errors: a geometric gap between flipped bytes (rate per byte), each one random bit
  std::geometric_distribution<std::size_t> gap(byte_error_rate);
  for (std::size_t pos = gap(rng); pos < clean_from; pos += 1 + gap(rng)) {
    s.bytes[pos] ^= static_cast<std::uint8_t>(1u << (rng() % 8));
    ++s.flipped_bytes;
    const auto it = std::upper_bound(s.frame_start.begin(), s.frame_start.end(), pos);
    s.hit[static_cast<std::size_t>(it - s.frame_start.begin() - 1)] = true;
  }
  return s;
}

struct Tally {
  std::uint64_t sent = 0, hit = 0, delivered = 0, delivered_intact = 0, delivered_damaged = 0,
                untouched_missing = 0;
};

/// Matches delivered frames to the sent ones by their place in the stream (SEQ wraps every
/// 65536 frames, so it is unwrapped against the last delivered index).
class Matcher {
 public:
  explicit Matcher(const Stream& s) : s_(s), seen_(s.payloads.size(), false) {}
  void deliver(const protocols::Frame& f) {
    std::size_t k = next_;
    while (k < s_.payloads.size() && static_cast<std::uint16_t>(k) != f.seq) ++k;
    if (k >= s_.payloads.size()) {
      ++t_.delivered_damaged;  // a frame that was never sent
      return;
    }
    ++t_.delivered;
    if (!s_.hit[k] && f.payload == s_.payloads[k])
      ++t_.delivered_intact;
    else
      ++t_.delivered_damaged;
    seen_[k] = true;
    next_ = k + 1;
  }
  Tally finish() const {
    Tally t = t_;
    t.sent = s_.payloads.size();
    for (std::size_t k = 0; k < s_.payloads.size(); ++k) {
      t.hit += s_.hit[k];
      if (!s_.hit[k] && !seen_[k]) ++t.untouched_missing;
    }
    return t;
  }

 private:
  const Stream& s_;
  std::vector<bool> seen_;
  std::size_t next_ = 0;
  Tally t_;
};

TEST(ImuStreamSoak, AnHourAtByteErrorRate1e4ThroughTheDecoderAccountsForEveryFrame) {
  rig_test::Watchdog wd(600);
  // GIVEN the stream of 60 s (CI) or 3600 s (RIG_LONG_TESTS=1) with 1e-4 of its bytes flipped
  const double seconds = long_tests() ? 3600.0 : 60.0;
  const Stream s = make_stream(seconds, 1e-4, 11);
  // WHEN the host's decoder takes it in reads of 1 to 512 bytes, as a serial port gives them
  const auto t0 = std::chrono::steady_clock::now();
  protocols::FrameDecoder dec;
  Matcher m(s);
  std::mt19937 rng(2);
  for (std::size_t pos = 0; pos < s.bytes.size();) {
    const std::size_t n = std::min<std::size_t>(1 + rng() % 512, s.bytes.size() - pos);
    for (const auto& f : dec.push(std::span(s.bytes).subspan(pos, n))) m.deliver(f);
    pos += n;
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const Tally t = m.finish();
  const auto& st = dec.stats();
  // THEN no damaged frame is delivered, every untouched frame is, and the missing ones are
  // counted: delivered + counted missing = sent, counted missing = frames hit by an error
  EXPECT_GT(s.flipped_bytes, static_cast<std::size_t>(seconds * 1.0));  // ~1.6 per second of stream
  EXPECT_EQ(t.delivered_damaged, 0u);
  EXPECT_EQ(t.untouched_missing, 0u);
  EXPECT_EQ(t.delivered, t.delivered_intact);
  EXPECT_EQ(st.frames, t.delivered);
  EXPECT_EQ(st.frames + st.lost, t.sent);
  EXPECT_EQ(st.lost, t.hit);
  EXPECT_EQ(st.duplicates, 0u);
  EXPECT_GT(st.crc_errors + st.bad_length, 0u);
  rig_test::record_outcome(
      "soak",
      fmt::format("{:.0f} s of 500 Hz IMU + 100 Hz mag frames, byte errors 1e-4 (decoder)",
                  seconds),
      1,
      fmt::format("{} frames sent = {} delivered + {} counted missing; {} bytes flipped hit {} "
                  "frames, all detected "
                  "({} CRC failures, {} bad lengths), 0 damaged delivered; {:.2f} s of CPU, "
                  "{:.0f}x real time",
                  t.sent, st.frames, st.lost, s.flipped_bytes, t.hit, st.crc_errors, st.bad_length,
                  wall, seconds / wall),
      !HasFailure());
}

TEST(ImuStreamSoak, ThePtyAtFullSpeedIntoTheHostLinkAccountsForEveryFrame) {
  rig_test::Watchdog wd(900);
  // GIVEN the stream of 20 s (CI) or an hour (RIG_LONG_TESTS=1), errors at 1e-4, written into a
  // pseudo-terminal as fast as it takes them
  const double seconds = long_tests() ? 3600.0 : 20.0;
  const Stream s = make_stream(seconds, 1e-4, 12);
  int master = -1, slave = -1;
  char name[256] = {};
  termios raw{};
  cfmakeraw(&raw);
  ASSERT_EQ(openpty(&master, &slave, name, &raw, nullptr), 0);
  boost::asio::io_context io;
  rig::serial::DeviceLink link(io, name, "imu", std::chrono::steady_clock::now());
  link.open();
  Matcher m(s);
  link.on_frame = [&](const protocols::Frame& f, double) { m.deliver(f); };
  const auto t0 = std::chrono::steady_clock::now();
  std::thread writer([&] {
    for (std::size_t pos = 0; pos < s.bytes.size();) {
      const ssize_t n =
          write(master, s.bytes.data() + pos, std::min<std::size_t>(4096, s.bytes.size() - pos));
      if (n > 0)
        pos += static_cast<std::size_t>(n);
      else
        std::this_thread::sleep_for(std::chrono::microseconds(100));
    }
  });
  // WHEN the host's link reads it (the last frame is a clean CLOCK, which the link keeps for
  // itself and which closes the count)
  const std::uint64_t expected = s.payloads.size();
  const bool done = link.run_until(
      [&] {
        const auto st = link.stats();
        return st.frames + st.lost >= expected;
      },
      link.now_s() + (long_tests() ? 800.0 : 60.0));
  writer.join();
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  link.close();
  close(master);
  close(slave);
  const Tally t = m.finish();
  const auto st = link.stats();
  // THEN as through the decoder alone: nothing damaged delivered, every missing frame counted
  ASSERT_TRUE(done) << "the link stalled after " << st.frames << " frames";
  EXPECT_EQ(t.delivered_damaged, 0u);
  EXPECT_EQ(t.untouched_missing, 1u);  // the closing CLOCK frame, delivered to the link itself
  EXPECT_EQ(st.frames + st.lost, expected);
  EXPECT_EQ(st.lost, t.hit);
  EXPECT_GT(st.crc_errors + st.bad_length, 0u);
  rig_test::record_outcome(
      "soak",
      fmt::format(
          "{:.0f} s of the IMU stream at byte errors 1e-4 through a pty at full speed (host link)",
          seconds),
      1,
      fmt::format("{} frames sent = {} delivered + {} counted missing (= {} frames hit), 0 damaged "
                  "delivered; {:.1f} s wall, "
                  "{:.0f}x real time",
                  expected, st.frames, st.lost, t.hit, wall, seconds / wall),
      !HasFailure());
}

}  // namespace
