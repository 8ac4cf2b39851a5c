#pragma once
// Fault injection in rig-firmware-sim (docs/emulator.md, "Fault injection"): byte faults and
// silences on the pty bridges, unplugging a port, resetting an AVR, a stalled stepper, limit
// switches driven by the axis position, a dead MPU-9250. Each fault's start and end, with the
// emulated time on the table controller's clock, goes to a log of JSON lines, flushed line by
// line, so a test can measure what the host did about it from the emulator's own truth.
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "protocols/frame.h"
#include "rig/emulator/firmware_sim.h"
#include "rig/emulator/pty_bridge.h"
#include "rig/scenario/fault_spec.h"

namespace rig::emulator {

class FaultInjector {
 public:
  /// `announce` is told each event worth a line on stdout (a port plugged back).
  FaultInjector(FirmwareSim& sim, PtyBridge& table_port, PtyBridge& imu_port,
                std::vector<scenario::FaultSpec> faults, const std::filesystem::path& log,
                std::function<void(const std::string& json_line)> announce = {});
  FaultInjector(const FaultInjector&) = delete;
  FaultInjector& operator=(const FaultInjector&) = delete;
  ~FaultInjector();

  /// After every quantum: starts and ends the timed faults, follows the limit switches.
  void on_quantum();
  /// Writes the counters (bytes corrupted, dropped, duplicated, silenced; frames each device
  /// sent; pulses missed) to the log.
  void finish();

  struct Counters {
    std::uint64_t bytes = 0, corrupted = 0, dropped = 0, duplicated = 0, silenced = 0;
  };
  /// Per device (0 table, 1 IMU) and direction (0 to the host, 1 to the device).
  const Counters& counters(int device, int direction) const { return counters_[device][direction]; }
  /// Valid frames a device sent (its counter restarts at HELLO and at a reset: repeats count).
  std::uint64_t frames_sent(int device) const {
    return clean_[device].stats().frames + clean_[device].stats().duplicates;
  }
  std::uint64_t missed_steps() const { return missed_steps_; }

 private:
  struct Active {
    scenario::FaultSpec spec;
    std::mt19937_64 rng;
    bool begun = false, ended = false;
    bool limit_closed = false;
  };
  double start_of(const Active& a) const;
  bool active(const Active& a, double t) const;
  void filter(int device, int direction, std::vector<std::uint8_t>& bytes);
  void log(const Active* a, const std::string& event, const std::string& extra_json = "");
  PtyBridge& port(int device) { return device == 0 ? table_port_ : imu_port_; }

  FirmwareSim& sim_;
  PtyBridge &table_port_, &imu_port_;
  std::vector<Active> faults_;
  std::ofstream log_;
  std::function<void(const std::string&)> announce_;
  Counters counters_[2][2];
  protocols::FrameDecoder clean_[2];  ///< what each device sent before any fault touched it
  std::uint64_t missed_steps_ = 0;
  double last_from_host_s_[2] = {-1.0, -1.0}, last_from_host_table_us_[2] = {-1.0, -1.0};
  /// Wall-clock seconds (steady clock, since the injector began) of the host's last byte: the
  /// log carries both time lines, so a test can tell the host's and the links' part of a delay
  /// (wall) from the firmware's (emulated), whatever the emulator's pace.
  double last_from_host_wall_s_[2] = {-1.0, -1.0};
  std::chrono::steady_clock::time_point wall_epoch_ = std::chrono::steady_clock::now();
  double wall_s() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_epoch_).count();
  }
  bool finished_ = false;
};

}  // namespace rig::emulator
