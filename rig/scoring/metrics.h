#pragma once
// Scores an estimate track against the commanded ground truth.
#include <string>
#include <vector>

#include "hikz/motion.h"
#include "hikz/types.h"

namespace rig::scoring {

struct Metric {
  std::string name;
  double value = 0.0;
  std::string unit;
};

/// Rotates a track about the vertical so that its heading at the first sample equals the
/// truth's: pipelines without a magnetometer start at yaw 0, the truth at the table's heading.
std::vector<hikz::Estimate> align_initial_heading(const std::vector<hikz::Estimate>& track,
                                                  const std::vector<hikz::MotionState>& truth);
/// The same, rotating `track` itself.
void align_initial_heading_in_place(std::vector<hikz::Estimate>& track,
                                    const std::vector<hikz::MotionState>& truth);

/// Final position error (per axis and total), position RMSE over the track, final yaw error
/// and the largest position error. Track and truth have one entry per IMU sample.
std::vector<Metric> trajectory_metrics(const std::vector<hikz::Estimate>& aligned_track,
                                       const std::vector<hikz::MotionState>& truth);

}  // namespace rig::scoring
