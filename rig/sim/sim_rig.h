#pragma once
// The `sim` rig: tables, sensor and environment models in-process, faster than real time.
#include "rig/kinematics/trajectory.h"
#include "rig/run/rig_backend.h"

namespace rig::sim {

/// The trajectory a scenario commands (linear, rotary, tilt and sine steps) with the IMU mount.
kinematics::Trajectory trajectory_from_scenario(const scenario::Scenario& s,
                                                std::vector<StepRecord>* steps);

class SimRig final : public RigBackend {
 public:
  /// faults: injected into every run, after the scenario's own (rig/sim/sim_faults.h).
  explicit SimRig(std::vector<scenario::FaultSpec> faults = {}) : faults_(std::move(faults)) {}
  std::string kind() const override { return "sim"; }
  RunRecording execute(const scenario::Scenario& scenario, std::uint64_t seed) override;

 private:
  std::vector<scenario::FaultSpec> faults_;
};

}  // namespace rig::sim
