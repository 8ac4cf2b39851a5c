#include "rig/emulator/virtual_mpu9250.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "protocols/rig_protocol.h"

namespace rig::emulator {
namespace mpu = protocols::mpu9250;

namespace {
constexpr double kAccelRangeG[4] = {2.0, 4.0, 8.0, 16.0};
constexpr double kGyroRangeDps[4] = {250.0, 500.0, 1000.0, 2000.0};
/// AK8963 single measurement time, typical (AK, "Single measurement mode": 7.2 ms).
constexpr double kAkSingleMeasurementS = 7.2e-3;
constexpr std::uint8_t kPwrSleep = 0x40, kPwrHReset = 0x80;

/// The 16-bit measurement as the 14-bit output gives it (0.6 uT/LSB: a quarter of the counts).
mpu::Ak8963Registers to_14_bit(const mpu::Ak8963Registers& r16) {
  mpu::Ak8963Counts c = mpu::unpack_ak8963(r16);
  for (auto& h : c.h) h = static_cast<std::int16_t>(std::lround(static_cast<double>(h) / 4.0));
  c.st2 = static_cast<std::uint8_t>(c.st2 & ~mpu::kSt2Bitm);
  return mpu::pack(c);
}
}  // namespace

VirtualMpu9250::VirtualMpu9250(const scenario::ImuSettings& base,
                               const env::Environment& environment, std::function<double()> now_s,
                               const devices::ChipMount& mount)
    : base_(base),
      env_(environment),
      earth_(environment.earth()),
      now_s_(std::move(now_s)),
      mount_(mount) {
  reset_registers();
  rebuild_model();
  tick_origin_s_ = 0.0;
}

void VirtualMpu9250::reset_registers() {
  mpu_.fill(0);
  mpu_[mpu_reg::kPwrMgmt1] = 0x01;  // RM: reset value of register 107
  mpu_[mpu_reg::kWhoAmI] = who_am_i_;
  ak_.fill(0);
  ak_[ak_reg::kWia] = ak_wia_;
  ak_[ak_reg::kInfo] = 0x9A;  // AK: device information, a constant the datasheet leaves open
  ak_[ak_reg::kSt2] = mpu::kSt2Bitm;
  next_mag_s_.reset();
  if (int_active_) set_int(false);
}

void VirtualMpu9250::set_identity(std::uint8_t who_am_i, std::uint8_t ak_wia) {
  who_am_i_ = who_am_i;
  ak_wia_ = ak_wia;
  mpu_[mpu_reg::kWhoAmI] = who_am_i;
  ak_[ak_reg::kWia] = ak_wia;
}

double VirtualMpu9250::output_rate_hz() const {
  const int dlpf = mpu_[mpu_reg::kConfig] & 0x07;
  if (dlpf == 0 || dlpf == 7) return 8000.0;  // RM register 25: the divider applies at 1 kHz only
  return 1000.0 / (1.0 + mpu_[mpu_reg::kSmplrtDiv]);
}

void VirtualMpu9250::rebuild_model() {
  scenario::ImuSettings s = base_;
  s.accel_range_g = kAccelRangeG[(mpu_[mpu_reg::kAccelConfig] >> 3) & 3];
  s.gyro_range_dps = kGyroRangeDps[(mpu_[mpu_reg::kGyroConfig] >> 3) & 3];
  s.dlpf_config = mpu_[mpu_reg::kConfig] & 0x07;
  s.rate_hz = output_rate_hz();
  s.mag_rate_hz = 100.0;
  try {
    model_ = std::make_unique<sim::Mpu9250Model>(s, mount_);
  } catch (const std::invalid_argument& e) {
    // Not a setting the model can take: keep sampling as before, and say so.
    std::fprintf(stderr, "virtual MPU-9250: %s; previous configuration kept\n", e.what());
    if (!model_) throw;
  }
  next_tick_ = 0;
  rebuild_pending_ = false;
}

std::vector<ChipEvent> VirtualMpu9250::advance_to(double t_s, const MotionAt& motion) {
  std::vector<ChipEvent> out;
  if (rebuild_pending_) {
    rebuild_model();
    tick_origin_s_ = now_s_();
  }
  const double rate = model_->internal_rate_hz();
  const std::size_t per_output = model_->ticks_per_output();
  const bool sleeping = (mpu_[mpu_reg::kPwrMgmt1] & kPwrSleep) != 0;
  // The AK8963's measurements, in time order with the internal samples (both draw from the
  // model's one random stream, so the order is part of the draw): those before `until`, or at
  // it too when `inclusive`.
  auto measure_mag_until = [&](double until, bool inclusive) {
    while (next_mag_s_ && (inclusive ? *next_mag_s_ <= until : *next_mag_s_ < until)) {
      const double tm = *next_mag_s_;
      const hikz::MotionState m = motion(tm, 0.0);
      const hikz::MagSample ideal{tm, m.q_nb.conjugate() * env_.field.B_n_T};
      ChipEvent e;
      e.kind = ChipEvent::Kind::kMagReady;
      e.t_s = tm;
      e.mag = model_->measure_mag(ideal);
      if ((ak_[ak_reg::kCntl1] & 0x10) == 0) e.mag = to_14_bit(e.mag);
      out.push_back(e);
      const double period = mag_period_s();
      if (period > 0.0)
        *next_mag_s_ += period;
      else
        next_mag_s_.reset();
    }
  };
  for (;;) {
    const double tk = tick_origin_s_ + static_cast<double>(next_tick_) / rate;
    if (tk > t_s) break;
    // A measurement that falls on an internal sample (to rounding) comes after it.
    measure_mag_until(tk - 1e-9, false);
    if (restart_noise_pending_ && next_tick_ % per_output == 0) {
      // A new model from the same settings and seed, its tick 0 here: the output grid goes on,
      // and the magnetometer's next measurement is one period from here.
      rebuild_model();
      tick_origin_s_ = tk;
      if (next_mag_s_ && mag_period_s() > 0.0) next_mag_s_ = tk + mag_period_s();
      restart_noise_pending_ = false;
      ++noise_restarts_;
    }
    // Each internal sample is the motion averaged over the internal period, as the sensing
    // element and its oversampling ADC integrate it. A point sample of the 40 kHz table physics
    // aliased the carriage's step staircase (an acceleration kick of w^2 x one step at every step,
    // 8 kHz at 0.1 m/s, commensurate with 1 kHz) into a slowly wandering bias of up to
    // 0.1 m/s^2: measured on exp1, a cruise at 0.1 m/s read as 0.128 m/s when integrated, and
    // eskf closed the 0.2 m move to 17-27 mm where the sim rig's smooth motion gives 5 mm.
    hikz::ImuSample ideal = hikz::ideal_imu(motion(tk, 1.0 / rate), earth_);
    ideal.t_s = tk;
    model_->feed(ideal);
    if (next_tick_ % per_output == 0 && !sleeping) {
      ChipEvent e;
      e.kind = ChipEvent::Kind::kDataReady;
      e.t_s = tk;
      e.accel_gyro = model_->accel_gyro_registers();
      out.push_back(e);
    }
    ++next_tick_;
  }
  measure_mag_until(t_s, true);
  std::stable_sort(out.begin(), out.end(),
                   [](const ChipEvent& a, const ChipEvent& b) { return a.t_s < b.t_s; });
  return out;
}

double VirtualMpu9250::mag_period_s() const {
  switch (ak_[ak_reg::kCntl1] & 0x0F) {
    case 0x2:
      return 1.0 / 8.0;  // continuous mode 1
    case 0x6:
      return 1.0 / 100.0;  // continuous mode 2
    default:
      return 0.0;  // single, power-down, fuse ROM: no next measurement
  }
}

void VirtualMpu9250::deliver(const ChipEvent& e) {
  if (e.kind == ChipEvent::Kind::kDataReady) {
    for (std::size_t i = 0; i < e.accel_gyro.size(); ++i)
      mpu_[mpu_reg::kAccelXoutH + i] = e.accel_gyro[i];
    mpu_[mpu_reg::kIntStatus] |= 0x01;  // RAW_DATA_RDY_INT
    ++samples_;
    if (mpu_[mpu_reg::kIntEnable] & 0x01) set_int(true);
  } else {
    if (ak_[ak_reg::kSt1] & ak_reg::kSt1Drdy)
      ak_[ak_reg::kSt1] |= ak_reg::kSt1Dor;  // AK: data overrun
    for (std::size_t i = 0; i < e.mag.size(); ++i) ak_[ak_reg::kHxl + i] = e.mag[i];
    ak_[ak_reg::kSt1] |= ak_reg::kSt1Drdy;
    ++mag_samples_;
    if ((ak_[ak_reg::kCntl1] & 0x0F) == 0x1)
      ak_[ak_reg::kCntl1] &= 0xF0;  // single: back to power-down
  }
}

void VirtualMpu9250::set_int(bool active) {
  int_active_ = active;
  const bool active_low = (mpu_[mpu_reg::kIntPinCfg] & mpu_reg::kActl) != 0;
  if (int_out_) int_out_(active != active_low);
}

void VirtualMpu9250::end_int_pulse() {
  if (int_active_ && (mpu_[mpu_reg::kIntPinCfg] & mpu_reg::kLatchIntEn) == 0) set_int(false);
}

// ---------------------------------------------------------------- bus

bool VirtualMpu9250::start(std::uint8_t address, bool read) {
  target_ = Target::kNone;
  if (address == RIG_MPU9250_I2C_ADDRESS) target_ = Target::kMpu;
  // The AK8963 sits behind the MPU's auxiliary bus; the host sees it only through the bypass.
  else if (address == mpu::kAk8963I2cAddress && (mpu_[mpu_reg::kIntPinCfg] & mpu_reg::kBypassEn))
    target_ = Target::kAk;
  expect_register_ = !read;
  return target_ != Target::kNone;
}

bool VirtualMpu9250::write(std::uint8_t byte) {
  if (target_ == Target::kNone) return false;
  if (expect_register_) {
    (target_ == Target::kMpu ? pointer_mpu_ : pointer_ak_) = byte;
    expect_register_ = false;
    return true;
  }
  if (target_ == Target::kMpu) {
    write_mpu(pointer_mpu_, byte);
    pointer_mpu_ = static_cast<std::uint8_t>((pointer_mpu_ + 1) & 0x7F);
  } else {
    write_ak(pointer_ak_, byte);
    pointer_ak_ = static_cast<std::uint8_t>((pointer_ak_ + 1) & 0x1F);
  }
  return true;
}

std::uint8_t VirtualMpu9250::read() {
  if (target_ == Target::kMpu) {
    const std::uint8_t v = read_mpu(pointer_mpu_);
    pointer_mpu_ = static_cast<std::uint8_t>((pointer_mpu_ + 1) & 0x7F);
    return v;
  }
  if (target_ == Target::kAk) {
    const std::uint8_t v = read_ak(pointer_ak_);
    pointer_ak_ = static_cast<std::uint8_t>((pointer_ak_ + 1) & 0x1F);
    return v;
  }
  return 0xFF;  // nobody drives SDA
}

void VirtualMpu9250::stop() { target_ = Target::kNone; }

void VirtualMpu9250::write_mpu(std::uint8_t reg, std::uint8_t v) {
  using namespace mpu_reg;
  switch (reg) {
    case kWhoAmI:
    case kIntStatus:
      return;  // read-only
    case kPwrMgmt1:
      if (v & kPwrHReset) {
        reset_registers();
        rebuild_pending_ = true;
        return;
      }
      break;
    default:
      break;
  }
  if (reg >= kAccelXoutH && reg < kAccelXoutH + 14) return;  // read-only
  const std::uint8_t old_pin_cfg = mpu_[kIntPinCfg];
  mpu_[reg] = v;
  if (reg == kSmplrtDiv || reg == kConfig || reg == kGyroConfig || reg == kAccelConfig)
    rebuild_pending_ = true;
  if (reg == kIntPinCfg && ((old_pin_cfg ^ v) & kActl)) set_int(int_active_);  // new polarity
}

std::uint8_t VirtualMpu9250::read_mpu(std::uint8_t reg) {
  using namespace mpu_reg;
  const std::uint8_t v = mpu_[reg];
  const bool any_read_clears = (mpu_[kIntPinCfg] & kIntAnyRd2Clear) != 0;
  if (reg == kIntStatus || any_read_clears) {
    mpu_[kIntStatus] = 0;
    if (int_active_ && (mpu_[kIntPinCfg] & kLatchIntEn)) set_int(false);
  }
  return v;
}

void VirtualMpu9250::write_ak(std::uint8_t reg, std::uint8_t v) {
  if (reg == ak_reg::kCntl2) {
    if (v & 0x01) reset_registers();  // SRST: the MPU keeps its registers, the AK resets
    return;
  }
  if (reg != ak_reg::kCntl1 && reg != 0x0C) return;  // CNTL1, ASTC writable; the rest read-only
  ak_[reg] = v;
  if (reg != ak_reg::kCntl1) return;
  const double now = now_s_();
  switch (v & 0x0F) {
    case 0x1:
      next_mag_s_ = now + kAkSingleMeasurementS;
      break;
    case 0x2:
    case 0x6:
      next_mag_s_ = now + mag_period_s();
      break;
    default:
      next_mag_s_.reset();
      break;
  }
}

std::uint8_t VirtualMpu9250::read_ak(std::uint8_t reg) {
  if (reg >= ak_reg::kAsax && reg < ak_reg::kAsax + 3) {
    // AK: the fuse ROM is read in fuse ROM access mode (MODE = 1111); what the registers give
    // in another mode the datasheet does not say: 0 here, so a driver that skips the mode
    // reads no adjustment.
    constexpr std::uint8_t kFuseRomMode = 0x0F;
    if ((ak_[ak_reg::kCntl1] & 0x0F) != kFuseRomMode) return 0;
    return model_->config().asa[reg - ak_reg::kAsax];
  }
  const std::uint8_t v = ak_[reg];
  // AK: DRDY returns to 0 when ST2 or a measurement data register is read; ST2 clears DOR.
  if (reg >= ak_reg::kHxl && reg <= ak_reg::kSt2)
    ak_[ak_reg::kSt1] &= static_cast<std::uint8_t>(~ak_reg::kSt1Drdy);
  if (reg == ak_reg::kSt2) ak_[ak_reg::kSt1] &= static_cast<std::uint8_t>(~ak_reg::kSt1Dor);
  return v;
}

}  // namespace rig::emulator
