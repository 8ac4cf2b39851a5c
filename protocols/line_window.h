#pragma once
// The host's retransmission state (protocols/README.md section 5), pure: time values are passed
// in, bytes to write are handed back. Lines in flight fit the device's receive buffer (grbl's
// character counting); each is sent again on ACK CRC/SEQUENCE or when no ACK came within
// 100 ms plus its transmission time, at most 5 times, after which the link is lost.
#include <cstdint>
#include <deque>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "protocols/messages.h"

namespace protocols {

struct LineWindowSettings {
  double ack_timeout_s = 0.100;  ///< section 5: 100 ms plus the line's transmission time
  double baud = RIG_BAUD;        ///< 10 bits per byte (8N1)
  int max_retries = 5;
  std::size_t rx_buffer_bytes = 64;  ///< from HELLO
};

/// A line handed to the window, with its fate.
struct LineCompletion {
  std::uint8_t seq = 0;
  std::string verb;
  std::string text;
  AckPayload ack;        ///< the device's answer
  bool implied = false;  ///< its own ACK was lost; a later ACK acknowledged it (in order)
  int transmissions = 1;
};

struct WindowStats {
  std::uint64_t lines = 0;            ///< lines queued
  std::uint64_t retransmissions = 0;  ///< lines written again
  std::uint64_t naks = 0;             ///< ACKs with code CRC or SEQUENCE
  std::uint64_t timeouts = 0;         ///< retransmissions caused by a missing ACK
  std::uint64_t stray_acks = 0;       ///< ACKs for no line in flight (late repeats)
};

class LineWindow {
 public:
  explicit LineWindow(LineWindowSettings s = {}) : s_(s) {}

  /// The next seq the window hands out; HELLO's seq sets it (the device expects seq + 1).
  void reset(std::uint8_t next_seq);
  std::uint8_t next_seq() const { return next_seq_; }

  /// Queues a line; returns its seq. Lines are written when to_send() allows. A line the
  /// encoder refuses (std::invalid_argument) takes no seq: the device's sequence stays in step.
  std::uint8_t queue(std::string_view verb, std::span<const std::int32_t> args = {});
  /// Queues an already encoded line body with this window's next seq (PDATA).
  std::uint8_t queue_pdata(std::int32_t index, std::span<const std::int16_t> samples);
  /// Lines that may be written now (first transmissions that fit the receive buffer and
  /// retransmissions that are due), in order; marks them sent at now_s.
  std::vector<std::string> to_send(double now_s);
  /// Applies an ACK; returns the lines it completed (in order).
  std::vector<LineCompletion> on_ack(const AckPayload& ack, double now_s);
  /// True when a line has been sent max_retries + 1 times without an ACK (the link is lost).
  bool lost() const { return lost_; }
  /// The line that exhausted its retries, for the error message.
  const std::optional<std::string>& lost_line() const { return lost_line_; }
  /// When to call to_send again (a timeout), or nullopt when nothing waits for time.
  std::optional<double> next_deadline() const;
  bool idle() const { return flight_.empty() && pending_.empty(); }
  std::size_t in_flight_bytes() const;
  const WindowStats& stats() const { return stats_; }
  void set_rx_buffer_bytes(std::size_t n) { s_.rx_buffer_bytes = n; }

 private:
  struct Entry {
    std::uint8_t seq = 0;
    std::string verb, text;
    double sent_s = 0.0;
    int transmissions = 0;
    bool resend = false;  ///< asked for by a NAK
  };
  double timeout_of(const Entry& e) const {
    return s_.ack_timeout_s + static_cast<double>(e.text.size()) * 10.0 / s_.baud;
  }

  LineWindowSettings s_;
  std::uint8_t next_seq_ = 0;
  std::deque<Entry> flight_;   ///< sent at least once, unacknowledged, oldest first
  std::deque<Entry> pending_;  ///< queued, not yet sent
  WindowStats stats_;
  bool lost_ = false;
  std::optional<std::string> lost_line_;
  double nak_guard_until_s_ = -1.0;
};

}  // namespace protocols
