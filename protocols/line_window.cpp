#include "protocols/line_window.h"

#include "protocols/command_line.h"

namespace protocols {

void LineWindow::reset(std::uint8_t next_seq) {
  next_seq_ = next_seq;
  flight_.clear();
  pending_.clear();
  lost_ = false;
  lost_line_.reset();
}

std::uint8_t LineWindow::queue(std::string_view verb, std::span<const std::int32_t> args) {
  Entry e;
  e.seq = next_seq_;
  e.verb = std::string(verb);
  e.text = encode_line(e.seq, verb, args);  // may throw: the seq is only taken once the line exists
  ++next_seq_;
  pending_.push_back(std::move(e));
  ++stats_.lines;
  return pending_.back().seq;
}

std::uint8_t LineWindow::queue_pdata(std::int32_t index, std::span<const std::int16_t> samples) {
  Entry e;
  e.seq = next_seq_;
  e.verb = "PDATA";
  e.text = encode_pdata_line(e.seq, index, samples);
  ++next_seq_;
  pending_.push_back(std::move(e));
  ++stats_.lines;
  return pending_.back().seq;
}

std::size_t LineWindow::in_flight_bytes() const {
  std::size_t n = 0;
  for (const auto& e : flight_) n += e.text.size();
  return n;
}

std::vector<std::string> LineWindow::to_send(double now_s) {
  std::vector<std::string> out;
  if (lost_) return out;
  // Retransmissions first, oldest first: the device executes in seq order.
  for (auto& e : flight_) {
    const bool timed_out = now_s - e.sent_s >= timeout_of(e);
    if (!e.resend && !timed_out) continue;
    if (e.transmissions > s_.max_retries) {
      lost_ = true;
      lost_line_ = e.text;
      return {};
    }
    if (timed_out && !e.resend) ++stats_.timeouts;
    e.resend = false;
    e.sent_s = now_s;
    ++e.transmissions;
    ++stats_.retransmissions;
    out.push_back(e.text);
  }
  std::size_t bytes = in_flight_bytes();
  while (!pending_.empty()) {
    Entry& e = pending_.front();
    // A line longer than the whole buffer still goes alone (the device's line buffer holds it).
    if (!flight_.empty() && bytes + e.text.size() > s_.rx_buffer_bytes) break;
    e.sent_s = now_s;
    e.transmissions = 1;
    bytes += e.text.size();
    out.push_back(e.text);
    flight_.push_back(std::move(e));
    pending_.pop_front();
  }
  return out;
}

std::vector<LineCompletion> LineWindow::on_ack(const AckPayload& ack, double now_s) {
  std::vector<LineCompletion> done;
  if (ack.code == RIG_CODE_CRC || ack.code == RIG_CODE_SEQUENCE) {
    ++stats_.naks;
    // Go back N: every line from the one the device expects is sent again, once per episode
    // (the NAKs of the lines already behind it in the pipe must not trigger it again).
    if (now_s < nak_guard_until_s_) return done;
    // Lines before the one the device expects were executed (their ACKs were lost): done.
    while (!flight_.empty()) {
      const auto ahead = static_cast<std::uint8_t>(ack.next_expected_seq - flight_.front().seq);
      if (ahead == 0 || ahead > flight_.size()) break;
      const Entry& e = flight_.front();
      LineCompletion c{
          e.seq,  e.verb,
          e.text, AckPayload{e.seq, RIG_CODE_OK, static_cast<std::uint8_t>(e.seq + 1), 0, 0},
          true,   e.transmissions};
      done.push_back(std::move(c));
      flight_.pop_front();
    }
    const bool found = !flight_.empty() && flight_.front().seq == ack.next_expected_seq;
    if (found)
      for (auto& e : flight_) e.resend = true;
    if (found) nak_guard_until_s_ = now_s + s_.ack_timeout_s;
    return done;
  }
  // A reply to a line: it and every older line in flight are done (in-order execution).
  std::size_t idx = flight_.size();
  for (std::size_t i = 0; i < flight_.size(); ++i)
    if (flight_[i].seq == ack.seq) idx = i;
  if (idx == flight_.size()) {
    ++stats_.stray_acks;
    return done;
  }
  for (std::size_t i = 0; i <= idx; ++i) {
    Entry& e = flight_.front();
    LineCompletion c{e.seq, e.verb, e.text, ack, i != idx, e.transmissions};
    if (c.implied)
      c.ack = AckPayload{e.seq, RIG_CODE_OK, static_cast<std::uint8_t>(e.seq + 1), 0, 0};
    done.push_back(std::move(c));
    flight_.pop_front();
  }
  nak_guard_until_s_ = -1.0;
  return done;
}

std::optional<double> LineWindow::next_deadline() const {
  std::optional<double> t;
  for (const auto& e : flight_) {
    const double d = e.resend ? e.sent_s : e.sent_s + timeout_of(e);
    if (!t || d < *t) t = d;
  }
  return t;
}

}  // namespace protocols
