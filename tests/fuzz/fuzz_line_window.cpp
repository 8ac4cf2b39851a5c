// The host's retransmission window (protocols/line_window.h) driven by a fuzzed script of
// events: lines queued (any verb the grammar allows, any arguments, PDATA blocks), time passing,
// and ACKs with any seq, code and next-expected seq (late, repeated, NAKs, strays). Properties:
// lines complete exactly once and in the order they were queued; no line is sent more than
// max_retries + 1 times, and a lost window sends nothing; what is in flight fits the device's
// receive buffer (a line longer than it goes alone); a window with lines in flight has a
// deadline.
#include <fuzzer/FuzzedDataProvider.h>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <stdexcept>
#include <string>
#include <vector>

#include "protocols/command_line.h"
#include "protocols/line_window.h"
#include "tests/fuzz/fuzz_check.h"

RIG_FUZZ_TARGET(line_window) {
  FuzzedDataProvider in(data, size);
  protocols::LineWindowSettings s;
  s.max_retries = in.ConsumeIntegralInRange<int>(0, 8);
  s.rx_buffer_bytes = in.ConsumeIntegralInRange<std::size_t>(1, 256);
  protocols::LineWindow w(s);
  std::deque<std::uint8_t> outstanding;  // queued, not yet completed, oldest first
  double now_s = 0.0;
  static const char* const kVerbs[] = {"HELLO", "MOVE",   "HOME", "STOP",
                                       "CLOCK", "STATUS", "PLAY", "X9"};
  int steps = 0;
  while (in.remaining_bytes() > 0 && ++steps < 2000) {
    switch (in.ConsumeIntegralInRange<int>(0, 4)) {
      case 0: {  // a command
        std::vector<std::int32_t> args(in.ConsumeIntegralInRange<std::size_t>(0, RIG_MAX_ARGS));
        for (auto& a : args) a = in.ConsumeIntegral<std::int32_t>();
        const std::uint8_t before = w.next_seq();
        try {
          outstanding.push_back(w.queue(kVerbs[in.ConsumeIntegralInRange<int>(0, 7)], args));
          RIG_FUZZ_CHECK(outstanding.back() == before &&
                         w.next_seq() == static_cast<std::uint8_t>(before + 1));
        } catch (const std::invalid_argument&) {
          // a line longer than RIG_MAX_LINE: refused before it is queued, and it takes no seq
          RIG_FUZZ_CHECK(w.next_seq() == before);
        }
        break;
      }
      case 1: {  // a PDATA block
        std::vector<std::int16_t> samples(
            in.ConsumeIntegralInRange<std::size_t>(0, protocols::kPdataMaxSamples));
        for (auto& v : samples) v = in.ConsumeIntegral<std::int16_t>();
        const std::uint8_t before = w.next_seq();
        try {
          outstanding.push_back(w.queue_pdata(in.ConsumeIntegral<std::int32_t>(), samples));
        } catch (const std::invalid_argument&) {
          RIG_FUZZ_CHECK(samples.empty() &&
                         w.next_seq() == before);  // refused, not sent as a line the device rejects
        }
        break;
      }
      case 2: {  // time passes and the window writes
        now_s += in.ConsumeFloatingPointInRange<double>(0.0, 0.5);
        const bool was_lost = w.lost();
        const auto lines = w.to_send(now_s);
        if (was_lost) RIG_FUZZ_CHECK(lines.empty());
        for (const auto& l : lines)
          RIG_FUZZ_CHECK(protocols::parse_line(l).status == protocols::LineStatus::kOk);
        RIG_FUZZ_CHECK(w.in_flight_bytes() <=
                       std::max<std::size_t>(s.rx_buffer_bytes, RIG_MAX_LINE));
        if (w.lost()) RIG_FUZZ_CHECK(w.lost_line().has_value());
        if (w.in_flight_bytes() > 0 && !w.lost()) RIG_FUZZ_CHECK(w.next_deadline().has_value());
        break;
      }
      case 3: {  // an ACK, of any kind
        protocols::AckPayload ack;
        ack.seq = in.ConsumeIntegral<std::uint8_t>();
        ack.code = in.ConsumeIntegralInRange<std::uint8_t>(0, 12);
        ack.next_expected_seq = in.ConsumeIntegral<std::uint8_t>();
        ack.info = in.ConsumeIntegral<std::uint16_t>();
        if (in.ConsumeBool() && !outstanding.empty()) {  // most ACKs answer a line in flight
          ack.seq = outstanding[in.ConsumeIntegralInRange<std::size_t>(0, outstanding.size() - 1)];
          ack.next_expected_seq = static_cast<std::uint8_t>(ack.seq + 1);
        }
        for (const auto& c : w.on_ack(ack, now_s)) {
          RIG_FUZZ_CHECK(!outstanding.empty() && c.seq == outstanding.front());
          RIG_FUZZ_CHECK(c.transmissions >= 1 && c.transmissions <= s.max_retries + 1);
          outstanding.pop_front();
        }
        break;
      }
      case 4: {  // a HELLO reset
        w.reset(in.ConsumeIntegral<std::uint8_t>());
        outstanding.clear();
        RIG_FUZZ_CHECK(w.idle() && !w.lost());
        break;
      }
    }
    // 256 seqs wrap: the window's own bookkeeping cannot tell lines apart beyond that.
    if (outstanding.size() > 200) {
      w.reset(w.next_seq());
      outstanding.clear();
    }
    RIG_FUZZ_CHECK(w.stats().retransmissions <=
                   w.stats().lines * static_cast<std::uint64_t>(s.max_retries));
  }
  return 0;
}
