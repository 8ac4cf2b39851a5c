#include "rig/serial/device_link.h"

#include <fmt/core.h>

#include <boost/asio/read.hpp>
#include <boost/asio/write.hpp>
#include <boost/system/error_code.hpp>

#include "protocols/command_line.h"
#include "rig/serial/raw_capture.h"

namespace rig::serial {

namespace asio = boost::asio;
using protocols::AckPayload;
using protocols::Frame;

namespace {
std::optional<std::uint8_t> seq_of(const std::string& line) {
  int v = 0;
  std::size_t i = 0;
  for (; i < line.size() && i < 3 && line[i] >= '0' && line[i] <= '9'; ++i)
    v = v * 10 + (line[i] - '0');
  if (i == 0 || v > 255) return std::nullopt;
  return static_cast<std::uint8_t>(v);
}
}  // namespace

DeviceLink::DeviceLink(asio::io_context& io, std::string port, std::string role,
                       SteadyClock::time_point epoch, LinkSettings settings)
    : io_(io),
      port_obj_(io),
      retransmit_timer_(io),
      port_(std::move(port)),
      role_(std::move(role)),
      epoch_(epoch),
      s_(settings) {
  protocols::LineWindowSettings ws;
  ws.ack_timeout_s = s_.ack_timeout_s;
  ws.max_retries = s_.max_retries;
  window_ = protocols::LineWindow(ws);
}

DeviceLink::~DeviceLink() {
  *alive_ = false;
  close();
}

void DeviceLink::close() {
  boost::system::error_code ec;
  retransmit_timer_.cancel();
  if (port_obj_.is_open()) {
    port_obj_.cancel(ec);
    port_obj_.close(ec);
  }
}

double DeviceLink::now_s() const {
  return std::chrono::duration<double>(SteadyClock::now() - epoch_).count();
}

std::string DeviceLink::last_frame_description() const {
  const auto& f = decoder_.last_frame();
  if (!f) return "none";
  return fmt::format("{} seq {} at {:.3f} s", protocols::frame_type_name(f->type), f->seq,
                     last_frame_s_);
}

std::string DeviceLink::where() const {
  return fmt::format("{} link on {} (last frame: {})", role_, port_, last_frame_description());
}

void DeviceLink::open() {
  boost::system::error_code ec;
  port_obj_.open(port_, ec);
  if (ec) throw LinkError(fmt::format("{} link: cannot open {}: {}", role_, port_, ec.message()));
  // A pty takes any speed; a USB-serial adapter that cannot do 500000 baud is an error.
  port_obj_.set_option(asio::serial_port_base::baud_rate(RIG_BAUD), ec);
  if (ec)
    throw LinkError(
        fmt::format("{} link: {} refuses {} baud: {}", role_, port_, RIG_BAUD, ec.message()));
  port_obj_.set_option(asio::serial_port_base::character_size(8), ec);
  port_obj_.set_option(asio::serial_port_base::parity(asio::serial_port_base::parity::none), ec);
  port_obj_.set_option(asio::serial_port_base::stop_bits(asio::serial_port_base::stop_bits::one),
                       ec);
  port_obj_.set_option(
      asio::serial_port_base::flow_control(asio::serial_port_base::flow_control::none), ec);
  start_read();
}

void DeviceLink::start_read() {
  port_obj_.async_read_some(asio::buffer(rx_), [this, alive = alive_](
                                                   const boost::system::error_code& ec,
                                                   std::size_t n) {
    if (!*alive) return;
    if (ec) {
      if (ec != asio::error::operation_aborted)
        io_error_ = fmt::format(
            "read failed: {} (the port went away: device unplugged or powered off?)", ec.message());
      return;
    }
    on_bytes({rx_.data(), n});
    start_read();
  });
}

void DeviceLink::on_bytes(std::span<const std::uint8_t> bytes) {
  const double t = now_s();
  if (capture_) {
    capture_->received(t, bytes);  // before anything can go wrong with them
    // A capture that can no longer be written (disk full) ends the run: the tables are not kept
    // moving while what they do goes unrecorded.
    if (!capture_->error().empty())
      fail(fmt::format(
          "{}: the raw capture could not be written ({}); stopped rather than run unrecorded",
          where(), capture_->error()));
  }
  const std::uint64_t dup0 = decoder_.stats().duplicates;
  const std::uint16_t expected0 =
      decoder_.last_frame() ? static_cast<std::uint16_t>(decoder_.last_frame()->seq + 1) : 0;
  const std::uint64_t lost0 = decoder_.stats().lost;
  if (hello_hunt_) {
    // Until the HELLO frame comes, frames the device queued before it took the HELLO (an
    // alarm, a stream) carry the old counter and the HELLO's ACK and frame start again at 0:
    // each byte is decoded with no sequence expectation, so none is dropped as a repeat.
    for (std::size_t i = 0; i < bytes.size(); ++i) {
      if (!have_hello_) decoder_.reset_sequence();
      for (const auto& f : decoder_.push(bytes.subspan(i, 1))) {
        last_frame_s_ = t;
        handle_frame(f, t);
      }
    }
    if (have_hello_) hello_hunt_ = false;
    return;
  }
  for (const auto& f : decoder_.push(bytes)) {
    last_frame_s_ = t;
    // A device restarts its frame counter only at HELLO; after the handshake a counter that
    // goes back to the first few values means the device itself restarted. The decoder drops
    // such frames as repeats (or, far along the counter, counts a huge gap).
    if (watch_restarts_ && f.seq < 16 && decoder_.stats().lost - lost0 > 64 && !restart_detected_) {
      restart_detected_ = true;
      fail(
          fmt::format("{}: the device restarted: its frame counter went from {} back to {} (a "
                      "reset, a brown-out or a "
                      "replug; its configuration and position are lost)",
                      where(), expected0, f.seq));
    }
    handle_frame(f, t);
  }
  if (watch_restarts_ && decoder_.stats().duplicates > dup0 && !restart_detected_) {
    restart_detected_ = true;
    fail(
        fmt::format("{}: the device restarted: {} frames repeated sequence numbers already seen "
                    "(expected {}): its frame "
                    "counter started again (a reset, a brown-out or a replug; its configuration "
                    "and position are lost)",
                    where(), decoder_.stats().duplicates - dup0, expected0));
  }
}

void DeviceLink::fail(const std::string& reason) {
  if (!failure_) failure_ = reason;
}

std::optional<std::string> DeviceLink::failure() const {
  if (failure_) return failure_;
  if (io_error_) return fmt::format("{}: {}", where(), *io_error_);
  if (window_.lost())
    return fmt::format(
        "{}: no ACK after {} retries of '{}'", where(), s_.max_retries,
        window_.lost_line().value_or("?").substr(0, window_.lost_line().value_or("?").find('*')));
  return std::nullopt;
}

std::optional<protocols::HelloPayload> DeviceLink::probe_hello(double timeout_s) {
  if (!port_obj_.is_open() || io_error_) return std::nullopt;
  have_hello_ = false;
  hello_ack_.reset();
  watch_restarts_ = false;
  hello_hunt_ = true;
  if (capture_) capture_->hello_sent(now_s());
  hello_once(0);
  const double deadline = now_s() + timeout_s;
  if (io_.stopped()) io_.restart();
  while (!have_hello_ && !io_error_ && now_s() < deadline) {
    io_.run_one_for(std::chrono::duration_cast<SteadyClock::duration>(
        std::chrono::duration<double>(deadline - now_s())));
    if (io_.stopped()) io_.restart();
  }
  hello_hunt_ = false;
  if (!have_hello_) return std::nullopt;
  return hello_;
}

void DeviceLink::handle_frame(const Frame& f, double t) {
  switch (f.type) {
    case RIG_FRAME_ACK: {
      const auto ack = protocols::decode_ack(f);
      if (!ack) return;
      if (!have_hello_ && !hello_ack_) {
        hello_ack_ = *ack;  // the reply to a HELLO (its code may be VERSION)
        return;
      }
      for (auto& c : window_.on_ack(*ack, t)) {
        if (c.verb == "CLOCK")
          clock_sends_.push_back(c.transmissions == 1 && !c.implied ? std::optional(sent_at_[c.seq])
                                                                    : std::nullopt);
        acks_[c.seq] = c.ack;
      }
      pump();
      return;
    }
    case RIG_FRAME_HELLO:
      if (const auto h = protocols::decode_hello(f)) {
        hello_ = *h;
        have_hello_ = true;
      }
      return;
    case RIG_FRAME_CLOCK:
      if (const auto c = protocols::decode_clock(f); c && !clock_sends_.empty()) {
        const auto sent = clock_sends_.front();
        clock_sends_.pop_front();
        if (sent) clock_.add(*sent, t, c->t_us);
      }
      return;
    default:
      if (on_frame) on_frame(f, t);
  }
}

void DeviceLink::write_raw(std::string bytes, bool front) {
  bytes_out_ += bytes.size();
  if (front && writing_ && !tx_.empty()) {
    tx_.insert(tx_.begin() + 1, std::move(bytes));  // behind the write in progress
  } else if (front) {
    tx_.push_front(std::move(bytes));
  } else {
    tx_.push_back(std::move(bytes));
  }
  if (!writing_) start_write();
}

void DeviceLink::start_write() {
  if (tx_.empty() || !port_obj_.is_open()) {
    writing_ = false;
    return;
  }
  writing_ = true;
  asio::async_write(port_obj_, asio::buffer(tx_.front()),
                    [this, alive = alive_](const boost::system::error_code& ec, std::size_t) {
                      if (!*alive) return;
                      if (!tx_.empty()) tx_.pop_front();
                      if (ec) {
                        writing_ = false;
                        if (ec != asio::error::operation_aborted) io_error_ = ec.message();
                        return;
                      }
                      start_write();
                    });
}

void DeviceLink::pump() {
  const double t = now_s();
  for (auto& line : window_.to_send(t)) {
    if (const auto seq = seq_of(line)) sent_at_[*seq] = t;
    write_raw(std::move(line));
  }
  arm_retransmit_timer();
}

void DeviceLink::arm_retransmit_timer() {
  const auto d = window_.next_deadline();
  if (!d) {
    retransmit_timer_.cancel();
    return;
  }
  retransmit_timer_.expires_at(epoch_ + std::chrono::duration_cast<SteadyClock::duration>(
                                            std::chrono::duration<double>(*d + 1e-4)));
  retransmit_timer_.async_wait([this, alive = alive_](const boost::system::error_code& ec) {
    if (!*alive || ec) return;
    pump();
  });
}

std::uint8_t DeviceLink::send(std::string_view verb, std::span<const std::int32_t> args) {
  const std::uint8_t seq = window_.queue(verb, args);
  acks_.erase(seq);
  pump();
  return seq;
}

std::uint8_t DeviceLink::send_pdata(std::int32_t index, std::span<const std::int16_t> samples) {
  const std::uint8_t seq = window_.queue_pdata(index, samples);
  acks_.erase(seq);
  pump();
  return seq;
}

void DeviceLink::realtime(std::uint8_t byte) {
  write_raw(std::string(1, static_cast<char>(byte)), true);
}

bool DeviceLink::realtime_flush(std::uint8_t byte, double timeout_s) {
  if (!port_obj_.is_open() || io_error_) return false;
  realtime(byte);
  const double deadline = now_s() + timeout_s;
  if (io_.stopped()) io_.restart();
  while (writing_ && !io_error_ && now_s() < deadline)
    io_.run_one_for(std::chrono::milliseconds(10));
  return !writing_ && !io_error_;
}

bool DeviceLink::run_until(const std::function<bool()>& pred, double deadline_s) {
  if (io_.stopped()) io_.restart();
  for (;;) {
    if (pred()) return true;
    if (interrupt_ && *interrupt_)
      throw LinkError(fmt::format("{}: interrupted (SIGINT/SIGTERM)", where()));
    if (const auto f = failure()) throw LinkError(*f);
    for (const DeviceLink* p : peers_)
      if (const auto f = p->failure()) throw LinkError(*f);
    const double left = deadline_s - now_s();
    if (left <= 0) return pred();
    io_.run_one_for(
        std::chrono::duration_cast<SteadyClock::duration>(std::chrono::duration<double>(left)));
    if (io_.stopped()) io_.restart();
  }
}

AckPayload DeviceLink::wait_ack(std::uint8_t seq, double timeout_s) {
  const bool ok = run_until([&] { return acks_.count(seq) > 0; }, now_s() + timeout_s);
  if (!ok)
    throw LinkError(
        fmt::format("{}: no ACK for line {} within {:.0f} ms", where(), seq, timeout_s * 1e3));
  const AckPayload a = acks_.at(seq);
  acks_.erase(seq);
  return a;
}

std::optional<AckPayload> DeviceLink::take_ack(std::uint8_t seq) {
  const auto it = acks_.find(seq);
  if (it == acks_.end()) return std::nullopt;
  const AckPayload a = it->second;
  acks_.erase(it);
  return a;
}

AckPayload DeviceLink::command(std::string_view verb, std::span<const std::int32_t> args) {
  // The window declares the link lost after 6 transmissions 100 ms apart; this bound only
  // guards against a window that never decides (twice its budget, so that a loaded host's
  // late timers still let the window give the more precise reason).
  const double bound =
      std::max(s_.command_timeout_s, 2.0 * (s_.max_retries + 1) * s_.ack_timeout_s + 0.5);
  return wait_ack(send(verb, args), bound);
}

void DeviceLink::query_clock() { send("CLOCK"); }

void DeviceLink::hello_once(std::uint8_t seq) {
  const std::vector<std::int32_t> args{static_cast<std::int32_t>(RIG_PROTOCOL_VERSION)};
  write_raw(protocols::encode_line(seq, "HELLO", args));
}

const protocols::HelloPayload& DeviceLink::handshake() {
  have_hello_ = false;
  hello_ack_.reset();
  const double start = now_s();
  const std::uint8_t seq = 0;
  watch_restarts_ = false;
  hello_hunt_ = true;
  while (!have_hello_) {
    decoder_.reset_sequence();  // the device restarts its frame counter at HELLO
    if (capture_) capture_->hello_sent(now_s());
    hello_once(seq);
    const double until = std::min(now_s() + s_.hello_interval_s, start + s_.hello_timeout_s);
    run_until([&] { return have_hello_ || (hello_ack_ && hello_ack_->code == RIG_CODE_VERSION); },
              until);
    if (hello_ack_ && hello_ack_->code == RIG_CODE_VERSION) {
      const std::string dev = hello_ack_->info
                                  ? protocols::protocol_version_string(hello_ack_->info)
                                  : "older (not reported)";
      throw LinkError(
          fmt::format("{}: the firmware refused protocol {} (ACK VERSION): firmware protocol {}; "
                      "update the firmware",
                      where(), protocols::protocol_version_string(RIG_PROTOCOL_VERSION), dev));
    }
    if (!have_hello_ && now_s() - start >= s_.hello_timeout_s)
      throw LinkError(fmt::format(
          "{}: no HELLO reply within {:.1f} s ({} HELLO lines sent at {:.0f} ms intervals)",
          where(), s_.hello_timeout_s,
          static_cast<int>((now_s() - start) / s_.hello_interval_s + 0.5),
          s_.hello_interval_s * 1e3));
    hello_ack_.reset();
  }
  const int dev_major = hello_.protocol_version >> 8, dev_minor = hello_.protocol_version & 0xFF;
  if (dev_major != RIG_PROTOCOL_MAJOR || dev_minor < RIG_PROTOCOL_MINOR)
    throw LinkError(
        fmt::format("{}: incompatible firmware '{}' {}.{}.{} speaks protocol {}, this host speaks "
                    "protocol {} (the major must be equal "
                    "and the firmware's minor at least the host's)",
                    where(), hello_.name, hello_.fw_major, hello_.fw_minor, hello_.fw_patch,
                    protocols::protocol_version_string(hello_.protocol_version),
                    protocols::protocol_version_string(RIG_PROTOCOL_VERSION)));
  window_.reset(static_cast<std::uint8_t>(seq + 1));
  window_.set_rx_buffer_bytes(hello_.rx_buffer_bytes ? hello_.rx_buffer_bytes : RIG_MAX_LINE);
  for (int i = 0; i < s_.handshake_clock_queries; ++i) {
    const auto a = command("CLOCK");
    if (a.code != RIG_CODE_OK)
      throw LinkError(
          fmt::format("{}: CLOCK refused with {}", where(), protocols::code_name(a.code)));
    run_until([&] { return clock_sends_.empty(); }, now_s() + 0.2);
  }
  if (!clock_.fit())
    throw LinkError(
        fmt::format("{}: no CLOCK frame after {} queries", where(), s_.handshake_clock_queries));
  watch_restarts_ = true;
  return hello_;
}

LinkStats DeviceLink::stats() const {
  const auto& d = decoder_.stats();
  const auto& w = window_.stats();
  LinkStats s;
  s.frames = d.frames, s.bytes_in = d.bytes, s.bytes_out = bytes_out_, s.crc_errors = d.crc_errors;
  s.bad_length = d.bad_length, s.lost = d.lost, s.duplicates = d.duplicates;
  s.lines = w.lines, s.retransmissions = w.retransmissions, s.naks = w.naks,
  s.timeouts = w.timeouts;
  return s;
}

}  // namespace rig::serial
