#pragma once
// The shaking table of the thesis (ch. 4): a step generator turns a position command (a sine
// dwell or a ground-motion playback) into microstep pulses at a fixed timer tick, a NEMA 17
// stepper moves the platform through a GT2 belt, and a two-storey structure stands on the
// platform with the IMU on its top floor (IMU x = shaking axis).
//
// Coupling, per tick: the step generator issues the pulses the command has reached; the motor
// advances with the structure's reaction on the carriage; the structure advances with the
// platform's acceleration over the tick. Nothing here knows whether a real table exists: the
// result is the motion a real table of these settings would make, lost steps included.
#include <optional>
#include <string>
#include <vector>

#include "hikz/motion.h"
#include "rig/io/ground_motion.h"
#include "rig/scenario/scenario.h"
#include "rig/tables/stepper_motor.h"

namespace rig::tables {

struct ShakerSimOptions {
  double tick_s = 25e-6;           ///< step-generator timer: 40 kHz, one microstep per tick at most
  double output_rate_hz = 1000.0;  ///< rate of the sampled result (a whole number of ticks)
  double settle_s = 0.0;           ///< rest simulated after the command ends (ring-down)
  hikz::Quat q_np = hikz::Quat::Identity();  ///< platform to navigation (the table's heading)
  hikz::Quat q_pb = hikz::Quat::Identity();  ///< IMU body to platform (the mount)
};

/// The platform and its command at one output sample, along the shaking axis x_p.
struct PlatformSample {
  double t_s = 0.0;
  double command_m = 0.0;
  double x_m = 0.0;
  double v_mps = 0.0;
  double a_mps2 = 0.0;       ///< mean over the last tick (carries the microstep ripple)
  double top_floor_m = 0.0;  ///< the top floor's absolute position along x_p (the IMU)
};

struct ShakeResult {
  std::vector<hikz::MotionState> imu;  ///< the IMU on the top floor, in n
  std::vector<PlatformSample> platform;
  StepperReport stepper;
  /// Peak-to-peak strokes. Sine: mean over the whole periods of the steady dwell (between the
  /// ramps); playback: over the whole run.
  double commanded_stroke_m = 0.0;
  double platform_stroke_m = 0.0;   ///< what the platform executed
  double structure_stroke_m = 0.0;  ///< the top floor's absolute motion
  double final_offset_m = 0.0;      ///< platform minus command at the end (lost steps)
  int steady_cycles = 0;            ///< whole periods the sine strokes are averaged over
};

class ShakingTable {
 public:
  explicit ShakingTable(scenario::ShakingTable settings, ShakerSimOptions options = {});

  /// Why the step cannot run (stroke beyond the travel, step rate beyond the generator, bad
  /// numbers), before anything moves; std::nullopt when it can.
  std::optional<std::string> validate(const scenario::SineStep& step) const;
  std::optional<std::string> validate(const io::TableCommand& command) const;

  /// Simulates the step; throws std::invalid_argument with validate()'s message if it fails.
  ShakeResult run(const scenario::SineStep& step) const;
  ShakeResult run(const io::TableCommand& command) const;

  /// Travel, speed (step-rate limit) and acceleration (holding torque against the whole
  /// moving mass taken as rigid) of this table, for io::check_table_limits.
  io::TableLimits limits() const;
  double metres_per_microstep() const;
  const scenario::ShakingTable& settings() const { return s_; }
  const ShakerSimOptions& options() const { return o_; }

 private:
  template <class Command>
  ShakeResult simulate(const Command& command, double duration_s) const;
  std::optional<std::string> check_rate(double peak_speed_mps, const std::string& what) const;

  scenario::ShakingTable s_;
  ShakerSimOptions o_;
};

/// The sine-dwell command x(t) = (S/2) w(t) sin(2 pi f t), w a raised-cosine ramp in and out
/// (the same shape as rig::kinematics::Trajectory::sine); ramps are part of the cycle count.
struct SineCommand {
  double frequency_hz = 0.0, amplitude_m = 0.0, duration_s = 0.0, ramp_s = 0.0;
  explicit SineCommand(const scenario::SineStep& step);
  double position_m(double t_s) const;
  double velocity_mps(double t_s) const;
};

}  // namespace rig::tables
