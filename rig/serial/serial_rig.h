#pragma once
// The `serial` rig: a table controller and an IMU streamer on serial ports (real boards, or
// the firmware in simavr on ptys). Scenario steps become table commands; the executed ground
// truth is built from what the table reports (EVENT device times mapped to host time, step
// counts), with the trapezoid of the commanded profile between MOTION_START and MOTION_DONE.
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "protocols/device_time_base.h"
#include "rig/run/rig_backend.h"
#include "rig/scenario/fault_spec.h"
#include "rig/serial/device_link.h"
#include "rig/serial/imu_source.h"
#include "rig/serial/rig_config.h"

namespace rig::serial {

struct SerialRigOptions {
  std::string table_port;  ///< path or USB serial number (overrides the rig config)
  std::string imu_port;
  std::string rig_config;  ///< YAML file, optional
  LinkSettings link;
  std::string kind = "serial";
  /// When set, the shaker's truth of sine and playback steps comes from it instead of the
  /// commanded shape (firmware-sim: the emulator's --truth-out, the IMU's simulated motion).
  /// Called once after the run; its t_s are on the table controller's clock (device
  /// microseconds / 1e6, unwrapped), which the rig maps onto the run's time base.
  std::function<std::vector<hikz::MotionState>()> shaker_truth;
  /// Extra facts for rig_info (the emulator's command line, ...).
  std::map<std::string, std::string> extra_info;
  /// When set, every byte read from each device is captured there as it arrives
  /// (raw_table.rcap, raw_imu.rcap: rig/serial/raw_capture.h).
  std::filesystem::path run_folder;
  /// `disk` faults (rig/scenario/fault_spec.h): every write of the raw captures takes their
  /// delay while they are on (firmware-sim's --fault; the emulator gets the others).
  std::vector<scenario::FaultSpec> disk_faults;
  /// An alarm the table controller still holds when a run starts may be cleared (UNLOCK) only
  /// when this answers yes (rig/serial/table_driver.h). Unset: the run is refused.
  std::function<bool(const std::string& alarm)> clear_latched_alarm;
  /// The clock the recording's seconds are scaled to (protocols/device_time_base.h): the host's
  /// on real tables (better than an Uno's resonator), the table controller's on firmware-sim
  /// (the emulator's physics clock, whatever the host's load).
  protocols::TimeReference time_reference = protocols::TimeReference::kHost;
};

inline constexpr const char* kTableCaptureName = "raw_table.rcap";
inline constexpr const char* kImuCaptureName = "raw_imu.rcap";

class SerialRig final : public RigBackend {
 public:
  explicit SerialRig(SerialRigOptions o) : o_(std::move(o)) {}
  std::string kind() const override { return o_.kind; }
  void set_run_folder(const std::filesystem::path& folder) override { o_.run_folder = folder; }
  RunRecording execute(const scenario::Scenario& scenario, std::uint64_t seed) override;

  /// The table commands of a scenario, checked before anything moves: throws RigError naming
  /// the step (file, line) that this rig cannot execute (tilt) or whose axis is missing.
  static void check_scenario(const scenario::Scenario& s, const RigConfig& c);

 private:
  SerialRigOptions o_;
};

/// Fills rig_info with a link's device identity, statistics and clock fit under `prefix.`.
void describe_link(const DeviceLink& link, const std::string& prefix,
                   std::map<std::string, std::string>& info);

}  // namespace rig::serial
