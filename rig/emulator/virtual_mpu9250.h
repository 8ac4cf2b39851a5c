#pragma once
// A virtual MPU-9250 (I2C 0x68) with its AK8963 (0x0C, reachable once the MPU's bypass is on),
// answering the emulated firmware's TWI transactions. The register contents come from the
// register-level sensor model (rig/sim/mpu9250_model.h: errors, DLPF, sample-rate divider,
// quantisation, the AK8963's axes and ASA), rebuilt whenever the firmware changes the full
// scales, the DLPF or SMPLRT_DIV, and fed with the physical motion at the chip's own sampling
// instants. The data-ready interrupt and the AK8963's DRDY follow the configured rates.
//
// Register map: RM-MPU-9250A-00 ("RM"); AK8963 datasheet ("AK").
#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <vector>

#include "hikz/motion.h"
#include "rig/emulator/avr_device.h"
#include "rig/env/site.h"
#include "rig/scenario/scenario.h"
#include "rig/sim/mpu9250_model.h"

namespace rig::emulator {

namespace mpu_reg {
inline constexpr std::uint8_t kSmplrtDiv = 0x19, kConfig = 0x1A, kGyroConfig = 0x1B,
                              kAccelConfig = 0x1C, kAccelConfig2 = 0x1D, kIntPinCfg = 0x37,
                              kIntEnable = 0x38, kIntStatus = 0x3A, kAccelXoutH = 0x3B,
                              kUserCtrl = 0x6A, kPwrMgmt1 = 0x6B, kPwrMgmt2 = 0x6C, kWhoAmI = 0x75;
inline constexpr std::uint8_t kWhoAmIValue = 0x71;
// INT_PIN_CFG bits (RM register 55)
inline constexpr std::uint8_t kActl = 0x80, kLatchIntEn = 0x20, kIntAnyRd2Clear = 0x10,
                              kBypassEn = 0x02;
}  // namespace mpu_reg

namespace ak_reg {
inline constexpr std::uint8_t kWia = 0x00, kInfo = 0x01, kSt1 = 0x02, kHxl = 0x03, kSt2 = 0x09,
                              kCntl1 = 0x0A, kCntl2 = 0x0B, kAsax = 0x10;
inline constexpr std::uint8_t kWiaValue = 0x48;
inline constexpr std::uint8_t kSt1Drdy = 0x01, kSt1Dor = 0x02;
}  // namespace ak_reg

/// A sample the chip will make visible at t_s: accel/gyro registers (data ready) or an AK8963
/// measurement.
struct ChipEvent {
  enum class Kind { kDataReady, kMagReady };
  Kind kind = Kind::kDataReady;
  double t_s = 0.0;
  protocols::mpu9250::AccelGyroRegisters accel_gyro{};
  protocols::mpu9250::Ak8963Registers mag{};
};

class VirtualMpu9250 final : public I2cSlave {
 public:
  /// The IMU's motion at t_s, with its acceleration and angular rate averaged over the window_s
  /// before it (one internal sample of the chip's ADC; 0: the instant).
  using MotionAt = std::function<hikz::MotionState(double t_s, double window_s)>;

  /// `base` gives everything the registers do not (errors and their seed, temperature);
  /// `now_s` tells the chip the physical time of a bus transaction (mode changes start there).
  VirtualMpu9250(const scenario::ImuSettings& base, const env::Environment& environment,
                 std::function<double()> now_s,
                 const devices::ChipMount& mount = devices::ChipMount::flat_x_forward_z_up());

