// The virtual MPU-9250 and AK8963 as a fixture firmware reads them over the emulated TWI.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "hikz/rotation.h"
#include "protocols/mpu9250_registers.h"
#include "rig/emulator/firmware_sim.h"

namespace rig::emulator {
namespace {
namespace mpu = protocols::mpu9250;
using hikz::Mat3;
using hikz::Vec3;

/// A chip with no errors at all, at rest on a tilted mount: the known motion.
scenario::Scenario tilted_error_free_scenario() {
  scenario::Scenario s;
  s.tables.linear.present = true;
  s.mount.on = scenario::MountOn::kLinear;
  s.mount.rpy_rad = Vec3(0.3, -0.2, 0.5);
  sim::ImuErrorSettings e;
  e.gyro = sim::InertialSensorErrors{};
  e.accel = sim::InertialSensorErrors{};
  e.mag_noise_sigma_T = 0.0;
  e.mag_residual_hard_iron_sigma_T = 0.0;
  e.mag_residual_soft_iron_sigma = 0.0;
  s.imu.errors = e;
  return s;
}

struct Readout {
  std::vector<std::uint8_t> hello;
  std::vector<std::pair<std::uint64_t, mpu::AccelGyroRegisters>> imu;  ///< cycle of the last byte
  std::vector<std::pair<std::uint64_t, mpu::Ak8963Registers>> mag;
};

/// Parses the fixture's output: 'W' + 5 bytes, then 'I' + 14 and 'M' + 7.
Readout parse(const std::vector<std::pair<std::uint64_t, std::uint8_t>>& bytes) {
  Readout r;
  std::size_t i = 0;
  auto need = [&](std::size_t n) { return i + n < bytes.size(); };
  while (i < bytes.size()) {
    const std::uint8_t tag = bytes[i].second;
    if (tag == 'W' && need(5)) {
      for (std::size_t k = 1; k <= 5; ++k) r.hello.push_back(bytes[i + k].second);
      i += 6;
    } else if (tag == 'I' && need(14)) {
      mpu::AccelGyroRegisters regs{};
      for (std::size_t k = 0; k < 14; ++k) regs[k] = bytes[i + 1 + k].second;
      r.imu.emplace_back(bytes[i + 14].first, regs);
      i += 15;
    } else if (tag == 'M' && need(7)) {
      mpu::Ak8963Registers regs{};
      for (std::size_t k = 0; k < 7; ++k) regs[k] = bytes[i + 1 + k].second;
      r.mag.emplace_back(bytes[i + 7].first, regs);
      i += 8;
    } else {
      break;  // incomplete tail
    }
  }
  return r;
}

class EmulatorVirtualMpu9250 : public ::testing::Test {
 protected:
  // One 0.3 s run serves every test of the suite.
  static void SetUpTestSuite() {
    sc_ = tilted_error_free_scenario();
    FirmwareSimOptions o;
    o.imu_elf = EMULATOR_FIXTURE_DIR "/imu_reader.elf";
    o.pace = false;
    o.imu_clock_ppm = 50.0;
    sim_ = std::make_unique<FirmwareSim>(sc_, o);
    sim_->imu()->on_uart_byte([](std::uint64_t c, std::uint8_t b) { bytes_.emplace_back(c, b); });
    sim_->imu()->on_pin('D', 2, [](std::uint64_t c, bool level) {
      if (level) int_rises_.push_back(c);
    });
    if (!sim_->run_until(0.3)) throw std::runtime_error("the IMU fixture stopped");
    r_ = parse(bytes_);
    env_ = env::make_environment(sc_.site);
    // Expected readings from the mount alone (at rest, heading 0: C_nb = C_pb), in chip axes:
    // the default mount is b = [x, -y, -z]_chip, its own inverse.
    const Mat3 C_bn = hikz::quat_from_euler(sc_.mount.rpy_rad).toRotationMatrix().transpose();
    const Mat3 C_cb = Vec3(1.0, -1.0, -1.0).asDiagonal();
    f_chip_ = C_cb * C_bn * Vec3(0.0, 0.0, -env_.gravity_mps2);
    m_chip_ = C_cb * C_bn * env_.field.B_n_T;
  }
  static void TearDownTestSuite() { sim_.reset(); }
  static inline scenario::Scenario sc_;
  static inline std::unique_ptr<FirmwareSim> sim_;
  static inline std::vector<std::pair<std::uint64_t, std::uint8_t>> bytes_;
  static inline std::vector<std::uint64_t> int_rises_;
  static inline Readout r_;
  static inline env::Environment env_;
  static inline Vec3 f_chip_, m_chip_;
};

TEST_F(EmulatorVirtualMpu9250, AnswersWhoAmIAndGivesTheFuseRomOfTheModel) {
  ASSERT_EQ(r_.hello.size(), 5u);
  EXPECT_EQ(r_.hello[0], 0x71);  // MPU-9250 WHO_AM_I
  EXPECT_EQ(r_.hello[1], 0x48);  // AK8963 WIA
  const auto& asa = sim_->mpu().model().config().asa;
  for (std::size_t k = 0; k < 3; ++k) EXPECT_EQ(r_.hello[2 + k], asa[k]);
}

TEST_F(EmulatorVirtualMpu9250, DataRegistersDecodeToTheKnownMotion) {
  ASSERT_GT(r_.imu.size(), 50u);
  // After the DLPF has settled (the first sample after configuration is the filter's start),
  // each burst read decodes to gravity in the chip's axes within the quantisation.
  const double a_lsb = mpu::kStandardGravity / 8192.0, g_lsb = mpu::kDegToRad / 65.5;
  for (std::size_t i = r_.imu.size() - 20; i < r_.imu.size(); ++i) {
    const mpu::AccelGyroReading x =
        mpu::decode(r_.imu[i].second, mpu::AccelFullScale::k4g, mpu::GyroFullScale::k500dps);
    for (int k = 0; k < 3; ++k) {
      EXPECT_NEAR(x.specific_force_mps2[static_cast<std::size_t>(k)], f_chip_(k), a_lsb)
          << "axis " << k;
      // the Earth's rate (7.3e-5 rad/s) is a quarter of a count at +-500 deg/s
      EXPECT_NEAR(x.omega_radps[static_cast<std::size_t>(k)], 0.0, g_lsb) << "axis " << k;
    }
    EXPECT_NEAR(x.temperature_C, sc_.imu.temperature_C, 1.0 / mpu::kTempLsbPerC);
  }
}

TEST_F(EmulatorVirtualMpu9250, DataReadyComesAtTheProgrammedRateOnTheImuCrystal) {
  // SMPLRT_DIV = 1: 500 Hz. INT rises every 2 ms of physical time, which is 2 ms x 16 MHz x
  // (1 + 50 ppm) = 32001.6 cycles of the IMU's clock: each edge lands on the first
  // instruction boundary at or after its cycle (AVR instructions take up to 5 cycles, the
  // interrupt entry 4), and over 100 periods the mean is exact.
  ASSERT_GT(int_rises_.size(), 100u);
  const std::size_t first = int_rises_.size() - 101;
  for (std::size_t i = first + 1; i < int_rises_.size(); ++i) {
    const double d = static_cast<double>(int_rises_[i] - int_rises_[i - 1]);
    EXPECT_NEAR(d, 32001.6, 5.0) << i;
  }
  EXPECT_NEAR(static_cast<double>(int_rises_.back() - int_rises_[first]), 3200160.0, 5.0);
  // AND after its set-up the firmware got one sample per interrupt: 100 in 0.2 s
  const std::uint64_t from = FirmwareSim::cycles_at(0.1, 50.0);
  std::size_t rises = 0, samples = 0;
  for (auto c : int_rises_) rises += c > from ? 1u : 0u;
  for (const auto& x : r_.imu) samples += x.first > from ? 1u : 0u;
  EXPECT_NEAR(static_cast<double>(rises), 100.0, 1.0);
  EXPECT_NEAR(static_cast<double>(samples), static_cast<double>(rises), 1.0);
}

TEST_F(EmulatorVirtualMpu9250, MagnetometerAxesAreSwappedAndInvertedEndToEnd) {
  // 100 Hz DRDY: about 20 measurements in the last 0.2 s
  std::size_t late = 0;
  for (const auto& m : r_.mag) late += m.first > FirmwareSim::cycles_at(0.1, 50.0) ? 1u : 0u;
  EXPECT_NEAR(static_cast<double>(late), 20.0, 1.0);
  ASSERT_FALSE(r_.mag.empty());
  const mpu::Ak8963Registers regs = r_.mag.back().second;
  const auto& asa = sim_->mpu().model().config().asa;
  // Independent oracle of the convention: the AK8963's raw X count is the field along the
  // accel's Y, its Y along the accel's X, its Z along the accel's -Z (docs/conventions.md),
  // each divided by 0.15 uT and the unit's sensitivity adjustment.
  const mpu::Ak8963Counts c = mpu::unpack_ak8963(regs);
  const Vec3 m_ak(m_chip_.y(), m_chip_.x(), -m_chip_.z());
  for (std::size_t k = 0; k < 3; ++k) {
    const double adj = mpu::ak8963_sensitivity_adjustment(asa[k]);
    EXPECT_NEAR(c.h[k], m_ak(static_cast<int>(k)) / (0.15e-6 * adj), 1.0) << "AK axis " << k;
  }
  EXPECT_TRUE(c.st2 & mpu::kSt2Bitm);  // 16-bit output as programmed
  // AND the host's decoder (which must apply the swap) gives the field back in chip axes
  const mpu::MagReading back = mpu::decode(regs, asa);
  for (int k = 0; k < 3; ++k)
    EXPECT_NEAR(back.b_T[static_cast<std::size_t>(k)], m_chip_(k), 0.15e-6 * 1.5) << "axis " << k;
}

/// A chip with the datasheet's errors, read directly (no firmware): registers written over the
/// bus, the samples taken from advance_to.
struct DirectChip {
  explicit DirectChip(const scenario::Scenario& sc)
      : chip(sc.imu, env::make_environment(sc.site), [this] { return now_s; }) {}
  void write(std::uint8_t address, std::uint8_t reg, std::uint8_t value) {
    chip.start(address, false);
    chip.write(reg);
    chip.write(value);
    chip.stop();
  }
  /// Runs to t_s in 1 ms steps; returns what became visible.
  std::vector<ChipEvent> run_to(double t_s) {
    std::vector<ChipEvent> all;
    const auto rest = [](double, double) { return hikz::MotionState{}; };
    while (now_s < t_s - 1e-12) {
      now_s = std::min(t_s, now_s + 1e-3);
      for (ChipEvent& e : chip.advance_to(now_s, rest)) all.push_back(e);
    }
    return all;
  }
  double now_s = 0.0;
  VirtualMpu9250 chip;
};

TEST(EmulatorVirtualMpu9250Noise, AStreamsSamplesCarryTheSameDrawWhateverCameBeforeIt) {
  // GIVEN two chips of the same unit (same seed), configured at 500 Hz with the AK8963 at 100 Hz
  // at different times, as the streamer does when the host's setup took another time
  scenario::Scenario sc;
  sc.imu.errors.seed = 7;
  DirectChip a(sc), b(sc), c(sc);
  auto configure = [](DirectChip& d, double at_s) {
    d.run_to(at_s);
    d.write(RIG_MPU9250_I2C_ADDRESS, mpu_reg::kSmplrtDiv, 1);  // 1 kHz / 2
    d.write(RIG_MPU9250_I2C_ADDRESS, mpu_reg::kConfig, 1);
    d.write(RIG_MPU9250_I2C_ADDRESS, mpu_reg::kIntPinCfg, mpu_reg::kBypassEn);
    d.write(RIG_AK8963_I2C_ADDRESS, ak_reg::kCntl1, 0x16);  // continuous mode 2, 16 bit
  };
  configure(a, 0.0104);
  configure(b, 0.0373);
  configure(c, 0.0104);
  // WHEN a stream starts at another time of each chip's sampling (c never starts one)
  a.run_to(0.2117);
  b.run_to(0.4551);
  c.run_to(0.2117);
  a.chip.restart_noise();
  b.chip.restart_noise();
  const auto ea = a.run_to(0.2117 + 1.0), eb = b.run_to(0.4551 + 1.0), ec = c.run_to(0.2117 + 1.0);
  // THEN from the restart on both give the same samples, accelerometer, gyro and magnetometer
  auto registers = [](const std::vector<ChipEvent>& ev, ChipEvent::Kind kind) {
    std::vector<std::vector<std::uint8_t>> out;
    for (const ChipEvent& e : ev) {
      if (e.kind != kind) continue;
      if (kind == ChipEvent::Kind::kDataReady)
        out.emplace_back(e.accel_gyro.begin(), e.accel_gyro.end());
      else
        out.emplace_back(e.mag.begin(), e.mag.end());
    }
    return out;
  };
  EXPECT_EQ(a.chip.noise_restarts(), 1u);
  const auto ia = registers(ea, ChipEvent::Kind::kDataReady),
             ib = registers(eb, ChipEvent::Kind::kDataReady);
  const auto ma = registers(ea, ChipEvent::Kind::kMagReady),
             mb = registers(eb, ChipEvent::Kind::kMagReady);
  ASSERT_GE(ia.size(), 499u);
  ASSERT_GE(ma.size(), 99u);
  const std::size_t n = std::min(ia.size(), ib.size()), nm = std::min(ma.size(), mb.size());
  for (std::size_t k = 0; k < n; ++k) ASSERT_EQ(ia[k], ib[k]) << "sample " << k;
  for (std::size_t k = 0; k < nm; ++k) ASSERT_EQ(ma[k], mb[k]) << "magnetometer sample " << k;
  // AND the draw is the restart's, not one that any two chips share: the chip that did not
  // restart gives other samples over the same second
  const auto ic = registers(ec, ChipEvent::Kind::kDataReady);
  std::size_t same = 0;
  for (std::size_t k = 0; k < std::min(n, ic.size()); ++k) same += ia[k] == ic[k] ? 1u : 0u;
  EXPECT_LT(same, n / 10);
  // AND the output grid went on through the restart: 2 ms between samples throughout
  double last_s = -1.0;
  for (const ChipEvent& e : ea) {
    if (e.kind != ChipEvent::Kind::kDataReady) continue;
    if (last_s >= 0.0) {
      EXPECT_NEAR(e.t_s - last_s, 2e-3, 1e-9);
    }
    last_s = e.t_s;
  }
}

}  // namespace
}  // namespace rig::emulator
