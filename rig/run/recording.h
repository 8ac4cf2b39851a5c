#pragma once
// A run's recording with one time base: the IMU and magnetometer samples (SI, body frame) and
// the commanded ground truth at every IMU sample time.
#include <vector>

#include "hikz/motion.h"
#include "hikz/pipelines.h"
#include "hikz/types.h"

namespace rig {

struct Recording {
  std::vector<hikz::ImuSample> imu;
  std::vector<hikz::MagSample> mag;
  std::vector<hikz::MotionState> truth;  ///< one per IMU sample, same times
  hikz::TimeInterval rest;               ///< the rest window for thresholds
};

}  // namespace rig