  /// Runs the chip's internal sampling up to t_s with the motion the IMU has at each instant;
  /// returns what becomes visible when, in time order, for the caller to deliver() at exactly
  /// those instants.
  std::vector<ChipEvent> advance_to(double t_s, const MotionAt& motion);
  /// Draws the sensor's errors (noise, bias instability) again from their seed, from the next
  /// output sample on: the data-ready grid and the configuration stay. The emulator calls it when
  /// the streamer starts a stream, so that the samples of a run carry the same draw whatever
  /// the host did, and for how long, before asking for it (the host's setup takes another time
  /// at every run, and on a loaded machine another again). A simulation choice: a real chip's
  /// noise knows nothing of streams, and is no more repeatable than that.
  void restart_noise() { restart_noise_pending_ = true; }
  /// Number of restart_noise() carried out.
  std::uint64_t noise_restarts() const { return noise_restarts_; }
  /// Makes an event visible: latches the registers, sets INT_STATUS / DRDY, drives INT.
  void deliver(const ChipEvent& e);
  /// The INT line: called with the electrical level on every change (ACTL applied).
  void on_int(std::function<void(bool level)> cb) { int_out_ = std::move(cb); }
  /// Length of a non-latched data-ready pulse (RM register 55: 50 us).
  static constexpr double kIntPulseS = 50e-6;
  /// Ends a non-latched pulse (the caller schedules it kIntPulseS after deliver()).
  void end_int_pulse();

  // I2cSlave
  bool start(std::uint8_t address, bool read) override;
  bool write(std::uint8_t byte) override;
  std::uint8_t read() override;
  void stop() override;

  /// The identity the chip answers with: WHO_AM_I (kWhoAmIValue, 0x71, for an MPU-9250) and the
  /// AK8963's WIA (kWiaValue, 0x48). Another value is another chip on the bus (an MPU-6500
  /// answers 0x70), a WIA of 0 a magnetometer that does not answer. Kept across resets.
  void set_identity(std::uint8_t who_am_i, std::uint8_t ak_wia);

  /// The model now in use (what its decoder needs: full scales, ASA, mount).
  const sim::Mpu9250Model& model() const { return *model_; }
  std::uint8_t mpu_register(std::uint8_t reg) const { return mpu_[reg]; }
  std::uint8_t ak_register(std::uint8_t reg) const { return ak_[reg]; }
  /// Output data rate programmed now (1 kHz / (1 + SMPLRT_DIV), or 8 kHz with DLPF_CFG 0/7).
  double output_rate_hz() const;
  /// Number of data-ready events delivered, and AK8963 measurements delivered.
  std::uint64_t samples_delivered() const { return samples_; }
  std::uint64_t mag_samples_delivered() const { return mag_samples_; }

 private:
  void reset_registers();
  void rebuild_model();
  void write_mpu(std::uint8_t reg, std::uint8_t v);
  void write_ak(std::uint8_t reg, std::uint8_t v);
  std::uint8_t read_mpu(std::uint8_t reg);
  std::uint8_t read_ak(std::uint8_t reg);
  void set_int(bool active);
  double mag_period_s() const;

  scenario::ImuSettings base_;
  env::Environment env_;
  hikz::SiteEarth earth_;
  std::function<double()> now_s_;
  devices::ChipMount mount_;
  std::unique_ptr<sim::Mpu9250Model> model_;
  bool rebuild_pending_ = false;
  bool restart_noise_pending_ = false;
  std::uint64_t noise_restarts_ = 0;
  double tick_origin_s_ = 0.0;   ///< time of tick 0 of the current model
  std::uint64_t next_tick_ = 0;  ///< next internal tick to feed
  std::uint8_t who_am_i_ = mpu_reg::kWhoAmIValue, ak_wia_ = ak_reg::kWiaValue;
  std::array<std::uint8_t, 128> mpu_{};
  std::array<std::uint8_t, 32> ak_{};
  // AK8963 measurement schedule
  std::optional<double> next_mag_s_;
  // bus state
  enum class Target { kNone, kMpu, kAk } target_ = Target::kNone;
  bool expect_register_ = false;
  std::uint8_t pointer_mpu_ = 0, pointer_ak_ = 0;
  bool int_active_ = false;
  std::function<void(bool)> int_out_;
  std::uint64_t samples_ = 0, mag_samples_ = 0;
};

}  // namespace rig::emulator
