// The raw capture (rig/serial/raw_capture.h): records read back whole; a torn tail (a crash
// inside a write) loses only the record being written; damage in the middle loses only the
// damaged record; the frames decode as the host decoded them.
#include "rig/serial/raw_capture.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <random>
#include <thread>

#include "protocols/frame.h"
#include "rig/run/rig_backend.h"
#include "support/reliability_log.h"

namespace fs = std::filesystem;
using rig::serial::RawCapture;
using rig::serial::RawCaptureSettings;
using rig::serial::RawCaptureStats;

namespace {

class RawCaptureFile : public ::testing::Test {
 protected:
  void SetUp() override {
    file_ = fs::temp_directory_path() /
            ("rig-capture-" + std::to_string(::getpid()) + "-" +
             ::testing::UnitTest::GetInstance()->current_test_info()->name() + ".rcap");
    fs::remove(file_);
  }
  void TearDown() override { fs::remove(file_); }
  /// 200 chunks of 1-3 IMU-sized frames, with a HELLO marker after chunk 100.
  std::vector<protocols::Frame> write_capture() {
    std::vector<protocols::Frame> sent;
    RawCapture cap(file_, R"({"role":"imu"})");
    std::mt19937 rng(4);
    std::uint16_t seq = 0;
    for (int c = 0; c < 200; ++c) {
      if (c == 100) cap.hello_sent(c * 0.01), seq = 0;
      std::vector<std::uint8_t> chunk;
      for (int k = 0; k < 1 + c % 3; ++k) {
        protocols::Frame f{RIG_FRAME_IMU_SAMPLE, seq++, std::vector<std::uint8_t>(20)};
        for (auto& b : f.payload) b = static_cast<std::uint8_t>(rng());
        const auto e = protocols::encode_frame(f);
        chunk.insert(chunk.end(), e.begin(), e.end());
        sent.push_back(f);
      }
      cap.received(c * 0.01, chunk);
    }
    return sent;
  }
  fs::path file_;
};

TEST_F(RawCaptureFile, ReadsBackEveryFrameInOrder) {
  const auto sent = write_capture();
  const auto c = rig::serial::read_raw_capture(file_);
  EXPECT_EQ(c.records.size(), 1u + 200u + 1u);  // start, chunks, HELLO
  EXPECT_EQ(c.torn_tail_bytes, 0u);
  protocols::FrameStats st;
  const auto frames = rig::serial::captured_frames(c, &st);
  ASSERT_EQ(frames.size(), sent.size());
  for (std::size_t i = 0; i < sent.size(); ++i) EXPECT_EQ(frames[i].frame, sent[i]) << i;
  EXPECT_EQ(st.duplicates, 0u);  // the HELLO marker restarts the counter as the host did
}

TEST_F(RawCaptureFile, ATornTailLosesOnlyTheRecordBeingWritten) {
  const auto sent = write_capture();
  const auto whole = fs::file_size(file_);
  const auto full = rig::serial::read_raw_capture(file_);
  const std::size_t last_len = full.records.back().payload.size() + 2 + 1 + 2 + 8 + 4;
  long cuts = 0;
  // GIVEN the file cut at every byte of its last record (a kill inside that write)
  for (std::size_t cut = 1; cut < last_len; ++cut) {
    fs::resize_file(file_, whole - cut);
    const auto c = rig::serial::read_raw_capture(file_);
    // THEN every earlier record is there, and the cut one is reported as a torn tail
    EXPECT_EQ(c.records.size(), full.records.size() - 1) << cut;
    EXPECT_EQ(c.torn_tail_bytes, last_len - cut) << cut;
    EXPECT_EQ(c.skipped_bytes, 0u);
    ++cuts;
    // restore for the next cut
    std::ofstream(file_, std::ios::binary | std::ios::trunc);
    write_capture();
  }
  rig_test::record_outcome(
      "fault", "capture file torn inside its last record", cuts,
      "every earlier record read back; the torn one reported, nothing else lost", !HasFailure());
  (void)sent;
}

TEST_F(RawCaptureFile, DamageInTheMiddleLosesOnlyThatRecord) {
  write_capture();
  const auto full = rig::serial::read_raw_capture(file_);
  // GIVEN one byte flipped inside the 50th record's payload
  std::fstream f(file_, std::ios::in | std::ios::out | std::ios::binary);
  std::size_t off = 8;
  for (std::size_t r = 0; r < 50; ++r) off += full.records[r].payload.size() + 17;
  f.seekp(static_cast<std::streamoff>(off + 13 + 5));
  char b = 0;
  f.seekg(static_cast<std::streamoff>(off + 13 + 5));
  f.read(&b, 1);
  b = static_cast<char>(b ^ 0x10);
  f.seekp(static_cast<std::streamoff>(off + 13 + 5));
  f.write(&b, 1);
  f.close();
  const auto c = rig::serial::read_raw_capture(file_);
  // THEN that record is skipped, every other one read
  EXPECT_EQ(c.records.size(), full.records.size() - 1);
  EXPECT_GT(c.skipped_bytes, 0u);
  EXPECT_EQ(c.torn_tail_bytes, 0u);
}

TEST_F(RawCaptureFile, ANonCaptureFileIsRefusedWithItsName) {
  std::ofstream(file_) << "t,fx\n";
  try {
    rig::serial::read_raw_capture(file_);
    FAIL() << "no error";
  } catch (const rig::RigError& e) {
    EXPECT_NE(std::string(e.what()).find(file_.string()), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("not a raw capture"), std::string::npos);
  }
}

TEST_F(RawCaptureFile, ASlowDiskNeverHoldsUpTheLinkAndLosesNothing) {
  // GIVEN a disk on which every write takes 200 ms
  RawCaptureSettings s;
  s.write_delay_s = [](double) { return 0.2; };
  double longest_call_s = 0.0;
  RawCaptureStats stats;
  {
    RawCapture cap(file_, R"({"role":"imu"})", s);
    // WHEN a chunk arrives every 10 ms for 0.6 s
    for (int c = 0; c < 60; ++c) {
      const std::vector<std::uint8_t> chunk(30, static_cast<std::uint8_t>(c));
      const auto t0 = std::chrono::steady_clock::now();
      cap.received(c * 0.01, chunk);
      longest_call_s =
          std::max(longest_call_s,
                   std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    EXPECT_TRUE(cap.error().empty()) << cap.error();
    stats = cap.stats();
  }  // the destructor waits for the last writes
  // THEN no call waited for the disk (a queue and a lock, microseconds; 20 ms for a loaded machine)
  EXPECT_LT(longest_call_s, 0.020);
  // AND the writer batched what queued behind each slow write
  EXPECT_GE(stats.max_backlog_s, 0.2);
  EXPECT_LT(stats.writes, 20u);
  EXPECT_GT(stats.max_backlog_bytes, 30u * 10u);
  // AND every chunk is in the file, in order
  const auto c = rig::serial::read_raw_capture(file_);
  ASSERT_EQ(c.records.size(), 61u);
  for (int k = 0; k < 60; ++k)
    EXPECT_EQ(c.records[static_cast<std::size_t>(k + 1)].payload.front(), k);
  EXPECT_EQ(c.torn_tail_bytes, 0u);
}

TEST_F(RawCaptureFile, ADiskFallingBehindItsBoundFailsTheCaptureAndKeepsEveryRecord) {
  // GIVEN a 0.3 s bound and a disk whose writes take 1 s
  RawCaptureSettings s;
  s.max_backlog_s = 0.3;
  s.write_delay_s = [](double) { return 1.0; };
  std::string error;
  {
    RawCapture cap(file_, R"({"role":"imu"})", s);
    // WHEN chunks keep coming for 0.5 s
    for (int c = 0; c < 25 && cap.error().empty(); ++c) {
      cap.received(c * 0.02, std::vector<std::uint8_t>(30, 1));
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    error = cap.error();
    // THEN the capture reports it, with how far behind the disk is
    EXPECT_NE(error.find("the disk has taken none of the last"), std::string::npos) << error;
    EXPECT_NE(error.find("bound 0.3 s"), std::string::npos) << error;
  }
  // AND what was queued is written once the disk answers
  const auto c = rig::serial::read_raw_capture(file_);
  EXPECT_GE(c.records.size(), 1u + 15u);  // 0.3 s of 20 ms chunks at least
  EXPECT_EQ(c.skipped_bytes, 0u);
}

}  // namespace
