#pragma once
// One emulated ATmega328P (an Arduino Uno) in simavr: its firmware, its cycle counter, its UART0
// as byte queues, its pins as edge callbacks stamped with the cycle counter, events scheduled at
// exact cycles, and its TWI bus for an emulated I2C slave. No pseudo-terminal and no wall clock:
// rig/emulator/pty_bridge.h and rig/emulator/firmware_sim.h add those.
#include <cstdint>
#include <deque>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "protocols/rig_protocol.h"

struct avr_t;
struct avr_irq_t;
struct elf_firmware_t;

namespace rig::emulator {

/// The Uno's crystal as the firmware believes it (F_CPU).
inline constexpr double kUnoClockHz = 16e6;

/// A pin of the ATmega328P: its port ('B', 'C', 'D') and bit.
struct PortPin {
  char port;
  int bit;
  friend bool operator==(const PortPin&, const PortPin&) = default;
};
/// Arduino Uno pin number -> ATmega328P port and bit (D0-7: PORTD, D8-13: PORTB, A0-A5 = 14-19:
/// PORTC), the numbering of RIG_PIN_* by the table the firmware compiles from
/// (RIG_UNO_PORT / RIG_UNO_BIT, protocols/rig_protocol.h).
constexpr PortPin uno_pin(int arduino_pin) {
  return PortPin{RIG_UNO_PORT(arduino_pin), RIG_UNO_BIT(arduino_pin)};
}

/// A failure to start the emulated device (ELF unreadable, not an AVR image, ...).
class EmulatorError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// An I2C slave on the TWI bus, byte-level: the emulated master's START with an address, the
/// bytes it writes, the bytes it reads, its STOP. Addresses are 7-bit.
class I2cSlave {
 public:
  virtual ~I2cSlave() = default;
  /// A START (or repeated START) to `address`; true acknowledges (the slave is there).
  virtual bool start(std::uint8_t address, bool read) = 0;
  /// A byte written after an acknowledged write START; true acknowledges.
  virtual bool write(std::uint8_t byte) = 0;
  /// The next byte of an acknowledged read START.
  virtual std::uint8_t read() = 0;
  virtual void stop() = 0;
};

class AvrDevice {
 public:
  using PinCallback = std::function<void(std::uint64_t cycle, bool level)>;

  /// Loads an AVR ELF into an atmega328p at kUnoClockHz. `name` names the device in messages.
  AvrDevice(const std::filesystem::path& elf, std::string name);
  ~AvrDevice();
  AvrDevice(const AvrDevice&) = delete;
  AvrDevice& operator=(const AvrDevice&) = delete;

  const std::string& name() const { return name_; }
  std::uint64_t cycle() const;
  /// Runs instructions until the cycle counter reaches `target` (an instruction in flight may
  /// end a cycle or two beyond it). Returns false once the firmware has stopped for good
  /// (sleeping with interrupts off, a crash).
  bool run_until(std::uint64_t target);
  bool stopped() const;
  /// The RESET pin pulled low and released: the firmware starts again from its reset vector
  /// with its RAM and I/O registers cleared (a watchdog, a brown-out, the reset button).
  /// cycle() keeps counting through it; scheduled events stay.
  void reset();
  int resets() const { return resets_; }

  // ---- UART0
  /// Bytes the host sends: queued, then handed to the UART's receive FIFO while it has room
  /// (simavr's XON/XOFF), so none is dropped however fast they come.
  void uart_send(const std::uint8_t* data, std::size_t n);
  std::size_t uart_pending() const { return to_uart_.size(); }
  /// Every byte handed to the firmware's receive FIFO, as it is handed over (after whatever the
  /// link did to it on the way).
  void on_uart_receive(std::function<void(std::uint8_t byte)> cb) {
    uart_in_observer_ = std::move(cb);
  }
  /// Every byte the firmware transmits, with the cycle it was written to UDR0.
  void on_uart_byte(std::function<void(std::uint64_t cycle, std::uint8_t byte)> cb) {
    uart_out_ = std::move(cb);
  }

  // ---- pins
  /// Output edges of pin `bit` of `port` ('B', 'C', 'D'), stamped with the cycle counter.
  void on_pin(char port, int bit, PinCallback cb);
  void on_pin(PortPin p, PinCallback cb) { on_pin(p.port, p.bit, std::move(cb)); }
  /// Drives an input pin from outside (a switch, an interrupt line).
  /// The level stays on the pin across reset(), as an external circuit's does.
  void set_input(char port, int bit, bool level);
  void set_input(PortPin p, bool level) { set_input(p.port, p.bit, level); }
  /// PORTx and DDRx now.
  std::uint8_t port_register(char port) const;
  std::uint8_t ddr_register(char port) const;
  /// What the firmware reads from PINx now.
  std::uint8_t pin_register(char port) const;

  // ---- events
  /// Calls `fn` when the cycle counter reaches `cycle` (in order; a sleeping core wakes for it).
  void schedule(std::uint64_t cycle, std::function<void()> fn);

  // ---- TWI
  void attach_i2c(I2cSlave* slave);

  // ---- memory
  /// The value of a symbol of the ELF (a RAM address as the AVR addresses it, without the
  /// linker's 0x800000 data offset), if the ELF has it.
  std::optional<std::uint32_t> symbol(std::string_view name) const;
  /// The data space as the AVR addresses it: registers, I/O, SRAM (0x0000 to RAMEND).
  std::span<std::uint8_t> data_space();
  /// The stack pointer (SPH:SPL).
  std::uint16_t stack_pointer() const;

  avr_t* raw() { return avr_; }

 private:
  static void uart_output_hook(avr_irq_t*, std::uint32_t value, void* self);
  static void uart_xon_hook(avr_irq_t*, std::uint32_t, void* self);
  static void uart_xoff_hook(avr_irq_t*, std::uint32_t, void* self);
  static void pin_hook(avr_irq_t* irq, std::uint32_t value, void* param);
  static void twi_hook(avr_irq_t*, std::uint32_t value, void* self);
  static std::uint64_t timer_hook(avr_t*, std::uint64_t when, void* self);
  void flush_uart();
  void arm_timer();

  struct FirmwareImage {
    void operator()(elf_firmware_t* fw) const;  ///< frees what elf_read_firmware allocated
  };

  std::string name_;
  std::unique_ptr<elf_firmware_t, FirmwareImage> firmware_;  ///< its symbols; freed after the core
  avr_t* avr_ = nullptr;
  avr_irq_t* uart_in_ = nullptr;
  bool uart_room_ = false;
  std::deque<std::uint8_t> to_uart_;
  std::function<void(std::uint64_t, std::uint8_t)> uart_out_;
  std::function<void(std::uint8_t)> uart_in_observer_;
  struct PinWatch {
    AvrDevice* self;
    PinCallback cb;
  };
  std::vector<std::unique_ptr<PinWatch>> pins_;
  std::multimap<std::uint64_t, std::function<void()>> events_;
  bool in_timer_ = false;
  I2cSlave* i2c_ = nullptr;
  avr_irq_t* twi_irq_ = nullptr;  ///< ours: [0] to the TWI, [1] from it
  bool i2c_selected_ = false;
  std::uint64_t base_ = 0;  ///< cycles before the last reset (simavr restarts its counter)
  int resets_ = 0;
  std::map<std::pair<char, int>, bool> inputs_;  ///< the levels driven from outside
};

}  // namespace rig::emulator
