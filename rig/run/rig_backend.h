#pragma once
// The interface every rig implements (sim, firmware-sim, serial): the scenario runner does not
// know which one it drives. A rig executes the steps of a scenario and returns what it recorded,
// with one time base for the IMU samples and the executed ground truth.
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "rig/scenario/scenario.h"
#include "rig/sim/recording.h"

namespace rig {

/// What one step of the scenario did, in the recording's time base.
struct StepRecord {
  std::string kind;   ///< rest, move, turn, move_turn, sine, playback, tilt
  std::string label;
  double start_s = 0.0;
  double end_s = 0.0;
  /// Commanded quantities the scorer needs (sine: frequency_hz, stroke_m; turn: angle_rad; ...).
  std::map<std::string, double> commanded;
  /// Executed quantities reported by the table (e.g. the structure's actual peak-to-peak).
  std::map<std::string, double> executed;
};

struct RunRecording {
  Recording data;
  std::vector<StepRecord> steps;
  std::string rig_kind;
  /// Device identities, port names, link statistics: free-form facts for the run record.
  std::map<std::string, std::string> rig_info;
};

class RigBackend {
 public:
  virtual ~RigBackend() = default;
  virtual std::string kind() const = 0;
  /// Runs the whole scenario once with the given seed. Throws RigError on a fault (after having
  /// brought the tables to a safe stop).
  virtual RunRecording execute(const scenario::Scenario& scenario, std::uint64_t seed) = 0;
};

class RigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace rig
