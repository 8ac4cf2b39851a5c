#pragma once
// A commanded trajectory: a timeline of table segments (rest, linear move, rotary turn, both at
// once, sine dwell) and the ground-truth motion of the IMU they produce, with the IMU mounted on
// the platform through a fixed rotation (a tilt wedge, or a misalignment).
#include <optional>
#include <string>
#include <vector>

#include "hikz/motion.h"
#include "rig/sim/motion_profile.h"

namespace rig::sim {

using hikz::Mat3;
using hikz::Quat;
using hikz::Vec3;

enum class SegmentKind { kRest, kMotion, kSine };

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
  // State of the table at the segment's start.
  Vec3 p0_n = Vec3::Zero();
  double yaw0_rad = 0.0;
};

class Trajectory {
 public:
  /// mount_pb: rotation from the IMU body to the platform (identity: body axes = table axes).
  explicit Trajectory(const Quat& q_platform_body = Quat::Identity()) : q_pb_(q_platform_body) {}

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
  /// A sine dwell of `cycles` full periods (ramps included in the count) along axis_n.
  Trajectory& sine(const Vec3& axis_n, double frequency_hz, double amplitude_m, double cycles,
                   double ramp_s, std::string label = "sine");

  hikz::MotionState at(double t_s) const;
  double duration() const;
  const std::vector<Segment>& segments() const { return segments_; }
  const Quat& mount() const { return q_pb_; }

 private:
  Segment& append(Segment s);
  Vec3 end_position() const;
  double end_yaw() const;

  Quat q_pb_;
  std::vector<Segment> segments_;
};

}  // namespace rig::sim
