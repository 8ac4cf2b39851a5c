#pragma once
// Test harness for the Arduino firmwares: runs an ELF in libsimavr (ATmega328P at 16 MHz),
// feeds bytes into UART0 through its input IRQ (no pty), captures what it transmits, records
// pin edges stamped with the emulated cycle counter, and can hang an I2C slave on the TWI.
// Test-only; the product's emulator process lives in rig/emulator.
#include <simavr/avr_ioport.h>
#include <simavr/avr_twi.h>
#include <simavr/avr_uart.h>
#include <simavr/sim_avr.h>
#include <simavr/sim_elf.h>
#include <simavr/sim_irq.h>

#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "protocols/crc16.h"

namespace rig_test {

inline constexpr double kAvrHz = 16e6;

/// One edge of a watched pin.
struct PinEdge {
  std::uint64_t cycle;
  char port;
  std::uint8_t pin;
  bool high;
};

/// One device -> host frame as decoded by the tests' own reader.
struct Frame {
  std::uint8_t type = 0;
  std::uint16_t seq = 0;
  std::vector<std::uint8_t> payload;
  std::uint64_t cycle = 0;  ///< emulated cycle when its last byte left the UART
};

inline std::uint32_t le32(const std::vector<std::uint8_t>& p, std::size_t at) {
  return static_cast<std::uint32_t>(p.at(at)) | static_cast<std::uint32_t>(p.at(at + 1)) << 8 |
         static_cast<std::uint32_t>(p.at(at + 2)) << 16 | static_cast<std::uint32_t>(p.at(at + 3)) << 24;
}
inline std::uint16_t le16(const std::vector<std::uint8_t>& p, std::size_t at) {
  return static_cast<std::uint16_t>(p.at(at) | p.at(at + 1) << 8);
}

/// A command line "<seq> <body> *XXXX\n" with the protocol's CRC (computed by the host codec).
inline std::string command_line(unsigned seq, std::string_view body) {
  std::string s = std::to_string(seq) + " " + std::string(body) + " ";
  const auto crc = protocols::crc16_ccitt(
      std::span<const std::uint8_t>(reinterpret_cast<const std::uint8_t*>(s.data()), s.size()));
  char tail[8];
  std::snprintf(tail, sizeof tail, "*%04X\n", crc);
  return s + tail;
}

class AvrHarness {
 public:
  explicit AvrHarness(const std::string& elf_path) {
    elf_firmware_t& firmware = firmware_;
    if (elf_read_firmware(elf_path.c_str(), &firmware) != 0) throw std::runtime_error("cannot read " + elf_path);
    std::strcpy(firmware.mmcu, "atmega328p");
    firmware.frequency = 16000000;
    avr_ = avr_make_mcu_by_name("atmega328p");
    if (avr_ == nullptr) throw std::runtime_error("simavr has no atmega328p");
    avr_init(avr_);
    avr_->log = LOG_ERROR;
    avr_load_firmware(avr_, &firmware);
    avr_->frequency = 16000000;
    // run as fast as the host can: no wall-clock sync while the firmware sleeps (stamps come
    // from the emulated cycle counter anyway)
    avr_->sleep = [](avr_t*, avr_cycle_count_t) {};
    const std::uint32_t uart = AVR_IOCTL_UART_GETIRQ('0');
    std::uint32_t flags = 0;
    avr_ioctl(avr_, AVR_IOCTL_UART_GET_FLAGS('0'), &flags);
    flags &= ~static_cast<std::uint32_t>(AVR_UART_FLAG_STDIO);  // no echo of the device's bytes on stdout
    avr_ioctl(avr_, AVR_IOCTL_UART_SET_FLAGS('0'), &flags);
    uart_in_ = avr_io_getirq(avr_, uart, UART_IRQ_INPUT);
    avr_irq_register_notify(avr_io_getirq(avr_, uart, UART_IRQ_OUTPUT), &AvrHarness::on_uart_out, this);
    avr_irq_register_notify(avr_io_getirq(avr_, uart, UART_IRQ_OUT_XON), &AvrHarness::on_xon, this);
    avr_irq_register_notify(avr_io_getirq(avr_, uart, UART_IRQ_OUT_XOFF), &AvrHarness::on_xoff, this);
  }
  ~AvrHarness() {
    avr_terminate(avr_);
    std::free(avr_);
    // what elf_read_firmware() allocated (the AVR copied the flash image)
    std::free(firmware_.flash);
    std::free(firmware_.eeprom);
    std::free(firmware_.fuse);
    std::free(firmware_.lockbits);
    for (std::uint32_t i = 0; i < firmware_.symbolcount; ++i) std::free(firmware_.symbol[i]);
    std::free(firmware_.symbol);
  }
  AvrHarness(const AvrHarness&) = delete;
  AvrHarness& operator=(const AvrHarness&) = delete;

  avr_t* avr() { return avr_; }
  /// Value of a symbol of the ELF (RAM addresses as the AVR sees them, without simavr's
  /// 0x800000 data offset), if the ELF has it.
  std::optional<std::uint32_t> symbol(std::string_view name) const {
    for (std::uint32_t i = 0; i < firmware_.symbolcount; ++i)
      if (name == firmware_.symbol[i]->symbol) return firmware_.symbol[i]->addr & 0xFFFFu;
    return std::nullopt;
  }
  /// The stack pointer (SPH:SPL).
  std::uint16_t stack_pointer() const { return static_cast<std::uint16_t>(avr_->data[0x5D] | avr_->data[0x5E] << 8); }
  std::uint64_t cycle() const { return avr_->cycle; }
  double now_us() const { return static_cast<double>(avr_->cycle) / 16.0; }

