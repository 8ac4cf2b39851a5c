#pragma once
// A firmware ELF on the product's emulated Uno (rig/emulator/avr_device.h) with what the tests
// read from it: the frames it sends (rig/emulator/uart_frames.h, the protocol codecs), the
// edges of the pins they watch, stamped with the cycle counter, and runs by device time. The
// core runs as fast as the host can (no wall clock); every stamp is an emulated cycle.
#include <algorithm>
#include <cstdint>
#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "protocols/command_line.h"
#include "rig/emulator/avr_device.h"
#include "rig/emulator/uart_frames.h"

namespace rig_test {

using rig::emulator::PortPin;
using rig::emulator::uno_pin;
using Frame = rig::emulator::UartFrame;

/// Emulated cycles per microsecond of the Uno's crystal.
inline constexpr double kCyclesPerUs = rig::emulator::kUnoClockHz / 1e6;

/// A command line "<seq> <body> *XXXX\n" with the protocol's CRC; the body as written, so that
/// a test can send a malformed one.
inline std::string command_line(unsigned seq, std::string_view body) {
  const std::string s = std::to_string(seq) + " " + std::string(body) + " ";
  return s + "*" + protocols::line_crc_hex(s) + "\n";
}

/// One edge of a watched pin.
struct PinEdge {
  std::uint64_t cycle;
  PortPin pin;
  bool high;
};

class EmulatedUno {
 public:
  explicit EmulatedUno(const std::string& elf_path) : device_(elf_path, elf_path), tap_(device_) {}

  rig::emulator::AvrDevice& device() { return device_; }
  std::uint64_t cycle() const { return device_.cycle(); }
  double now_us() const { return static_cast<double>(device_.cycle()) / kCyclesPerUs; }

  /// Queues bytes for the device's UART (delivered at the line rate as its FIFO accepts them).
  void send(std::string_view bytes) {
    device_.uart_send(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
  }
  void send_byte(std::uint8_t b) { device_.uart_send(&b, 1); }

  /// Records the edges of a pin.
  void watch_pin(PortPin p) {
    device_.on_pin(p, [this, p](std::uint64_t cycle, bool level) {
      edges_.push_back(PinEdge{cycle, p, level});
    });
  }
  const std::vector<PinEdge>& edges() const { return edges_; }
  void clear_edges() { edges_.clear(); }
  /// Drives an input pin from outside (a switch to ground: false = closed).
  void set_pin(PortPin p, bool high) { device_.set_input(p, high); }

  /// Runs the emulator for `us` microseconds of device time.
  void run_for_us(double us) {
    run_to(device_.cycle() + static_cast<std::uint64_t>(us * kCyclesPerUs));
  }
  /// Runs until `done()` is true or `timeout_us` of device time passed, asking every 100 us;
  /// returns done().
  bool run_until(const std::function<bool()>& done, double timeout_us) {
    const std::uint64_t end =
        device_.cycle() + static_cast<std::uint64_t>(timeout_us * kCyclesPerUs);
    constexpr auto kPoll = static_cast<std::uint64_t>(100 * kCyclesPerUs);
    while (device_.cycle() < end) {
      if (done()) return true;
      run_to(std::min<std::uint64_t>(end, device_.cycle() + kPoll));
    }
    return done();
  }

  /// Frames so far. A byte outside a frame is counted (stray_bytes()); a bad CRC or length
  /// throws: the firmware must never send one.
  const std::vector<Frame>& frames() const {
    if (tap_.stats().crc_errors != 0 || tap_.stats().bad_length != 0)
      throw std::runtime_error("the firmware sent a frame with a bad CRC or length");
    return tap_.frames();
  }
  std::size_t stray_bytes() const { return static_cast<std::size_t>(tap_.stats().skipped_bytes); }

  /// Waits for the next frame of `type` after index `from` of frames(); returns its index.
  std::optional<std::size_t> wait_frame(std::uint8_t type, std::size_t from, double timeout_us) {
    std::optional<std::size_t> found;
    run_until(
        [&] {
          const auto& f = frames();
          for (std::size_t i = from; i < f.size(); ++i)
            if (f[i].type == type) {
              found = i;
              return true;
            }
          return false;
        },
        timeout_us);
    return found;
  }

 private:
  void run_to(std::uint64_t cycle) {
    if (!device_.run_until(cycle)) throw std::runtime_error("AVR stopped (crashed or done)");
  }

  rig::emulator::AvrDevice device_;
  rig::emulator::UartFrameTap tap_;
  std::vector<PinEdge> edges_;
};

}  // namespace rig_test
