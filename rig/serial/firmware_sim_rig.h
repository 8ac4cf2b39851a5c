#pragma once
// The `firmware-sim` rig: the real firmware ELFs in the simavr emulator process
// `rig-firmware-sim`, whose UARTs are ptys; the host talks to them with the serial rig exactly
// as to hardware. The shaker's truth is the emulator's --truth-out file (the simulated motion
// of the IMU on the structure), placed on the host time base with the table's clock fit.
#include <filesystem>
#include <string>

#include "rig/serial/serial_rig.h"

namespace rig::serial {

struct FirmwareSimOptions {
  std::filesystem::path emulator;      ///< empty: $RIG_FIRMWARE_SIM, else next to the rig binary
  std::filesystem::path firmware_dir;  ///< empty: $RIG_FIRMWARE_DIR, else the build tree
  std::string rig_config;              ///< optional, as for the serial rig
  double startup_timeout_s = 10.0;     ///< bound on waiting for the emulator's JSON line
  /// Faults to inject (`rig run --fault`), on top of the scenario's `faults:` (docs/emulator.md).
  std::vector<scenario::FaultSpec> faults;
  /// After a fault the emulator runs on for this long of emulated time before it is stopped,
  /// so that its truth shows how the tables came to rest (the dead-man needs 1 s + braking).
  double after_fault_s = 1.5;
};

/// The emulator's files kept in the run folder.
inline constexpr const char* kEmulatorTruthName = "emulator_truth.csv";
inline constexpr const char* kEmulatorFaultLogName =
    "emulator_faults.jsonl";  ///< rig-firmware-sim --fault-log

class FirmwareSimRig final : public RigBackend {
 public:
  explicit FirmwareSimRig(FirmwareSimOptions o = {}) : o_(std::move(o)) {}
  std::string kind() const override { return "firmware-sim"; }
  void set_run_folder(const std::filesystem::path& folder) override { run_folder_ = folder; }
  RunRecording execute(const scenario::Scenario& scenario, std::uint64_t seed) override;

  /// Where the emulator and the ELFs are looked for; throws RigError listing every place tried.
  std::filesystem::path find_emulator() const;
  std::filesystem::path find_elf(const std::string& name) const;

 private:
  FirmwareSimOptions o_;
  std::filesystem::path run_folder_;
};

/// {"table_port":"/dev/pts/N","imu_port":"/dev/pts/M"} -> the two paths. Throws RigError
/// quoting the line when it is not that.
std::pair<std::string, std::string> parse_emulator_ports(const std::string& line);

/// Reads a truth CSV (columns t, px, py, pz, vx, vy, vz, ax, ay, az, qw, qx, qy, qz as
/// run_writer's truth.csv; extra columns ignored; missing v/a/q columns are zero/identity).
std::vector<hikz::MotionState> read_truth_csv(const std::filesystem::path& file);

/// The time of the last complete row of an emulator truth file (its t_us in s), -1 if none.
double last_truth_time_s(const std::filesystem::path& file);
/// Waits until the emulator's truth file has advanced by emulated_s (at most wall_timeout_s).
void wait_emulated(const std::filesystem::path& truth, double emulated_s, double wall_timeout_s);

}  // namespace rig::serial
