#pragma once
// The table controller ELF on the emulated Uno, with the host side of the line protocol.
#include <gtest/gtest.h>

#include <string>

#include "firmware/emulated_uno.h"
#include "protocols/messages.h"
#include "protocols/rig_protocol.h"

namespace rig_test {

struct Ack {
  std::uint8_t seq = 0, code = 0xFF, next_expected = 0;
  std::uint16_t info = 0;
  std::size_t index = 0;  ///< index in frames()
};

/// The ACK of frame `index` of frames() (through the protocol's decoder: fails on another type
/// or length).
inline Ack parse_ack(const Frame& f, std::size_t index) {
  const auto a = protocols::decode_ack(f);
  if (!a) throw std::runtime_error("frame " + std::to_string(index) + " is not an ACK");
  return Ack{a->seq, a->code, a->next_expected_seq, a->info, index};
}

struct Event {
  std::uint32_t t_us;
  std::uint8_t event, axis, cmd_seq, code;
  std::int32_t position;
  std::uint32_t steps;
};

inline Event parse_event(const Frame& f) {
  const auto e = protocols::decode_event(f);
  if (!e) throw std::runtime_error("an EVENT frame of the wrong length");
  return Event{e->t_us, e->event, e->axis, e->cmd_seq, e->code, e->position_steps, e->step_count};
}

class TableDevice {
 public:
  TableDevice() : sim(std::string(RIG_FIRMWARE_DIR) + "/table_controller.elf") {
    for (int pin : {RIG_PIN_STEP0, RIG_PIN_DIR0, RIG_PIN_STEP1, RIG_PIN_DIR1, RIG_PIN_ENABLE})
      sim.watch_pin(uno_pin(pin));
    for (int pin : {RIG_PIN_LIMIT_MIN0, RIG_PIN_LIMIT_MAX0, RIG_PIN_LIMIT_MIN1, RIG_PIN_LIMIT_MAX1})
      sim.set_pin(uno_pin(pin), true);  // switches open
    sim.run_for_us(2000);               // boot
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
    const Ack a = command("CONFIG " + std::to_string(axis) + " " + std::to_string(min) + " " +
                          std::to_string(max) + " " + std::to_string(rate) + " " +
                          std::to_string(accel) + " " + std::to_string(flags));
    ASSERT_EQ(a.code, RIG_CODE_OK);
  }

  std::vector<Event> events(std::size_t from = 0) {
    std::vector<Event> out;
    const auto& f = sim.frames();
    for (std::size_t i = from; i < f.size(); ++i)
      if (f[i].type == RIG_FRAME_EVENT) out.push_back(parse_event(f[i]));
    return out;
  }

  /// Runs until an EVENT of kind `event` for `axis` arrives after frame `from`.
  std::optional<Event> wait_event(std::uint8_t event, std::size_t from, double timeout_us) {
    std::optional<Event> found;
    sim.run_until(
        [&] {
          const auto& f = sim.frames();
          for (std::size_t i = from; i < f.size(); ++i)
            if (f[i].type == RIG_FRAME_EVENT && parse_event(f[i]).event == event) {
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
    const PortPin step_pin = uno_pin(axis == 0 ? RIG_PIN_STEP0 : RIG_PIN_STEP1);
    const PortPin dir_pin = uno_pin(axis == 0 ? RIG_PIN_DIR0 : RIG_PIN_DIR1);
    std::vector<std::pair<std::uint64_t, int>> out;
    bool dir_high = false;
    for (const PinEdge& e : sim.edges()) {
      if (e.pin == dir_pin) dir_high = e.high;
      if (e.pin == step_pin && e.high) out.emplace_back(e.cycle, dir_high ? 1 : -1);
    }
    return out;
  }

  EmulatedUno sim;
  unsigned seq = 0;
};

}  // namespace rig_test
