#pragma once
// The table controller ELF in the harness, with the host side of the line protocol.
#include <gtest/gtest.h>

#include <string>

#include "protocols/rig_protocol.h"
#include "support/avr_harness.h"

namespace rig_test {

/// Arduino pin number -> (port, bit) of the ATmega328P.
inline char pin_port(int arduino_pin) { return arduino_pin < 8 ? 'D' : (arduino_pin < 14 ? 'B' : 'C'); }
inline std::uint8_t pin_bit(int arduino_pin) {
  return static_cast<std::uint8_t>(arduino_pin < 8 ? arduino_pin : (arduino_pin < 14 ? arduino_pin - 8 : arduino_pin - 14));
}

struct Ack {
  std::uint8_t seq = 0, code = 0xFF, next_expected = 0;
  std::uint16_t info = 0;
  std::size_t index = 0;  ///< index in frames()
};

inline Ack parse_ack(const Frame& f, std::size_t index) {
  Ack a;
  a.seq = f.payload.at(0);
  a.code = f.payload.at(1);
  a.next_expected = f.payload.at(2);
  a.info = le16(f.payload, 4);
  a.index = index;
  return a;
}

struct Event {
  std::uint32_t t_us;
  std::uint8_t event, axis, cmd_seq, code;
  std::int32_t position;
  std::uint32_t steps;
};

inline Event parse_event(const Frame& f) {
  return Event{le32(f.payload, 0), f.payload.at(4), f.payload.at(5), f.payload.at(6), f.payload.at(7),
               static_cast<std::int32_t>(le32(f.payload, 8)), le32(f.payload, 12)};
}

class TableDevice {
 public:
  TableDevice() : sim(std::string(RIG_FIRMWARE_DIR) + "/table_controller.elf") {
    for (int pin : {RIG_PIN_STEP0, RIG_PIN_DIR0, RIG_PIN_STEP1, RIG_PIN_DIR1, RIG_PIN_ENABLE})
      sim.watch_pin(pin_port(pin), pin_bit(pin));
    for (int pin : {RIG_PIN_LIMIT_MIN0, RIG_PIN_LIMIT_MAX0, RIG_PIN_LIMIT_MIN1, RIG_PIN_LIMIT_MAX1})
      sim.set_pin(pin_port(pin), pin_bit(pin), true);  // switches open
    sim.run_for_us(2000);  // boot
  }

  /// Sends raw bytes and waits for the ACK carrying `seq` (after frame index `from`).
  std::optional<Ack> wait_ack(std::size_t from, double timeout_us = 20000) {
    const auto i = sim.wait_frame(RIG_FRAME_ACK, from, timeout_us);
    if (!i) return std::nullopt;
    return parse_ack(sim.frames()[*i], *i);
  }

  /// Sends "<next seq> body" and returns its ACK (fails the test when none comes).
  Ack command(const std::string& body) {
    const std::size_t from = sim.frames().size();
    sim.send(command_line(seq, body));
    const auto ack = wait_ack(from);
    EXPECT_TRUE(ack.has_value()) << "no ACK for " << body;
    EXPECT_EQ(ack ? ack->seq : 0xFFFF, seq) << body;
    seq = (seq + 1) & 0xFF;
    return ack.value_or(Ack{});
  }

  void hello() {
    const Ack a = command("HELLO " + std::to_string(RIG_PROTOCOL_VERSION));
    ASSERT_EQ(a.code, RIG_CODE_OK);
  }

  /// Configures axis a: travel [min, max], limits, flags.
  void configure(int axis, int min, int max, int rate, int accel, int flags = 0) {
    const Ack a = command("CONFIG " + std::to_string(axis) + " " + std::to_string(min) + " " + std::to_string(max) +
                          " " + std::to_string(rate) + " " + std::to_string(accel) + " " + std::to_string(flags));
    ASSERT_EQ(a.code, RIG_CODE_OK);
  }

  std::vector<Event> events(std::size_t from = 0) {
    std::vector<Event> out;
    auto& f = sim.frames();
    for (std::size_t i = from; i < f.size(); ++i)
      if (f[i].type == RIG_FRAME_EVENT) out.push_back(parse_event(f[i]));
    return out;
  }

  /// Runs until an EVENT of kind `event` for `axis` arrives after frame `from`.
  std::optional<Event> wait_event(std::uint8_t event, std::size_t from, double timeout_us) {
    std::optional<Event> found;
    sim.run_until(
        [&] {
          auto& f = sim.frames();
          for (std::size_t i = from; i < f.size(); ++i)
            if (f[i].type == RIG_FRAME_EVENT && f[i].payload.at(4) == event) {
              found = parse_event(f[i]);
              return true;
            }
          return false;
        },
        timeout_us);
    return found;
  }

  /// Rising edges of STEP of `axis` with the DIR level at that time: (cycle, +1/-1).
  std::vector<std::pair<std::uint64_t, int>> steps(int axis) const {
    const int step_pin = axis == 0 ? RIG_PIN_STEP0 : RIG_PIN_STEP1;
    const int dir_pin = axis == 0 ? RIG_PIN_DIR0 : RIG_PIN_DIR1;
    std::vector<std::pair<std::uint64_t, int>> out;
    bool dir_high = false;
    for (const PinEdge& e : sim.edges()) {
      if (e.port == pin_port(dir_pin) && e.pin == pin_bit(dir_pin)) dir_high = e.high;
      if (e.port == pin_port(step_pin) && e.pin == pin_bit(step_pin) && e.high)
        out.emplace_back(e.cycle, dir_high ? 1 : -1);
    }
    return out;
  }

  AvrHarness sim;
  unsigned seq = 0;
};

}  // namespace rig_test
