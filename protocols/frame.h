#pragma once
// Device-to-host binary frames (protocols/README.md section 4): the encoder the devices (and
// fakes) use and the host's streaming decoder, which hunts for the sync byte, checks LEN and
// the CRC, resynchronises from the byte after a bad sync and accounts for SEQ gaps and repeats.
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "protocols/rig_protocol.h"

namespace protocols {

struct Frame {
  std::uint8_t type = 0;
  std::uint16_t seq = 0;
  std::vector<std::uint8_t> payload;
  friend bool operator==(const Frame&, const Frame&) = default;
};

/// 0xA5 | LEN | TYPE | SEQ_L SEQ_H | PAYLOAD | CRC_L CRC_H. Throws std::invalid_argument when
/// the payload is longer than RIG_FRAME_MAX_PAYLOAD.
std::vector<std::uint8_t> encode_frame(std::uint8_t type, std::uint16_t seq,
                                       std::span<const std::uint8_t> payload);
inline std::vector<std::uint8_t> encode_frame(const Frame& f) {
  return encode_frame(f.type, f.seq, f.payload);
}

/// What the decoder has seen; every byte and every frame is accounted for.
struct FrameStats {
  std::uint64_t bytes = 0;          ///< bytes pushed
  std::uint64_t frames = 0;         ///< frames delivered (valid CRC, new SEQ)
  std::uint64_t crc_errors = 0;     ///< a complete candidate whose CRC failed
  std::uint64_t bad_length = 0;     ///< a sync followed by LEN > RIG_FRAME_MAX_PAYLOAD
  std::uint64_t skipped_bytes = 0;  ///< bytes discarded while hunting for a sync
  std::uint64_t lost = 0;           ///< frames missing from SEQ jumps forward
  std::uint64_t duplicates =
      0;  ///< valid frames whose SEQ was already seen (dropped, unless kDeliver)
};

/// What the decoder does with a valid frame whose SEQ it has already seen.
enum class RepeatedSeq : std::uint8_t {
  kDrop,     ///< the host's link: a repeat is a retransmission (counted in duplicates)
  kDeliver,  ///< a tap on the line that records every frame as sent: delivered (and counted),
             ///< the count going on from its SEQ (a device's counter restarting at HELLO)
};

class FrameDecoder {
 public:
  FrameDecoder() = default;
  explicit FrameDecoder(RepeatedSeq repeated) : repeated_(repeated) {}
  /// Feeds bytes; returns the frames completed by them, in order. Duplicates are dropped
  /// (unless constructed with RepeatedSeq::kDeliver).
  std::vector<Frame> push(std::span<const std::uint8_t> bytes);
  /// The device restarted its frame counter (after HELLO): the next SEQ starts a new run.
  void reset_sequence() { expected_seq_.reset(); }
  /// The next SEQ is known (a HELLO reset the device's counter to 0): a loss of the very
  /// first frame is then counted too.
  void expect_sequence(std::uint16_t next) { expected_seq_ = next; }
  const FrameStats& stats() const { return stats_; }
  /// The last frame delivered, for error messages.
  const std::optional<Frame>& last_frame() const { return last_; }

 private:
  std::optional<Frame> try_take();
  std::vector<std::uint8_t> buf_;
  std::size_t start_ = 0;
  std::optional<std::uint16_t> expected_seq_;
  RepeatedSeq repeated_ = RepeatedSeq::kDrop;
  FrameStats stats_;
  std::optional<Frame> last_;
};

/// SEQ accounting alone (for the decoder and for tests): a frame with the expected SEQ is new,
/// one within 32768 behind it is a repeat, one ahead of it is new with the gap counted as lost.
enum class SeqVerdict : std::uint8_t { kNext, kGap, kDuplicate };
SeqVerdict classify_seq(std::uint16_t expected, std::uint16_t got);

}  // namespace protocols
