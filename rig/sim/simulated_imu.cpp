#include "rig/sim/simulated_imu.h"

#include <cmath>
#include <stdexcept>

#include "rig/sim/mpu9250_model.h"

namespace rig::sim {

Recording record_trajectory(const kinematics::Trajectory& traj, const env::Environment& env,
                            const scenario::ImuSettings& imu, const devices::ChipMount& mount) {
  if (traj.segments().empty() || traj.segments().front().kind != kinematics::SegmentKind::kRest ||
      traj.segments().front().duration_s <= 0.0) {
    throw std::invalid_argument(
        "a trajectory must start with a rest: estimators derive their "
        "thresholds from it");
  }
  if (!(imu.mag_rate_hz > 0.0)) throw std::invalid_argument("mag_rate_hz must be positive");
  Mpu9250Model chip(imu, mount);
  const devices::Mpu9250Decoder decoder(chip.config());
  const hikz::SiteEarth earth = env.earth();
  const double dt_tick = 1.0 / chip.internal_rate_hz(), dt_mag = 1.0 / imu.mag_rate_hz;
  const std::size_t per_output = chip.ticks_per_output();
  const auto n = static_cast<std::size_t>(std::floor(traj.duration() * imu.rate_hz)) + 1;
  Recording rec;
  rec.imu.reserve(n);
  rec.truth.reserve(n);
  std::size_t next_mag = 0;
  for (std::size_t i = 0; i < n; ++i) {
    // The chip samples at its internal rate; the host reads the registers at imu.rate_hz,
    // right after the tick that refreshed them.
    const std::size_t first_tick = i == 0 ? 0 : (i - 1) * per_output + 1;
    for (std::size_t k = first_tick; k <= i * per_output; ++k) {
      const double tk = static_cast<double>(k) * dt_tick;
      hikz::ImuSample ideal = hikz::ideal_imu(traj.at(tk), earth);
      ideal.t_s = tk;
      chip.feed(ideal);
    }
    const double t = static_cast<double>(i * per_output) * dt_tick;
    rec.truth.push_back(traj.at(t));
    rec.imu.push_back(decoder.decode_imu(chip.accel_gyro_registers(), t));
    while (static_cast<double>(next_mag) * dt_mag <= t + 1e-12) {
      const double tm = static_cast<double>(next_mag) * dt_mag;
      const hikz::MotionState mm = traj.at(tm);
      const hikz::MagSample ideal{tm, mm.q_nb.conjugate() * env.field.B_n_T};
      // An overflowed reading (HOFL) is invalid data; the estimators never see it.
      const devices::DecodedMag m = decoder.decode_mag(chip.measure_mag(ideal), tm);
      if (m.status == protocols::mpu9250::MagStatus::kOk) rec.mag.push_back(m.sample);
      ++next_mag;
    }
  }
  rec.rest = {0.0, traj.segments().front().duration_s};
  return rec;
}

Recording record_trajectory(const kinematics::Trajectory& traj, const env::Environment& env,
                            const ImuErrorSettings& errors, const SamplingSettings& sampling) {
  scenario::ImuSettings imu;
  imu.errors = errors;
  imu.rate_hz = sampling.imu_rate_hz;
  imu.mag_rate_hz = sampling.mag_rate_hz;
  return record_trajectory(traj, env, imu);
}

}  // namespace rig::sim
