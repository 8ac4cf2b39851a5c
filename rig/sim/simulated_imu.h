#pragma once
// Samples a trajectory the way the IMU would: accel/gyro at their rate, magnetometer at its own,
// through the ideal-IMU equations and the sensor error model.
#include "rig/env/site.h"
#include "rig/sim/imu_error_model.h"
#include "rig/sim/recording.h"
#include "rig/sim/trajectory.h"

namespace rig::sim {

struct SamplingSettings {
  double imu_rate_hz = 500.0;
  double mag_rate_hz = 100.0;
};

/// Records the whole trajectory. The rest window is the first segment when it is a rest.
Recording record_trajectory(const Trajectory& trajectory, const env::Environment& environment,
                            const ImuErrorSettings& errors, const SamplingSettings& sampling = {});

}  // namespace rig::sim
