#pragma once
// A minimal MPU-9250 (address 0x68) with its AK8963 (0x0C, visible through the I2C bypass) as a
// TWI slave of libsimavr, for the firmware tests: register file, auto-increment, the AK8963's
// fuse ROM and DRDY/ST2 handshake. Test-only (the product's sensor model is in rig/emulator).
#include <simavr/avr_twi.h>
#include <simavr/sim_avr.h>
#include <simavr/sim_irq.h>

#include <array>
#include <cstdint>

namespace rig_test {

class VirtualMpu9250 {
 public:
  explicit VirtualMpu9250(avr_t* avr) {
    static const char* names[2] = {"mpu9250.twi.in", "mpu9250.twi.out"};
    irq_ = avr_alloc_irq(&avr->irq_pool, 0, 2, names);
    avr_irq_register_notify(irq_ + TWI_IRQ_OUTPUT, &VirtualMpu9250::on_twi, this);
    const auto base = static_cast<std::uint32_t>(AVR_IOCTL_TWI_GETIRQ(0));
    avr_connect_irq(irq_ + TWI_IRQ_INPUT, avr_io_getirq(avr, base, TWI_IRQ_INPUT));
    avr_connect_irq(avr_io_getirq(avr, base, TWI_IRQ_OUTPUT), irq_ + TWI_IRQ_OUTPUT);
    mpu[0x75] = 0x71;  // WHO_AM_I
    ak[0x00] = 0x48;   // WIA
    fuse_asa = {0xB0, 0xB1, 0xB2};
  }

  ~VirtualMpu9250() { avr_free_irq(irq_, 2); }
  VirtualMpu9250(const VirtualMpu9250&) = delete;
  VirtualMpu9250& operator=(const VirtualMpu9250&) = delete;

  /// Loads a new accel/temp/gyro sample into registers 0x3B..0x48.
  void set_sample(const std::array<std::uint8_t, 14>& regs) {
    for (std::size_t i = 0; i < 14; ++i) mpu[0x3B + i] = regs[i];
  }
  /// Loads a new magnetometer measurement (HXL..HZH) and sets DRDY.
  void set_mag(const std::array<std::uint8_t, 6>& hx) {
    for (std::size_t i = 0; i < 6; ++i) ak[0x03 + i] = hx[i];
    ak[0x09] = 0x10;  // ST2: BITM = 16-bit output
    ak[0x02] |= 0x01;  // ST1 DRDY
  }

  std::array<std::uint8_t, 128> mpu{};
  std::array<std::uint8_t, 32> ak{};
  std::array<std::uint8_t, 3> fuse_asa{};
  unsigned transactions = 0;

 private:
  bool bypass() const { return (mpu[0x37] & 0x02) != 0; }

  std::uint8_t read(std::uint8_t reg) {
    if (selected_ >> 1 == 0x68) return mpu[reg & 0x7F];
    const std::uint8_t r = reg & 0x1F;
    if (r >= 0x10 && r <= 0x12) return (ak[0x0A] & 0x0F) == 0x0F ? fuse_asa[r - 0x10] : 0;  // fuse ROM mode only
    const std::uint8_t v = ak[r];
    if (r == 0x09) ak[0x02] &= static_cast<std::uint8_t>(~0x01);  // reading ST2 ends the measurement
    return v;
  }
  void write(std::uint8_t reg, std::uint8_t value) {
    if (selected_ >> 1 == 0x68)
      mpu[reg & 0x7F] = value;
    else
      ak[reg & 0x1F] = value;
  }

  static void on_twi(avr_irq_t*, std::uint32_t value, void* param) {
    auto* self = static_cast<VirtualMpu9250*>(param);
    avr_twi_msg_irq_t v;
    v.u.v = value;
    const std::uint8_t msg = static_cast<std::uint8_t>(v.u.twi.msg);
    if (msg & TWI_COND_STOP) self->selected_ = 0;
    if (msg & TWI_COND_START) {
      self->selected_ = 0;
      self->index_ = 0;
      const std::uint8_t addr7 = static_cast<std::uint8_t>(v.u.twi.addr >> 1);
      if (addr7 == 0x68 || (addr7 == 0x0C && self->bypass())) {
        self->selected_ = static_cast<std::uint8_t>(v.u.twi.addr);
        ++self->transactions;
        avr_raise_irq(self->irq_ + TWI_IRQ_INPUT, avr_twi_irq_msg(TWI_COND_ACK, self->selected_, 1));
      }
    }
    if (self->selected_ == 0) return;
    if (msg & TWI_COND_WRITE) {
      avr_raise_irq(self->irq_ + TWI_IRQ_INPUT, avr_twi_irq_msg(TWI_COND_ACK, self->selected_, 1));
      const std::uint8_t data = static_cast<std::uint8_t>(v.u.twi.data);
      if (self->index_++ == 0)
        self->reg_ = data;
      else
        self->write(self->reg_++, data);
    }
    if (msg & TWI_COND_READ) {
      const std::uint8_t data = self->read(self->reg_++);
      avr_raise_irq(self->irq_ + TWI_IRQ_INPUT, avr_twi_irq_msg(TWI_COND_READ, self->selected_, data));
    }
  }

  avr_irq_t* irq_ = nullptr;
  std::uint8_t selected_ = 0, reg_ = 0;
  unsigned index_ = 0;
};

}  // namespace rig_test
