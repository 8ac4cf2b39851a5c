#pragma once
// The raw capture of a serial link: every chunk of bytes the host read from a device, written
// as it arrives, so that a crash or kill -9 at any moment leaves every byte received so far
// readable. Append-only, one write(2) per batch of whole records (the page cache keeps it when
// the process dies), fdatasync at most once a second (a power cut loses at most that second).
//
// The writes happen on a writer thread of their own: a slow disk (an fdatasync of a second, a
// USB stick's stall) never holds up the link's thread, whose heartbeats keep the table's
// dead-man quiet and whose reads keep the devices' buffers from overflowing. The records wait
// in memory meanwhile, a few microseconds normally; when the oldest has waited longer than
// RawCaptureSettings::max_backlog_s the capture fails as on a full disk and the rig stops the
// tables rather than run with its record falling behind.
//
// File: "RIGCAP1\n", then records
//   0xC5 0x5A | kind u8 | len u16 | host_time_s f64 | payload[len] | crc32 u32
// (little-endian; CRC-32/ISO-HDLC of kind..payload). Kinds: 'S' start (payload: JSON with the
// role, the port and the host epoch as Unix time), 'R' bytes received, 'H' the host sent HELLO
// (the device restarts its frame counter). A torn tail (the last record cut short) is dropped;
// a damaged record in the middle is skipped by hunting for the next sync.
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <mutex>
#include <optional>
#include <span>
#include <string>
#include <thread>
#include <vector>

#include "protocols/frame.h"

namespace rig::serial {

inline constexpr char kRawCaptureMagic[] = "RIGCAP1\n";

struct RawCaptureSettings {
  /// The longest a received chunk may wait for the disk before the capture fails, s.
  double max_backlog_s = 2.0;
  /// Fault injection (`disk,delay_ms=...`): the extra time a write issued `since_open_s` after
  /// the capture opened takes, s. Empty: none.
  std::function<double(double since_open_s)> write_delay_s;
};

/// What the writer saw: how far the disk fell behind.
struct RawCaptureStats {
  std::uint64_t records = 0, bytes = 0, writes = 0;
  double max_backlog_s = 0.0;  ///< the longest a record waited before its write returned
  std::uint64_t max_backlog_bytes = 0;
  double max_write_s = 0.0;  ///< the longest write(2) + injected delay
};

class RawCapture {
 public:
  /// Creates (or appends to) the file and writes its header and start record before it
  /// returns; throws RigError naming the file when it cannot be written.
  RawCapture(const std::filesystem::path& file, const std::string& start_json,
             RawCaptureSettings settings = {});
  /// Writes everything still waiting, syncs and closes (waits for a slow disk).
  ~RawCapture();
  RawCapture(const RawCapture&) = delete;
  RawCapture& operator=(const RawCapture&) = delete;

  /// Queues the chunk for the writer (host_time_s on the link's clock, also the backlog's).
  void received(double host_time_s, std::span<const std::uint8_t> bytes);
  void hello_sent(double host_time_s);
  const std::filesystem::path& path() const { return path_; }
  /// A write failed (disk full) or the disk fell more than max_backlog_s behind: the first
  /// error, else empty. The DeviceLink then fails, and the rig stops the tables.
  std::string error() const;
  RawCaptureStats stats() const;

 private:
  void record(char kind, double t, std::span<const std::uint8_t> payload);
  void write_all(const std::vector<std::uint8_t>& bytes);  ///< the writer's one write(2) per batch
  void writer();
  void set_error(const std::string& e);
  std::filesystem::path path_;
  RawCaptureSettings s_;
  int fd_ = -1;
  std::chrono::steady_clock::time_point opened_;
  std::chrono::steady_clock::time_point last_sync_{};  ///< writer thread only
  mutable std::mutex m_;
  std::condition_variable wake_;
  std::vector<std::uint8_t> queue_;  ///< whole records waiting for the writer
  std::uint64_t queued_records_ = 0;
  std::chrono::steady_clock::time_point queue_since_{};  ///< when the first record in queue_ came
  /// When the oldest record not yet on disk came (in queue_ or in the batch being written).
  std::optional<std::chrono::steady_clock::time_point> oldest_waiting_;
  std::uint64_t in_flight_bytes_ = 0;
  bool stop_ = false;
  std::string error_;
  RawCaptureStats stats_;
  std::thread thread_;
};

struct CaptureRecord {
  char kind = 'R';
  double host_time_s = 0.0;
  std::vector<std::uint8_t> payload;
};

struct CaptureContents {
  std::vector<CaptureRecord> records;
  std::uint64_t torn_tail_bytes = 0;  ///< an incomplete last record, dropped
  std::uint64_t skipped_bytes = 0;    ///< damaged records in the middle, skipped
};

/// Reads every complete record. Throws RigError when the file is missing or not a capture.
CaptureContents read_raw_capture(const std::filesystem::path& file);

struct CapturedFrame {
  double host_time_s = 0.0;  ///< when the chunk that completed it was read
  protocols::Frame frame;
};

/// The frames in a capture, decoded as the host decoded them (the counter restarts at each
/// HELLO record), and the decoder's counts.
std::vector<CapturedFrame> captured_frames(const CaptureContents& c,
                                           protocols::FrameStats* stats = nullptr);

}  // namespace rig::serial
