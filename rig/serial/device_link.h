#pragma once
// One serial link to a rig device (table controller or IMU streamer) on Boost.Asio: a pty or a
// real port, async reads into the frame decoder, lines through the retransmission window,
// the handshake, CLOCK queries and the device's clock map, and link statistics. Every wait is
// bounded by a deadline; the io_context sleeps between events (no polling).
#include <boost/asio/io_context.hpp>
#include <boost/asio/serial_port.hpp>
#include <boost/asio/steady_timer.hpp>
#include <chrono>
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "protocols/clock_sync.h"
#include "protocols/frame.h"
#include "protocols/line_window.h"
#include "protocols/messages.h"
#include "rig/run/rig_backend.h"

namespace rig::serial {

class RawCapture;

using SteadyClock = std::chrono::steady_clock;

/// A link failure: the message names the port and the last frame seen.
class LinkError : public RigError {
 public:
  using RigError::RigError;
};

/// Timeouts of the link (protocols/README.md section 5); defaults are the spec's.
struct LinkSettings {
  double hello_interval_s = 0.250;  ///< HELLO repeated until a HELLO frame comes
  double hello_timeout_s = 3.0;     ///< the Uno's bootloader listens for ~1.5 s after DTR
  double ack_timeout_s = 0.100;     ///< plus the line's transmission time
  int max_retries = 5;
  int handshake_clock_queries = 8;
  double command_timeout_s = 1.0;  ///< bound on waiting for one command's ACK (retries included)
};

/// Counters for the run record (rig.info); every frame and byte is accounted for.
struct LinkStats {
  std::uint64_t frames = 0, bytes_in = 0, bytes_out = 0, crc_errors = 0, bad_length = 0, lost = 0,
                duplicates = 0, lines = 0, retransmissions = 0, naks = 0, timeouts = 0;
};

class DeviceLink {
 public:
  /// `role` names the device in messages ("table", "imu"); `epoch` is the host time 0.
  DeviceLink(boost::asio::io_context& io, std::string port, std::string role,
             SteadyClock::time_point epoch, LinkSettings settings = {});
  ~DeviceLink();
  DeviceLink(const DeviceLink&) = delete;
  DeviceLink& operator=(const DeviceLink&) = delete;

  /// Opens the port at 500000 8N1 and starts reading. Throws LinkError naming the port.
  void open();
  void close();
  /// The open port's file descriptor (-1 when closed): for the ESTOP a second Ctrl-C writes
  /// from the signal handler (run::StopRequest::register_emergency_port).
  int native_fd() { return port_obj_.is_open() ? port_obj_.native_handle() : -1; }
  /// HELLO every 250 ms until the device answers (bounded by hello_timeout_s), refuses an
  /// incompatible firmware naming both versions, then 8 CLOCK queries for the clock map.
  const protocols::HelloPayload& handshake();

  /// Queues a line; returns its seq. Completion (the ACK) is reported to wait_ack.
  std::uint8_t send(std::string_view verb, std::span<const std::int32_t> args = {});
  /// Queues a PDATA line (its samples travel as hex); returns its seq.
  std::uint8_t send_pdata(std::int32_t index, std::span<const std::int16_t> samples);
  /// Sends a line and waits for its ACK; returns the ACK (code may be non-zero). Throws LinkError
  /// when the link is lost or no ACK comes within the bound.
  protocols::AckPayload command(std::string_view verb, std::span<const std::int32_t> args = {});
  /// Waits for the ACK of a line sent with send().
  protocols::AckPayload wait_ack(std::uint8_t seq, double timeout_s);
  /// The ACK of a line sent with send(), when it has come (non-blocking).
  std::optional<protocols::AckPayload> take_ack(std::uint8_t seq);
  /// A real-time byte (ESTOP, HOLD, RESUME, STATUS, HEARTBEAT), written ahead of any line.
  void realtime(std::uint8_t byte);
  /// Writes a real-time byte and waits (bounded) until the OS has taken it; true when it has,
  /// without an error on the port.
  bool realtime_flush(std::uint8_t byte, double timeout_s = 0.2);
  /// A CLOCK query; its reply feeds the clock map.
  void query_clock();

