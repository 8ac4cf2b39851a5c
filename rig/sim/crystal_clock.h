#pragma once
// A device's crystal as a map between physical time and the device's own time: a constant
// offset of `ppm`, plus, with `jitter_ppm`, a frequency error that wanders as a random walk of
// jitter_ppm per square root of a second, changing every 10 ms (temperature, supply), so that the
// clock map's drift moves during a run. One model for every rig that has device clocks: the
// emulator counts AVR cycles with it (rig/emulator/firmware_sim.h), the sim rig stamps its IMU
// samples with it (rig/sim/sim_faults.h).
#include <cstdint>
#include <vector>

namespace rig::sim {

class CrystalClock {
 public:
  explicit CrystalClock(double ppm = 0.0, double jitter_ppm = 0.0, std::uint64_t seed = 1);
  /// The device's time (s, 0 at physical time 0) at physical time t_s >= 0. Extends the random
  /// walk as far as t_s, so it is not const.
  double device_time_at(double t_s);
  /// The physical time at device time d_s, within the walk drawn so far.
  double physical_time_at(double d_s) const;
  /// The frequency error at the end of the walk drawn so far, ppm.
  double ppm_now() const { return segments_.empty() ? ppm_ : segments_.back().ppm; }

 private:
  struct Segment {
    double t0, d0, ppm;  ///< physical start, device time there, error over the segment
  };
  void extend_to(double t_s);
  double ppm_, jitter_ppm_;
  std::uint64_t state_;
  std::vector<Segment> segments_;  ///< one per 10 ms with jitter; empty without
};

}  // namespace rig::sim
