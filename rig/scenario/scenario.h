#pragma once
// A scenario: what the tables do, how the IMU is mounted and set up, which estimators run and
// how they are judged. Plain structs in SI units; the YAML loader (scenario_loader.h) fills them
// and validates them before anything moves. Each YAML key maps to exactly one field; the YAML
// names carry units (duration_s, angle_deg), the fields hold SI.
#include <cstdint>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "hikz/types.h"
#include "rig/env/site.h"
#include "rig/kinematics/motion_profile.h"
#include "rig/scenario/fault_spec.h"
#include "rig/scenario/imu_error_settings.h"

namespace rig::scenario {

using hikz::Vec3;

/// Where a value came from in the scenario file, for error messages (1-based; 0 = unknown).
struct SourceMark {
  std::string file;
  int line = 0;
  int column = 0;
};

// ---------------------------------------------------------------- tables

/// One axis of the graduated linear table.
struct LinearAxisLimits {
  double min_m = -0.3;  ///< travel from home, m
  double max_m = 0.3;
  double max_speed_mps = 0.2;
  double max_accel_mps2 = 1.0;
};

struct LinearTable {
  bool present = false;
  LinearAxisLimits x, y, z;  ///< z: the 3-axis table; x only on a single rail
  bool has_y = true, has_z = false;
};

struct RotaryTable {
  bool present = false;
  double max_rate_radps = 3.14159;    ///< 180 deg/s
  double max_accel_radps2 = 6.28319;  ///< 360 deg/s^2
  double min_angle_rad = -6.28319;    ///< travel limits (cable wrap), rad
  double max_angle_rad = 6.28319;
};

/// Tilt stage / wedge support: the IKZ/CF 20/40/60 deg tests.
struct TiltStage {
  bool present = false;
  double max_tilt_rad = 1.0472;    ///< 60 deg
  double max_rate_radps = 0.5236;  ///< 30 deg/s
  double max_accel_radps2 = 1.0472;
};

/// A 2-phase NEMA stepper driving the shaking-table platform through a belt or lead screw.
/// Defaults: a NEMA 17 (17HS4401: 0.45 N m holding at its rated 1.7 A, 54 g cm^2 rotor) on an
/// A4988-class chopper driver set to 1.2 A (what it carries without a heatsink) from 12 V, and a
/// 20-tooth GT2 pulley (40 mm per revolution). docs/shaking-table.md derives each number.
struct StepperSettings {
  double steps_per_rev = 200.0;  ///< 1.8 deg full steps (50 rotor teeth, 2 phases)
  int microstepping = 16;
  double mm_per_rev = 40.0;            ///< GT2 belt, 20-tooth pulley
  double holding_torque_Nm = 0.32;     ///< at the driver's current: 0.45 N m x 1.2 A / 1.7 A
  double rotor_inertia_kgm2 = 5.7e-6;  ///< rotor plus pulley
  /// Pull-out torque falls with step rate: T(f) = T_hold / (1 + (f / corner_full_steps_hz)^2)^0.5,
  /// the shape of a current-limited driver whose winding inductance limits current at speed.
  /// f is the full-step rate of the rotor (equal to the commanded rate while it is in step).
  /// 430: where 12 V minus the back-EMF can no longer drive the current through the winding's
  /// 2.8 mH (docs/shaking-table.md).
  double corner_full_steps_hz = 430.0;
  /// Damping of the rotor's motion relative to the stator field (back-EMF currents), N m s/rad.
  /// With the default load the rotor's ~85 Hz oscillation about a step has a damping ratio ~0.01.
  double field_damping_Nms = 1.0e-3;
  double bearing_damping_Nms = 1.0e-5;  ///< viscous drag on the absolute rotor speed, N m s/rad
  double max_step_rate_hz = 40000.0;    ///< the controller's step generator limit (microsteps/s)
};

/// Two masses on springs with damping standing on the platform; the IMU is on the top mass.
/// Defaults: a small shear-frame model, two 0.5 kg floor plates on spring-steel strip columns,
/// the upper storey three times stiffer (shorter columns). Modes at 3.4 Hz and 12.9 Hz, both
/// clear of the thesis's 4.87-8.92 Hz band (equal storeys would put mode 2 at 2.62 x mode 1,
/// inside it). docs/shaking-table.md derives them.
struct StructureSettings {
  double m1_kg = 0.5, m2_kg = 0.5;         ///< first floor, top floor
  double k1_Npm = 500.0, k2_Npm = 1500.0;  ///< storey stiffnesses
  double zeta = 0.02;                      ///< modal damping ratio of both modes (Rayleigh)
};

struct ShakingTable {
  bool present = false;
  StepperSettings stepper;
  StructureSettings structure;
  double platform_mass_kg = 0.8;  ///< carriage, plate and structure base on the belt
  double friction_N = 1.0;        ///< Coulomb friction of the carriage
  double stroke_limit_m = 0.03;   ///< +-15 mm from centre
};

struct Tables {
  LinearTable linear;
  RotaryTable rotary;
  TiltStage tilt;
  ShakingTable shaker;
};

/// How the IMU is mounted: on which table's platform, and with which fixed rotation (a wedge, a
/// known misalignment) from the IMU body frame to the platform frame.
enum class MountOn { kLinear, kRotary, kRotaryOnLinear, kShaker, kTilt };

struct Mount {
  MountOn on = MountOn::kLinear;
  Vec3 rpy_rad = Vec3::Zero();     ///< body-to-platform rotation, ZYX Euler angles
  double table_heading_rad = 0.0;  ///< heading of the table's x axis from true North
};

// ---------------------------------------------------------------- IMU

struct ImuSettings {
  double accel_range_g = 4.0;     ///< +-2/4/8/16
  double gyro_range_dps = 500.0;  ///< +-250/500/1000/2000
  int dlpf_config = 1;  ///< MPU-9250 DLPF_CFG and A_DLPFCFG 0..7 (1: gyro 184 Hz, accel 218.1 Hz)
  double rate_hz = 500.0;      ///< accel/gyro output data rate
  double mag_rate_hz = 100.0;  ///< AK8963 continuous mode 2
  ImuErrorSettings errors;     ///< noise, biases, iron (seeded per repetition)
  double temperature_C = 25.0;
  double temperature_drift_C_per_s = 0.0;
};

// ---------------------------------------------------------------- steps

enum class LinearAxis { kX, kY, kZ };

struct RestStep {
  double duration_s = 0.0;
};
struct MoveStep {
  LinearAxis axis = LinearAxis::kX;
  double distance_m = 0.0;
  double speed_mps = 0.1;
  double accel_mps2 = 0.2;
  kinematics::ProfileShape profile = kinematics::ProfileShape::kSCurve;
};
struct TurnStep {
  double angle_rad = 0.0;
  double rate_radps = 0.785398;
  double accel_radps2 = 1.570796;
  kinematics::ProfileShape profile = kinematics::ProfileShape::kSCurve;
};
struct MoveTurnStep {
  MoveStep move;
  TurnStep turn;
};
struct SineStep {
  double frequency_hz = 0.0;
  double stroke_m = 0.0;  ///< commanded peak-to-peak stroke of the platform
  double cycles = 0.0;
  double ramp_s = 0.5;
};
struct PlaybackStep {
  std::string file;                 ///< ground acceleration record: CSV or PEER NGA .AT2
  std::string column;               ///< CSV column (name or 1-based index); empty: second
  std::string unit = "g";           ///< g or m/s^2
  double scale_to_stroke_m = 0.02;  ///< the displacement is scaled to fit this peak-to-peak
  double highpass_hz = 0.1;         ///< filter before double integration (baseline correction)
  double duration_s = 0.0;          ///< 0: the whole record
};
struct TiltStep {
  double roll_rad = 0.0;  ///< absolute tilt of the stage at the end of the step
  double pitch_rad = 0.0;
  double rate_radps = 0.2618;
  double accel_radps2 = 0.5236;
};

using StepAction =
    std::variant<RestStep, MoveStep, TurnStep, MoveTurnStep, SineStep, PlaybackStep, TiltStep>;

struct Step {
  std::string label;  ///< optional name shown in reports ("X+ move")
  StepAction action;
  SourceMark where;
};

// ---------------------------------------------------------------- judging

/// A measurement with limits (like a test executive's): the metric of one algorithm is judged
/// against [min, max]; either limit may be absent.
struct MetricLimit {
  std::string metric;     ///< e.g. "final_position_error" (docs/run-record.md)
  std::string algorithm;  ///< a pipeline name, or "*" for every algorithm
  std::optional<double> min;
  std::optional<double> max;
  SourceMark where;
};

/// A number the thesis reports for this experiment, kept beside ours in reports.
struct ReferenceValue {
  std::string source;     ///< "thesis Table 4.1"
  std::string algorithm;  ///< "ikz", "hikz"
  std::string metric;
  double value = 0.0;
  std::string unit;
};

struct Scenario {
  std::string name;
  std::string description;
  int schema_version = 1;
  std::string file;  ///< where it was loaded from
  env::Site site;
  Tables tables;
  Mount mount;
  ImuSettings imu;
  std::vector<Step> steps;
  std::vector<std::string> algorithms = {"strapdown", "ikz", "ikz_cf", "hikz", "eskf"};
  std::vector<MetricLimit> limits;
  std::vector<ReferenceValue> references;
  int repetitions = 1;
  std::uint64_t seed = 1;  ///< repetition i uses seed + i
  /// A `rig calibrate` file (docs/calibration.md) whose biases, accelerometer gain and
  /// magnetometer correction are applied to the estimators' input; empty: none. The recorded
  /// imu.csv / mag.csv stay raw.
  std::string calibration_file;
  /// Faults the `firmware-sim` rig injects (`faults:`, docs/emulator.md); other rigs ignore them.
  std::vector<FaultSpec> faults;
};

}  // namespace rig::scenario
