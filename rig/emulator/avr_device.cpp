#include "rig/emulator/avr_device.h"

#include <cstdlib>
#include <cstring>
#include <new>

extern "C" {
#include <simavr/avr_ioport.h>
#include <simavr/avr_twi.h>
#include <simavr/avr_uart.h>
#include <simavr/sim_avr.h>
#include <simavr/sim_elf.h>
#include <simavr/sim_io.h>
}

namespace rig::emulator {
namespace {

/// simavr's AVR_IOCTL_DEF(a, b, c, d), spelled without its sign-converting macro.
constexpr std::uint32_t ioctl_def(char a, char b, char c, char d) {
  return (static_cast<std::uint32_t>(static_cast<unsigned char>(a)) << 24) |
         (static_cast<std::uint32_t>(static_cast<unsigned char>(b)) << 16) |
         (static_cast<std::uint32_t>(static_cast<unsigned char>(c)) << 8) |
         static_cast<std::uint32_t>(static_cast<unsigned char>(d));
}
constexpr std::uint32_t kUart0 = ioctl_def('u', 'a', 'r', '0');
constexpr std::uint32_t kUart0SetFlags = ioctl_def('u', 'a', 's', '0');
constexpr std::uint32_t kTwi0 = ioctl_def('t', 'w', 'i', 0);
std::uint32_t ioport(char port) { return ioctl_def('i', 'o', 'g', port); }
std::uint32_t ioport_state(char port) { return ioctl_def('i', 'o', 's', port); }

avr_ioport_state_t port_state(avr_t* avr, char port) {
  avr_ioport_state_t s{};
  avr_ioctl(avr, ioport_state(port), &s);
  return s;
}

/// simavr's default sleep callback waits on the wall clock; pacing is the caller's business
/// (rig/emulator/firmware_sim.h), so a sleeping core only skips cycles.
void no_wall_clock_sleep(avr_t*, avr_cycle_count_t) {}

void quiet_logger(avr_t*, const int, const char*, va_list) {}

}  // namespace

AvrDevice::AvrDevice(const std::filesystem::path& elf, std::string name) : name_(std::move(name)) {
  static const bool logger_set = [] {
    avr_global_logger_set(quiet_logger);
    return true;
  }();
  (void)logger_set;
  if (!std::filesystem::is_regular_file(elf))
    throw EmulatorError(name_ + ": firmware " + elf.string() + " is not a file");
  firmware_.reset(static_cast<elf_firmware_t*>(std::calloc(1, sizeof(elf_firmware_t))));
  if (!firmware_) throw std::bad_alloc();
  if (elf_read_firmware(elf.c_str(), firmware_.get()) != 0 || firmware_->flashsize == 0)
    throw EmulatorError(name_ + ": " + elf.string() + " is not an AVR ELF image with code");
  avr_ = avr_make_mcu_by_name("atmega328p");
  if (!avr_) throw EmulatorError(name_ + ": simavr has no atmega328p core");
  avr_init(avr_);
  avr_load_firmware(avr_, firmware_.get());
  avr_->frequency = static_cast<std::uint32_t>(kUnoClockHz);
  avr_->sleep = no_wall_clock_sleep;
  avr_->log = LOG_NONE;

  // UART0: binary, no console copy, no wall-clock sleep when the firmware polls.
  std::uint32_t flags = 0;
  avr_ioctl(avr_, kUart0SetFlags, &flags);
  uart_in_ = avr_io_getirq(avr_, kUart0, UART_IRQ_INPUT);
  avr_irq_register_notify(avr_io_getirq(avr_, kUart0, UART_IRQ_OUTPUT), uart_output_hook, this);
  avr_irq_register_notify(avr_io_getirq(avr_, kUart0, UART_IRQ_OUT_XON), uart_xon_hook, this);
  avr_irq_register_notify(avr_io_getirq(avr_, kUart0, UART_IRQ_OUT_XOFF), uart_xoff_hook, this);
}

AvrDevice::~AvrDevice() {
  if (avr_) {
    avr_terminate(avr_);
    std::free(avr_);
  }
  // firmware_ goes after the core: simavr's trace may point at its symbols
}

void AvrDevice::FirmwareImage::operator()(elf_firmware_t* fw) const {
  // avr_load_firmware copied the images into the core; the buffers stay elf_read_firmware's
  std::free(fw->flash);
  std::free(fw->eeprom);
  std::free(fw->fuse);
  std::free(fw->lockbits);
  for (std::uint32_t i = 0; i < fw->symbolcount; ++i) std::free(fw->symbol[i]);
  std::free(fw->symbol);
  std::free(fw);
}

std::uint64_t AvrDevice::cycle() const { return avr_->cycle + base_; }

void AvrDevice::reset() {
  // simavr's avr_reset restarts the cycle counter and drops the cycle timers; this device's
  // cycle keeps counting (the lock-step loop and every stamp use it) and its events stay.
  const std::uint64_t now = cycle();
  avr_reset(avr_);
  base_ = now - avr_->cycle;
  // avr_reset clears the PIN registers, but simavr's pin IRQs remember the last level raised
  // and drop a raise of the same value: an open switch (high) would read closed after a
  // reset. Drive every external level again through its opposite.
  for (const auto& [pin, level] : inputs_) {
    avr_irq_t* irq = avr_io_getirq(avr_, ioport(pin.first), pin.second);
    avr_raise_irq(irq, level ? 0u : 1u);
    avr_raise_irq(irq, level ? 1u : 0u);
  }
  to_uart_.clear();   // a line in flight is lost with the receiver's state
  uart_room_ = true;  // the receive FIFO is empty after a reset
  arm_timer();
  ++resets_;
}

bool AvrDevice::stopped() const { return avr_->state == cpu_Done || avr_->state == cpu_Crashed; }

bool AvrDevice::run_until(std::uint64_t target) {
  if (stopped()) return false;
  // A sleeping core jumps to its next cycle timer; this event bounds the jump at the target.
  if (cycle() < target) schedule(target, [] {});
  flush_uart();
  while (cycle() < target) {
    const int state = avr_run(avr_);
    if (state == cpu_Done || state == cpu_Crashed) return false;
    flush_uart();
  }
  return true;
}

// ---------------------------------------------------------------- UART

void AvrDevice::uart_send(const std::uint8_t* data, std::size_t n) {
  to_uart_.insert(to_uart_.end(), data, data + n);
  flush_uart();
}

void AvrDevice::flush_uart() {
  // XOFF is raised from inside avr_raise_irq when the byte filled the FIFO: stop there.
  while (uart_room_ && !to_uart_.empty()) {
    const std::uint8_t b = to_uart_.front();
    to_uart_.pop_front();
    if (uart_in_observer_) uart_in_observer_(b);
    avr_raise_irq(uart_in_, b);
  }
}

void AvrDevice::uart_output_hook(avr_irq_t*, std::uint32_t value, void* self) {
  auto* d = static_cast<AvrDevice*>(self);
  if (d->uart_out_) d->uart_out_(d->cycle(), static_cast<std::uint8_t>(value));
}

void AvrDevice::uart_xon_hook(avr_irq_t*, std::uint32_t, void* self) {
  auto* d = static_cast<AvrDevice*>(self);
  d->uart_room_ = true;
  d->flush_uart();
}

void AvrDevice::uart_xoff_hook(avr_irq_t*, std::uint32_t, void* self) {
  static_cast<AvrDevice*>(self)->uart_room_ = false;
}

// ---------------------------------------------------------------- pins

void AvrDevice::on_pin(char port, int bit, PinCallback cb) {
  pins_.push_back(std::make_unique<PinWatch>(PinWatch{this, std::move(cb)}));
  avr_irq_register_notify(avr_io_getirq(avr_, ioport(port), bit), pin_hook, pins_.back().get());
}

void AvrDevice::pin_hook(avr_irq_t*, std::uint32_t value, void* param) {
  auto* w = static_cast<PinWatch*>(param);
  w->cb(w->self->cycle(), (value & 1u) != 0);
}

void AvrDevice::set_input(char port, int bit, bool level) {
  inputs_[{port, bit}] = level;
  avr_raise_irq(avr_io_getirq(avr_, ioport(port), bit), level ? 1u : 0u);
}

std::uint8_t AvrDevice::port_register(char port) const {
  return static_cast<std::uint8_t>(port_state(avr_, port).port);
}
std::uint8_t AvrDevice::ddr_register(char port) const {
  return static_cast<std::uint8_t>(port_state(avr_, port).ddr);
}
std::uint8_t AvrDevice::pin_register(char port) const {
  return static_cast<std::uint8_t>(port_state(avr_, port).pin);
}

// ---------------------------------------------------------------- events

void AvrDevice::schedule(std::uint64_t cycle, std::function<void()> fn) {
  events_.emplace(cycle, std::move(fn));
  // Inside the timer hook, its return value re-arms the timer for the earliest event.
  if (!in_timer_) arm_timer();
}

void AvrDevice::arm_timer() {
  if (events_.empty()) return;
  const std::uint64_t when = events_.begin()->first;
  const std::uint64_t now = cycle();
  // Registering the same timer and parameter again moves it (simavr cancels the old slot).
  avr_cycle_timer_register(avr_, when > now ? when - now : 1, timer_hook, this);
}

std::uint64_t AvrDevice::timer_hook(avr_t* avr, std::uint64_t, void* self) {
  auto* d = static_cast<AvrDevice*>(self);
  d->in_timer_ = true;
  while (!d->events_.empty() && d->events_.begin()->first <= avr->cycle + d->base_) {
    auto fn = std::move(d->events_.begin()->second);
    d->events_.erase(d->events_.begin());
    fn();
  }
  d->in_timer_ = false;
  // Returning an absolute cycle re-arms this timer there; 0 retires it.
  return d->events_.empty()
             ? 0
             : std::max<std::uint64_t>(d->events_.begin()->first - d->base_, avr->cycle + 1);
}

// ---------------------------------------------------------------- memory

std::optional<std::uint32_t> AvrDevice::symbol(std::string_view name) const {
  for (std::uint32_t i = 0; i < firmware_->symbolcount; ++i)
    if (name == firmware_->symbol[i]->symbol) return firmware_->symbol[i]->addr & 0xFFFFu;
  return std::nullopt;
}

std::span<std::uint8_t> AvrDevice::data_space() {
  return {avr_->data, static_cast<std::size_t>(avr_->ramend) + 1u};
}

std::uint16_t AvrDevice::stack_pointer() const {
  constexpr std::size_t kSpl = 0x5D, kSph = 0x5E;  // SPL, SPH in the data space
  return static_cast<std::uint16_t>(avr_->data[kSpl] | avr_->data[kSph] << 8);
}

// ---------------------------------------------------------------- TWI

void AvrDevice::attach_i2c(I2cSlave* slave) {
  i2c_ = slave;
  if (twi_irq_) return;
  static const char* names[2] = {"8>rig.i2c.out", "32<rig.i2c.in"};
  twi_irq_ = avr_alloc_irq(&avr_->irq_pool, 0, 2, names);
  avr_irq_register_notify(twi_irq_ + TWI_IRQ_OUTPUT, twi_hook, this);
  avr_connect_irq(twi_irq_ + TWI_IRQ_INPUT, avr_io_getirq(avr_, kTwi0, TWI_IRQ_INPUT));
  avr_connect_irq(avr_io_getirq(avr_, kTwi0, TWI_IRQ_OUTPUT), twi_irq_ + TWI_IRQ_OUTPUT);
}

void AvrDevice::twi_hook(avr_irq_t*, std::uint32_t value, void* self) {
  auto* d = static_cast<AvrDevice*>(self);
  if (!d->i2c_) return;
  avr_twi_msg_irq_t v{};
  v.u.v = value;
  const auto msg = static_cast<unsigned>(v.u.twi.msg);
  const auto addr = static_cast<std::uint8_t>(v.u.twi.addr);
  avr_irq_t* to_twi = d->twi_irq_ + TWI_IRQ_INPUT;
  if (msg & TWI_COND_STOP) {
    if (d->i2c_selected_) d->i2c_->stop();
    d->i2c_selected_ = false;
  }
  if (msg & TWI_COND_START) {
    // The address byte as the master sent it: 7-bit address, then R/W.
    d->i2c_selected_ = d->i2c_->start(static_cast<std::uint8_t>(addr >> 1), (addr & 1u) != 0);
    if (d->i2c_selected_) avr_raise_irq(to_twi, avr_twi_irq_msg(TWI_COND_ACK, addr, 1));
    return;
  }
  if (!d->i2c_selected_) return;
  if (msg & TWI_COND_WRITE) {
    const bool ack = d->i2c_->write(static_cast<std::uint8_t>(v.u.twi.data));
    if (ack) avr_raise_irq(to_twi, avr_twi_irq_msg(TWI_COND_ACK, addr, 1));
  } else if (msg & TWI_COND_READ) {
    avr_raise_irq(to_twi, avr_twi_irq_msg(TWI_COND_READ, addr, d->i2c_->read()));
  }
}

}  // namespace rig::emulator
