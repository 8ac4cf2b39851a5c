#pragma once
// The raw capture of a serial link: every chunk of bytes the host read from a device, written
// as it arrives, so that a crash or kill -9 at any moment leaves every byte received so far
// readable. Append-only, one write(2) per record (the page cache keeps it when the process
// dies), fdatasync at most once a second (a power cut loses at most that second).
//
// File: "RIGCAP1\n", then records
//   0xC5 0x5A | kind u8 | len u16 | host_time_s f64 | payload[len] | crc32 u32
// (little-endian; CRC-32/ISO-HDLC of kind..payload). Kinds: 'S' start (payload: JSON with the
// role, the port and the host epoch as Unix time), 'R' bytes received, 'H' the host sent HELLO
// (the device restarts its frame counter). A torn tail (the last record cut short) is dropped;
// a damaged record in the middle is skipped by hunting for the next sync.
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "protocols/frame.h"

namespace rig::serial {

inline constexpr char kRawCaptureMagic[] = "RIGCAP1\n";

class RawCapture {
 public:
  /// Creates (or appends to) the file; throws RigError naming it when it cannot be written.
  RawCapture(const std::filesystem::path& file, const std::string& start_json);
  ~RawCapture();
  RawCapture(const RawCapture&) = delete;
  RawCapture& operator=(const RawCapture&) = delete;

  void received(double host_time_s, std::span<const std::uint8_t> bytes);
  void hello_sent(double host_time_s);
  const std::filesystem::path& path() const { return path_; }
  /// A write failed (disk full): the first error, else empty. The DeviceLink then fails, and
  /// the rig stops the tables.
  const std::string& error() const { return error_; }

 private:
  void record(char kind, double t, std::span<const std::uint8_t> payload);
  std::filesystem::path path_;
  int fd_ = -1;
  double last_sync_s_ = -1e9;
  std::string error_;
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
std::vector<CapturedFrame> captured_frames(const CaptureContents& c, protocols::FrameStats* stats = nullptr);

}  // namespace rig::serial
