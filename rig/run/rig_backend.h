#pragma once
// The interface every rig implements (sim, firmware-sim, serial): the scenario runner does not
// know which one it drives. A rig executes the steps of a scenario and returns what it recorded,
// with one time base for the IMU samples and the executed ground truth.
#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "rig/run/recording.h"
#include "rig/scenario/scenario.h"

namespace rig {

/// While an IMU streams, no sample for this long fails the run: the chip or its streamer stopped
/// (at 500 Hz, 250 samples missing). The serial host's default, and what the sim rig's stall
/// fault reproduces.
inline constexpr double kImuStallTimeoutS = 0.5;

/// What one step of the scenario did, in the recording's time base.
struct StepRecord {
  std::string kind;  ///< rest, move, turn, move_turn, sine, playback, tilt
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
  /// The run's folder (still the staging folder) before execute(): a rig may write its raw
  /// data there as it arrives (the serial rigs' captures, the emulator's logs). Empty: none.
  virtual void set_run_folder(const std::filesystem::path& folder) { (void)folder; }
  /// Runs the whole scenario once with the given seed. Throws RigError on a fault (after having
  /// brought the tables to a safe stop). A rig that moves tables ends the run the same way, with
  /// RunProgress::stopped_by_operator, when run::StopRequest::process() is set.
  virtual RunRecording execute(const scenario::Scenario& scenario, std::uint64_t seed) = 0;
};

class RigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// How far a run got before a fault stopped it (the record's `progress`).
struct RunProgress {
  std::string phase;  ///< connecting, configuring, running, finishing
  std::size_t steps_total = 0;
  std::size_t steps_done = 0;  ///< steps completed before the fault
  std::string failed_step;     ///< "step 3 'label' (move)" when the fault came during a step
  double elapsed_s = 0.0;      ///< since the first step started (host clock)
  std::uint64_t imu_samples = 0, mag_samples = 0;  ///< received before the fault
  bool safe_stop_sent = false;                     ///< ESTOP written to the table
  /// The operator stopped the run (run::StopRequest: SIGINT, SIGTERM): not a fault of the rig,
  /// so the record's outcome is ABORTED, and a campaign runs this repetition again on --resume.
  bool stopped_by_operator = false;
};

/// A fault during execute(), after the tables were brought to a safe stop: the reason, how far
/// the run got and what the rig knows of its devices (link statistics).
class RigAbort : public RigError {
 public:
  RigAbort(const std::string& what, RunProgress p, std::map<std::string, std::string> info)
      : RigError(what), progress(std::move(p)), rig_info(std::move(info)) {}
  RunProgress progress;
  std::map<std::string, std::string> rig_info;
};

}  // namespace rig
