#include "rig/sim/simulated_imu.h"

#include <cmath>
#include <stdexcept>

namespace rig::sim {

Recording record_trajectory(const Trajectory& traj, const env::Environment& env,
                            const ImuErrorSettings& errors, const SamplingSettings& sampling) {
  if (traj.segments().empty() || traj.segments().front().kind != SegmentKind::kRest ||
      traj.segments().front().duration_s <= 0.0) {
    throw std::invalid_argument("a trajectory must start with a rest: estimators derive their "
                                "thresholds from it");
  }
  ImuErrorModel model(errors);
  const hikz::SiteEarth earth = env.earth();
  const double dt = 1.0 / sampling.imu_rate_hz, dt_mag = 1.0 / sampling.mag_rate_hz;
  const auto n = static_cast<std::size_t>(std::floor(traj.duration() * sampling.imu_rate_hz)) + 1;
  Recording rec;
  rec.imu.reserve(n);
  rec.truth.reserve(n);
  std::size_t next_mag = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double t = static_cast<double>(i) * dt;
    const hikz::MotionState m = traj.at(t);
    rec.truth.push_back(m);
    rec.imu.push_back(model.apply(hikz::ideal_imu(m, earth), dt));
    while (static_cast<double>(next_mag) * dt_mag <= t + 1e-12) {
      const double tm = static_cast<double>(next_mag) * dt_mag;
      const hikz::MotionState mm = traj.at(tm);
      hikz::MagSample ideal{tm, mm.q_nb.conjugate() * env.field.B_n_T};
      rec.mag.push_back(model.apply(ideal));
      ++next_mag;
    }
  }
  rec.rest = {0.0, traj.segments().front().duration_s};
  return rec;
}

}  // namespace rig::sim
