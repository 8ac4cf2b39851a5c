#pragma once
// Fault injection in the `sim` rig: the same fault specs as the `firmware-sim` rig
// (rig/scenario/fault_spec.h, `rig run --fault`, a scenario's `faults:`), applied to what the host
// of a serial rig would have received, so that a campaign at a thousand times real time can ask
// how the estimators and the runner cope with them. The sim rig has no bytes and no firmware;
// each fault is translated into its effect as the serial host sees it (docs/reliability.md,
// "Faults on the sim rig"):
//   corrupt, drop, duplicate  an IMU_SAMPLE or MAG_SAMPLE frame with a damaged byte fails its CRC
//                             and is lost: each frame is lost with probability 1 - (1 - rate)^n,
//                             n its length on the wire; the estimators see the gaps;
//   silence (IMU)             no frame in the window: a gap, or, from the host's stall timeout on
//                             (ImuStreamSettings::stall_timeout_s), an abort with the tables
//                             stopped;
//   unplug, reset             the serial host does not resume a run on a lost port or a restarted
//                             device: an abort at `at`;
//   limit                     an abort when the axis reaches `position` (axis 0: the shaker or the
//                             linear x axis, 1: the rotary plate, as in the rig config's defaults);
//   imu-stop                  an abort at `at` plus the stall timeout;
//   clock (IMU)               the samples are stamped by the IMU's crystal
//   (rig/sim/crystal_clock.h)
//                             and mapped to the host's time by a straight-line fit, as the serial
//                             host does: a constant offset cancels, the jitter's wander remains,
//                             and the truth is taken at the stamped times.
// Faults that need the command link or the step-level physics (a silent or clock-shifted table,
// a stalled stepper, byte faults only towards a device) are refused before the run starts.
#include <cstdint>
#include <string>
#include <vector>

#include "rig/kinematics/trajectory.h"
#include "rig/run/rig_backend.h"
#include "rig/scenario/fault_spec.h"

namespace rig::sim {

/// What the injected faults did to the stream, for the run record.
struct SimFaultCounts {
  std::uint64_t imu_frames_sent = 0, imu_frames_lost = 0;
  std::uint64_t mag_frames_sent = 0, mag_frames_lost = 0;
  double max_clock_residual_s = 0.0;  ///< largest |stamped - physical| time after the host's fit
};

/// Empty when the sim rig can inject f; else why not (an error message naming the fault).
std::string sim_fault_refusal(const scenario::FaultSpec& f);

/// Applies the faults to a run the sim rig recorded from `trajectory`. Throws RigAbort (the
/// progress as the serial host would report it, tables stopped) for the faults that end a run.
SimFaultCounts apply_sim_faults(const std::vector<scenario::FaultSpec>& faults,
                                const kinematics::Trajectory& trajectory, RunRecording& run);

}  // namespace rig::sim
