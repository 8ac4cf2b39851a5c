#pragma once
// Samples a trajectory the way the IMU would: the ideal-IMU equations at the chip's internal
// rate, the MPU-9250 register model (errors, DLPF, sample-rate divider, quantisation, clipping,
// the AK8963 at its own rate), and the same decoder a real chip's bytes go through.
#include "rig/devices/mpu9250_decoder.h"
#include "rig/env/site.h"
#include "rig/kinematics/trajectory.h"
#include "rig/run/recording.h"
#include "rig/scenario/scenario.h"
#include "rig/sim/imu_error_model.h"

namespace rig::sim {

struct SamplingSettings {
  double imu_rate_hz = 500.0;
  double mag_rate_hz = 100.0;
};

/// Records the whole trajectory through the register model with the chip set up as `imu`
/// says. The rest window is the first segment, which must be a rest. Throws
/// std::invalid_argument for a trajectory that does not start at rest and for chip settings
/// the MPU-9250 cannot take (rig/sim/mpu9250_model.h).
Recording record_trajectory(
    const kinematics::Trajectory& trajectory, const env::Environment& environment,
    const scenario::ImuSettings& imu,
    const devices::ChipMount& mount = devices::ChipMount::flat_x_forward_z_up());

/// The same with the scenario defaults for the chip (+-4 g, +-500 deg/s, DLPF_CFG 1, 25 degC)
/// and the given errors and rates.
Recording record_trajectory(const kinematics::Trajectory& trajectory,
                            const env::Environment& environment, const ImuErrorSettings& errors,
                            const SamplingSettings& sampling = {});

}  // namespace rig::sim