  /// Runs the io_context until pred() holds or the deadline (host seconds) passes; returns
  /// pred(). Throws LinkError when the link was lost meanwhile.
  bool run_until(const std::function<bool()>& pred, double deadline_s);
  /// Host time now, seconds since the epoch.
  double now_s() const;

  /// Frames other than ACK/HELLO/CLOCK go here, with their host receive time.
  std::function<void(const protocols::Frame&, double)> on_frame;

  const std::string& port() const { return port_; }
  const std::string& role() const { return role_; }
  const protocols::HelloPayload& hello() const { return hello_; }
  const protocols::ClockSync& clock() const { return clock_; }
  protocols::ClockSync& clock() { return clock_; }
  LinkStats stats() const;
  /// "EVENT seq 41 at 12.345 s" or "none": for error messages.
  std::string last_frame_description() const;
  /// "table link on /dev/pts/3 (last frame: ...)": the prefix of every error.
  std::string where() const;
  bool lost() const { return window_.lost(); }
  boost::asio::io_context& io() { return io_; }
  /// A flag (set by a signal handler on the same io_context) that makes every wait throw.
  void set_interrupt_flag(const bool* flag) { interrupt_ = flag; }

  /// Every chunk read from the port goes to it as it arrives (nullptr: none).
  void set_capture(RawCapture* capture) { capture_ = capture; }
  const RawCapture* capture() const { return capture_; }
  /// Declares the link failed (a watchdog, a restarted device): the next wait on this link or
  /// on a peer throws with this reason. The first reason stays.
  void fail(const std::string& reason);
  /// A link whose failure also ends this link's waits (the two devices of one rig share a
  /// run: a dead IMU stops a wait on the table at once).
  void add_peer(const DeviceLink* peer) { peers_.push_back(peer); }
  /// Why this link can no longer be used (failure, I/O error, retries exhausted), or nullopt.
  std::optional<std::string> failure() const;
  /// The device's frame counter went back after the handshake: it restarted (a reset, a
  /// brown-out, a replug) and has lost its configuration.
  bool restart_detected() const { return restart_detected_; }
  /// One HELLO and its reply within timeout_s, whatever state the link is in (after a fault,
  /// to learn what the device is now). Never throws; nullopt when nothing answers.
  std::optional<protocols::HelloPayload> probe_hello(double timeout_s);

 private:
  void start_read();
  void on_bytes(std::span<const std::uint8_t> bytes);
  void handle_frame(const protocols::Frame& f, double t);
  void pump();
  void write_raw(std::string bytes, bool front = false);
  void start_write();
  void arm_retransmit_timer();
  void hello_once(std::uint8_t seq);

  boost::asio::io_context& io_;
  boost::asio::serial_port port_obj_;
  boost::asio::steady_timer retransmit_timer_;
  std::string port_, role_;
  SteadyClock::time_point epoch_;
  LinkSettings s_;
  protocols::FrameDecoder decoder_;
  protocols::LineWindow window_;
  protocols::ClockSync clock_;
  protocols::HelloPayload hello_;
  std::optional<protocols::AckPayload> hello_ack_;
  bool have_hello_ = false;
  std::array<std::uint8_t, 512> rx_{};
  std::deque<std::string> tx_;
  bool writing_ = false;
  std::uint64_t bytes_out_ = 0;
  std::map<std::uint8_t, protocols::AckPayload> acks_;  ///< completed lines not yet collected
  std::map<std::uint8_t, double> sent_at_;              ///< last write time of each seq
  std::deque<std::optional<double>> clock_sends_;       ///< CLOCK queries whose frame is due
  std::optional<std::string> io_error_;
  double last_frame_s_ = -1.0;
  const bool* interrupt_ = nullptr;
  RawCapture* capture_ = nullptr;
  std::optional<std::string> failure_;
  std::vector<const DeviceLink*> peers_;
  bool watch_restarts_ = false, restart_detected_ = false;
  bool hello_hunt_ = false;  ///< decoding without sequence expectation until a HELLO frame
  std::shared_ptr<bool> alive_ =
      std::make_shared<bool>(true);  ///< guards handlers after destruction
};

}  // namespace rig::serial
