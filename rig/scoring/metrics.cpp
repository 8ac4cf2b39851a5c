#include "rig/scoring/metrics.h"

#include <cmath>
#include <stdexcept>

#include "hikz/rotation.h"

namespace rig::scoring {

std::vector<hikz::Estimate> align_initial_heading(const std::vector<hikz::Estimate>& track,
                                                  const std::vector<hikz::MotionState>& truth) {
  std::vector<hikz::Estimate> out = track;
  align_initial_heading_in_place(out, truth);
  return out;
}

void align_initial_heading_in_place(std::vector<hikz::Estimate>& track,
                                    const std::vector<hikz::MotionState>& truth) {
  if (track.empty() || track.size() != truth.size()) {
    throw std::invalid_argument("scoring needs one estimate per truth sample");
  }
  const double truth_yaw0 = hikz::euler_from_quat(truth.front().q_nb).z();
  const double delta = hikz::wrap_pi(truth_yaw0 - track.front().rpy.z());
  const hikz::Quat qz(Eigen::AngleAxisd(delta, hikz::Vec3::UnitZ()));
  const hikz::Vec3 p0 = track.front().p_n;
  for (auto& e : track) {
    e.p_n = qz * (e.p_n - p0) + truth.front().p_n;
    e.v_n = qz * e.v_n;
    e.q_nb = (qz * e.q_nb).normalized();
    e.rpy = hikz::euler_from_quat(e.q_nb);
  }
}

std::vector<Metric> trajectory_metrics(const std::vector<hikz::Estimate>& track,
                                       const std::vector<hikz::MotionState>& truth) {
  if (track.empty() || track.size() != truth.size()) {
    throw std::invalid_argument("scoring needs one estimate per truth sample");
  }
  double sq = 0.0, max_err = 0.0, att_sq = 0.0;
  for (std::size_t i = 0; i < track.size(); ++i) {
    const double e = (track[i].p_n - truth[i].p_n).norm();
    sq += e * e;
    max_err = std::max(max_err, e);
    const double a =
        hikz::rotation_vector_from_quat(truth[i].q_nb.conjugate() * track[i].q_nb).norm();
    att_sq += a * a;
  }
  const hikz::Vec3 rpy_true = hikz::euler_from_quat(truth.back().q_nb);
  const hikz::Vec3 d = track.back().p_n - truth.back().p_n;
  const double yaw_err =
      hikz::wrap_pi(track.back().rpy.z() - hikz::euler_from_quat(truth.back().q_nb).z());
  return {
      {"final_position_error", d.norm(), "m"},
      {"final_position_error_x", d.x(), "m"},
      {"final_position_error_y", d.y(), "m"},
      {"final_position_error_z", d.z(), "m"},
      {"position_rmse", std::sqrt(sq / static_cast<double>(track.size())), "m"},
      {"max_position_error", max_err, "m"},
      {"final_yaw_error", yaw_err, "rad"},
      {"final_roll_error", hikz::wrap_pi(track.back().rpy.x() - rpy_true.x()), "rad"},
      {"final_pitch_error", track.back().rpy.y() - rpy_true.y(), "rad"},
      {"final_roll_deg", track.back().rpy.x() * 57.29577951308232, "deg"},
      {"final_pitch_deg", track.back().rpy.y() * 57.29577951308232, "deg"},
      {"attitude_rmse", std::sqrt(att_sq / static_cast<double>(track.size())), "rad"},
  };
}

}  // namespace rig::scoring