  /// Queues bytes for the device's UART (delivered at the line rate as its FIFO accepts them).
  void send(std::string_view bytes) {
    for (char c : bytes) pending_.push_back(static_cast<std::uint8_t>(c));
  }
  void send_byte(std::uint8_t b) { pending_.push_back(b); }
  std::size_t pending_bytes() const { return pending_.size(); }

  /// Records the edges of a pin ('B', 'C' or 'D', bit 0-7).
  static std::uint32_t port_irq(char port) {
    return static_cast<std::uint32_t>(AVR_IOCTL_IOPORT_GETIRQ(static_cast<unsigned char>(port)));
  }
  void watch_pin(char port, std::uint8_t pin) {
    auto* w = new Watch{this, port, pin};
    watches_.emplace_back(w);
    avr_irq_register_notify(avr_io_getirq(avr_, port_irq(port), pin), &AvrHarness::on_pin, w);
  }
  const std::vector<PinEdge>& edges() const { return edges_; }
  void clear_edges() { edges_.clear(); }

  /// Drives an input pin from outside (a switch to ground: false = closed).
  void set_pin(char port, std::uint8_t pin, bool high) {
    avr_raise_irq(avr_io_getirq(avr_, port_irq(port), pin), high ? 1u : 0u);
  }

  /// Runs the emulator for `us` microseconds of device time.
  void run_for_us(double us) { run_until_cycle(avr_->cycle + static_cast<std::uint64_t>(us * 16.0)); }

  /// Runs until `done()` is true or `timeout_us` of device time passed; returns done().
  bool run_until(const std::function<bool()>& done, double timeout_us) {
    const std::uint64_t end = avr_->cycle + static_cast<std::uint64_t>(timeout_us * 16.0);
    while (avr_->cycle < end) {
      if (done()) return true;
      run_until_cycle(std::min<std::uint64_t>(end, avr_->cycle + 1600));  // check every 100 us
    }
    return done();
  }

  /// Frames decoded so far (CRC checked; a bad CRC throws: the firmware must never send one).
  std::vector<Frame>& frames() {
    decode();
    return frames_;
  }
  /// Bytes outside frames (should stay empty).
  std::size_t stray_bytes() const { return stray_; }

  /// Waits for the next frame of `type` after index `from` of frames(); returns its index.
  std::optional<std::size_t> wait_frame(std::uint8_t type, std::size_t from, double timeout_us) {
    std::optional<std::size_t> found;
    run_until(
        [&] {
          auto& f = frames();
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
  struct Watch {
    AvrHarness* self;
    char port;
    std::uint8_t pin;
  };

  void run_until_cycle(std::uint64_t end) {
    while (avr_->cycle < end) {
      if (xon_ && !pending_.empty()) {
        avr_raise_irq(uart_in_, pending_.front());
        pending_.pop_front();
      }
      const int state = avr_run(avr_);
      if (state == cpu_Done || state == cpu_Crashed) throw std::runtime_error("AVR stopped (crashed or done)");
    }
  }

  void decode() {
    std::size_t i = 0;
    while (i < out_.size()) {
      if (out_[i] != 0xA5) {
        ++stray_;
        ++i;
        continue;
      }
      if (i + 2 > out_.size()) break;
      const std::size_t len = out_[i + 1];
      if (len > 60) throw std::runtime_error("frame length > 60");
      if (i + 7 + len > out_.size()) break;
      const auto crc = protocols::crc16_ccitt(std::span<const std::uint8_t>(out_.data() + i + 1, 4 + len));
      const std::uint16_t sent = static_cast<std::uint16_t>(out_[i + 5 + len] | out_[i + 6 + len] << 8);
      if (crc != sent) throw std::runtime_error("frame with a bad CRC");
      Frame f;
      f.type = out_[i + 2];
      f.seq = static_cast<std::uint16_t>(out_[i + 3] | out_[i + 4] << 8);
      f.payload.assign(out_.begin() + static_cast<std::ptrdiff_t>(i + 5),
                       out_.begin() + static_cast<std::ptrdiff_t>(i + 5 + len));
      f.cycle = out_cycles_[i + 6 + len];
      frames_.push_back(std::move(f));
      i += 7 + len;
    }
    out_.erase(out_.begin(), out_.begin() + static_cast<std::ptrdiff_t>(i));
    out_cycles_.erase(out_cycles_.begin(), out_cycles_.begin() + static_cast<std::ptrdiff_t>(i));
  }

  static void on_uart_out(avr_irq_t*, std::uint32_t value, void* param) {
    auto* self = static_cast<AvrHarness*>(param);
    self->out_.push_back(static_cast<std::uint8_t>(value));
    self->out_cycles_.push_back(self->avr_->cycle);
  }
  static void on_xon(avr_irq_t*, std::uint32_t, void* param) { static_cast<AvrHarness*>(param)->xon_ = true; }
  static void on_xoff(avr_irq_t*, std::uint32_t, void* param) { static_cast<AvrHarness*>(param)->xon_ = false; }
  static void on_pin(avr_irq_t*, std::uint32_t value, void* param) {
    auto* w = static_cast<Watch*>(param);
    w->self->edges_.push_back(PinEdge{w->self->avr_->cycle, w->port, w->pin, value != 0});
  }

  elf_firmware_t firmware_{};
  avr_t* avr_ = nullptr;
  avr_irq_t* uart_in_ = nullptr;
  bool xon_ = true;
  std::deque<std::uint8_t> pending_;
  std::vector<std::uint8_t> out_;
  std::vector<std::uint64_t> out_cycles_;
  std::vector<Frame> frames_;
  std::size_t stray_ = 0;
  std::vector<PinEdge> edges_;
  std::vector<std::unique_ptr<Watch>> watches_;
};

}  // namespace rig_test
