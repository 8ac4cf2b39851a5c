#pragma once
// The `firmware-sim` rig's emulator: the table controller and the IMU streamer firmwares, each
// in its own emulated ATmega328P, advanced in lock-step quanta of physical time; the table's
// STEP/DIR pins drive the table physics, whose motion drives the virtual MPU-9250 on the IMU's
// I2C bus; the emulated time is paced so it never runs ahead of the wall clock.
//
// Time base: physical time t (s) starts at 0 with both resets. A device whose crystal is off by
// e ppm executes 16 MHz x (1 + e 1e-6) cycles per physical second, while its firmware counts
// 16 cycles per microsecond: its clock drifts by e ppm against t, as a real crystal does.
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <vector>

#include "protocols/command_line.h"
#include "rig/emulator/avr_device.h"
#include "rig/emulator/table_physics.h"
#include "rig/emulator/virtual_mpu9250.h"
#include "rig/scenario/scenario.h"
#include "rig/sim/crystal_clock.h"

namespace rig::emulator {

/// A device's crystal in AVR cycles: rig::sim::CrystalClock (offset `ppm`, random walk of
/// `jitter_ppm` per square root of a second) counted at kUnoClockHz.
class DeviceClock {
 public:
  explicit DeviceClock(double ppm = 0.0, double jitter_ppm = 0.0, std::uint64_t seed = 1)
      : clock_(ppm, jitter_ppm, seed) {}
  std::uint64_t cycles_at(double t_s);
  double time_at(std::uint64_t cycle) const;
  /// The crystal error now, ppm.
  double ppm_now() const { return clock_.ppm_now(); }

 private:
  sim::CrystalClock clock_;
};

struct FirmwareSimOptions {
  std::filesystem::path table_elf;  ///< empty: no table controller
  std::filesystem::path imu_elf;    ///< empty: no IMU streamer
  double table_clock_ppm = 0.0;     ///< crystal error of the table controller
  double imu_clock_ppm = 50.0;      ///< crystal error of the IMU streamer
  double table_jitter_ppm = 0.0;    ///< random walk of the table's crystal error, ppm / sqrt(s)
  double imu_jitter_ppm = 0.0;
  std::uint64_t jitter_seed = 1;
  std::uint64_t quantum_cycles = 1000;  ///< lock-step quantum, cycles at 16 MHz (62.5 us)
  bool pace = true;                     ///< never run ahead of the wall clock
  TableGeometry geometry;
  std::filesystem::path truth_out;  ///< empty: no truth file
  double truth_rate_hz = 1000.0;    ///< rows per second of the table device's clock
  std::uint64_t seed = 1;           ///< sensor-model errors
  bool record_steps = false;        ///< keep every STEP edge (tests)
};

/// What the virtual MPU-9250 does (fault injection): answer, NACK every I2C transfer, or stop
/// raising data-ready.
enum class ImuChipState { kWorking, kNack, kNoDataReady };

/// One STEP rising edge as the table controller issued it.
struct StepEdge {
  int axis = 0;
  std::uint64_t cycle = 0;  ///< table device's cycle counter
  int direction = 1;
};

class FirmwareSim {
 public:
  FirmwareSim(const scenario::Scenario& scenario, const FirmwareSimOptions& options);
  ~FirmwareSim();

  AvrDevice* table() { return table_.get(); }
  AvrDevice* imu() { return imu_.get(); }
  VirtualMpu9250& mpu() { return *mpu_; }
  TablePhysics& physics() { return physics_; }
  const std::vector<StepEdge>& step_edges() const { return edges_; }

  /// Physical time reached, s.
  double time_s() const;
  /// Runs quanta until physical time t_s. Returns false if a firmware stopped.
  bool run_until(double t_s);
  /// One quantum. Returns false if a firmware stopped.
  bool run_quantum();
  /// Called after every quantum (the pty bridges pump here).
  void on_quantum(std::function<void()> fn) { after_quantum_ = std::move(fn); }
  /// How far the emulation lags the wall clock now, s (0 when not paced).
  double lag_s() const { return lag_s_; }

  // ---- fault injection (rig/emulator/fault_injector.h)
  /// Called with each STEP pulse before it reaches the physics; false: the motor misses it.
  void set_step_filter(std::function<bool(int axis, double t_s)> f) { step_filter_ = std::move(f); }
  /// Physical time of the table's first STEP pulse, if any yet.
  std::optional<double> first_step_s() const { return first_step_s_; }
  /// Resets a device's AVR; its inputs (switches, INT) are driven again at their levels.
  void reset_device(AvrDevice& device);
  /// Closes (true) or opens a limit switch of an axis (D9-D12, active low) by a fault; the
  /// switch also closes on its own when the axis runs past its end of travel (below).
  void set_limit_switch(int axis, bool max_side, bool closed);
  /// Where an axis's end-of-travel switches sit, m or rad from the power-up position: the
  /// scenario's table limits (linear min_m/max_m, rotary min/max angle, shaker +-stroke/2).
  /// The min switch is closed while the axis is below min, the max one while above max: the
  /// home switch the firmware's HOME seeks, and the hard limits it watches when CONFIG says so.
  double end_of_travel(int axis, bool max_side) const {
    return travel_[static_cast<std::size_t>(2 * axis + (max_side ? 1 : 0))];
  }
  /// Whether a switch pin reads closed now (either an end of travel or a fault).
  bool switch_closed(int axis, bool max_side) const;
  void set_imu_chip_state(ImuChipState s) { chip_state_ = s; }
  ImuChipState imu_chip_state() const { return chip_state_; }

  /// Device cycle at physical time t, and back.
  static std::uint64_t cycles_at(double t_s, double ppm);
  static double time_at(std::uint64_t cycle, double ppm);

 private:
  void wire_table();
  void wire_imu();
  void write_truth();
  /// Follows the command lines the IMU streamer receives, as its firmware parses and sequences
  /// them, to restart the chip's noise at every stream it starts.
  void watch_imu_command(std::uint8_t byte);

  FirmwareSimOptions o_;
  DeviceClock table_clock_, imu_clock_;
  TablePhysics physics_;
  std::unique_ptr<AvrDevice> table_, imu_;
  std::unique_ptr<VirtualMpu9250> mpu_;
  std::string imu_line_;
  protocols::DeviceSequencer imu_sequencer_;
  std::uint64_t quantum_ = 0;
  std::vector<StepEdge> edges_;
  std::array<bool, 2> dir_level_{}, step_level_{};
  bool drivers_disabled_ = false;
  std::ofstream truth_;
  std::uint64_t next_truth_row_ = 0;
  std::function<void()> after_quantum_;
  std::optional<std::chrono::steady_clock::time_point> wall_start_;
  double slipped_s_ = 0.0;  ///< wall time by which the emulation fell behind real time, in all
  double lag_s_ = 0.0;
  std::function<bool(int, double)> step_filter_;
  std::optional<double> first_step_s_;
  void follow_end_switches();
  void drive_switch(std::size_t k);
  std::array<bool, 4> fault_closed_{};   ///< min0, max0, min1, max1, closed by a `limit` fault
  std::array<bool, 4> travel_closed_{};  ///< the axis is beyond that end of travel
  std::array<double, 4> travel_{};       ///< the switches' positions, m or rad
  std::array<bool, 4> driven_closed_{};  ///< what the pins show
  ImuChipState chip_state_ = ImuChipState::kWorking;
  std::unique_ptr<I2cSlave> i2c_gate_;
};

}  // namespace rig::emulator
