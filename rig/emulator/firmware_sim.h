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

#include "rig/emulator/avr_device.h"
#include "rig/emulator/table_physics.h"
#include "rig/emulator/virtual_mpu9250.h"
#include "rig/scenario/scenario.h"

namespace rig::emulator {

struct FirmwareSimOptions {
  std::filesystem::path table_elf;  ///< empty: no table controller
  std::filesystem::path imu_elf;    ///< empty: no IMU streamer
  double table_clock_ppm = 0.0;     ///< crystal error of the table controller
  double imu_clock_ppm = 50.0;      ///< crystal error of the IMU streamer
  std::uint64_t quantum_cycles = 1000;  ///< lock-step quantum, cycles at 16 MHz (62.5 us)
  bool pace = true;                 ///< never run ahead of the wall clock
  TableGeometry geometry;
  std::filesystem::path truth_out;  ///< empty: no truth file
  double truth_rate_hz = 1000.0;    ///< rows per second of the table device's clock
  std::uint64_t seed = 1;           ///< sensor-model errors
  bool record_steps = false;        ///< keep every STEP edge (tests)
};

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

  /// Device cycle at physical time t, and back.
  static std::uint64_t cycles_at(double t_s, double ppm);
  static double time_at(std::uint64_t cycle, double ppm);

 private:
  void wire_table();
  void wire_imu();
  void write_truth();

  FirmwareSimOptions o_;
  TablePhysics physics_;
  std::unique_ptr<AvrDevice> table_, imu_;
  std::unique_ptr<VirtualMpu9250> mpu_;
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
};

}  // namespace rig::emulator
