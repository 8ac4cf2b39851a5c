#pragma once
// The IMU streamer over a DeviceLink (protocols/README.md section 7): IMUCFG, MAGCFG, STREAM,
// and the raw IMU_SAMPLE / MAG_SAMPLE frames, decoded at the end of the run with the final
// run's time base (protocols/device_time_base.h: the streamer's own stamps, scaled to the rig's
// reference clock) through protocols/mpu9250_registers.h and rig/devices/mpu9250_decoder.h.
#include <cstdint>
#include <optional>
#include <vector>

#include "protocols/device_time_base.h"
#include "rig/devices/mpu9250_decoder.h"
#include "rig/run/recording.h"
#include "rig/serial/device_link.h"

namespace rig::serial {

struct ImuStreamSettings {
  protocols::mpu9250::AccelFullScale accel_fs = protocols::mpu9250::AccelFullScale::k4g;
  protocols::mpu9250::GyroFullScale gyro_fs = protocols::mpu9250::GyroFullScale::k500dps;
  std::uint8_t dlpf_cfg = 1;
  std::uint8_t smplrt_div = 1;  ///< 1 kHz / (1 + div): 500 Hz
  std::uint8_t mag_mode = 6;    ///< AK8963 CNTL1 mode 6: 100 Hz continuous
  std::uint8_t mag_bits = 16;
  devices::ChipMount mount = devices::ChipMount::flat_x_forward_z_up();
  double heartbeat_interval_s = 0.200;  ///< real-time HEARTBEAT while streaming
  /// While streaming, no IMU_SAMPLE for this long fails the link.
  double stall_timeout_s = kImuStallTimeoutS;
};

class ImuSource {
 public:
  ImuSource(DeviceLink& link, ImuStreamSettings s = {});
  ~ImuSource();

  /// IMUCFG and MAGCFG; checks the IMU_CONFIG the device returns (ranges, WHO_AM_I, ASA).
  void configure();
  void start();
  /// STREAM 0 (bounded wait for its ACK); never throws when `quiet`.
  void stop(bool quiet = false);
  /// The samples from the time base's t0_s on (its seconds), shifted so that t0_s is 0.
  Recording recording(const protocols::DeviceTimeBase& time, double t0_s) const;
  const std::optional<protocols::ImuConfigPayload>& device_config() const { return config_; }
  std::uint64_t imu_samples() const { return imu_.size(); }
  std::uint64_t mag_samples() const { return mag_.size(); }
  /// Samples missing from gaps in sample_index (the streamer's own counter).
  std::uint64_t index_gaps() const { return index_gaps_; }

 private:
  void on_frame(const protocols::Frame& f, double t);
  void heartbeat_tick();
  void watchdog_tick();
  struct RawImu {
    std::int64_t ticks;
    protocols::mpu9250::AccelGyroRegisters regs;
  };
  struct RawMag {
    std::int64_t ticks;
    protocols::mpu9250::Ak8963Registers regs;
  };
  DeviceLink& link_;
  ImuStreamSettings s_;
  std::optional<protocols::ImuConfigPayload> config_;
  int config_frames_ = 0;
  std::vector<RawImu> imu_;
  std::vector<RawMag> mag_;
  std::optional<std::uint16_t> last_index_;
  std::uint64_t index_gaps_ = 0;
  std::shared_ptr<bool> alive_ = std::make_shared<bool>(true);
  boost::asio::steady_timer heartbeat_, watchdog_;
  bool streaming_ = false;
  double last_sample_s_ = 0.0;
};

}  // namespace rig::serial
