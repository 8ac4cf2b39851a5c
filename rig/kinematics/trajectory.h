#pragma once
// A commanded trajectory: a timeline of table segments (rest, linear move, rotary turn, both at
// once, sine dwell) and the ground-truth motion of the IMU they produce, with the IMU mounted on
// the platform through a fixed rotation (a tilt wedge, or a misalignment).
#include <optional>
#include <string>
#include <vector>

#include "hikz/motion.h"
#include "rig/kinematics/motion_profile.h"

namespace rig::kinematics {

using hikz::Mat3;
using hikz::Quat;
using hikz::Vec3;

enum class SegmentKind { kRest, kMotion, kSine, kSampled };

struct Segment {
  SegmentKind kind = SegmentKind::kRest;
  std::string label;
  double start_s = 0.0;
  double duration_s = 0.0;
  // kMotion: a translation along direction_n and/or a yaw turn of the rotary plate.
  std::optional<MotionProfile> translation;
  Vec3 direction_n = Vec3::UnitX();
  std::optional<MotionProfile> rotation;
  // kSine: x(t) = A w(t) sin(2 pi f t) along sine_axis_n, w a raised-cosine ramp in and out.
  Vec3 sine_axis_n = Vec3::UnitX();
  double frequency_hz = 0.0, amplitude_m = 0.0, ramp_s = 0.0;
  // kMotion: a tilt of the stage from (roll, pitch) at the start to tilt_end_rad, along a unit
  // profile (distance 1).
  std::optional<MotionProfile> tilt;
  Vec3 tilt_end_rad = Vec3::Zero();
  // kSampled: motion simulated elsewhere (the shaking table's physics), evenly sampled from
  // t = 0; positions relative to the segment's start.
  std::vector<hikz::MotionState> samples;
  // State of the table at the segment's start.
  Vec3 p0_n = Vec3::Zero();
  double yaw0_rad = 0.0;
  Vec3 tilt0_rad = Vec3::Zero();  ///< roll, pitch of the tilt stage (z unused)
};

class Trajectory {
 public:
  /// mount_pb: rotation from the IMU body to the platform (identity: body axes = table axes).
  /// heading_rad: heading of the table's x axis from true North at the start.
  explicit Trajectory(const Quat& q_platform_body = Quat::Identity(), double heading_rad = 0.0)
      : q_pb_(q_platform_body), heading_rad_(heading_rad) {}

  Trajectory& rest(double duration_s, std::string label = "rest");
  Trajectory& move(const Vec3& direction_n, double distance_m, double v_max_mps, double a_max_mps2,
                   ProfileShape shape = ProfileShape::kSCurve, std::string label = "move");
  Trajectory& turn(double angle_rad, double rate_max_radps, double accel_max_radps2,
                   ProfileShape shape = ProfileShape::kSCurve, std::string label = "turn");
  /// A move and a turn starting together (experiment 7).
  Trajectory& move_turn(const Vec3& direction_n, double distance_m, double v_max_mps,
                        double a_max_mps2, double angle_rad, double rate_max_radps,
                        double accel_max_radps2, ProfileShape shape = ProfileShape::kSCurve,
                        std::string label = "move_turn");
  /// Tilts the stage to an absolute roll and pitch (rad) with a rate-limited profile.
  Trajectory& tilt(double roll_rad, double pitch_rad, double rate_max_radps,
                   double accel_max_radps2, ProfileShape shape = ProfileShape::kSCurve,
                   std::string label = "tilt");
  /// A sine dwell of `cycles` full periods (ramps included in the count) along axis_n.
  Trajectory& sine(const Vec3& axis_n, double frequency_hz, double amplitude_m, double cycles,
                   double ramp_s, std::string label = "sine");

  /// Motion computed by a table simulation, evenly sampled from t = 0 (at least 2 samples),
  /// interpolated linearly (slerp for attitude). Must start and end at rest.
  Trajectory& sampled(std::vector<hikz::MotionState> samples, std::string label);

  hikz::MotionState at(double t_s) const;
  double duration() const;
  /// Heading of the table's x axis from true North, rad.
  double table_heading_rad() const { return heading_rad_; }
  const std::vector<Segment>& segments() const { return segments_; }
  const Quat& mount() const { return q_pb_; }

 private:
  Segment& append(Segment s);
  Vec3 end_position() const;
  double end_yaw() const;
  Vec3 end_tilt() const;

  Quat q_pb_;
  double heading_rad_ = 0.0;
  std::vector<Segment> segments_;
};

}  // namespace rig::kinematics
