#pragma once
// Analytic motions of the thesis's tables -> hikz::MotionState -> hikz::ideal_imu -> sensor
// errors, for estimator tests (the pattern of GTSAM's Scenario / ScenarioRunner).
//
//   Trajectory: a chain of phases (rest, linear move, yaw turn, move + turn, sine shake), each in
//               closed form, so position, velocity, acceleration, attitude and body rate at any
//               time are exact: the oracle an estimator is scored against.
//   simulate(): samples the trajectory at the IMU rate through hikz::ideal_imu (gravity, Earth
//               rate), adds constant bias and white noise from a seed, and samples a reference
//               NED magnetic field rotated into the body at the magnetometer rate.
//   replay():   feeds a run into an hikz::Estimator in time order, as the rig would.
//
// Header-only, depends on hikz only. Noise comes from std::normal_distribution, whose sequence
// is fixed per standard library, not across them: fine for bounds, not for golden files.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>
#include <span>
#include <stdexcept>
#include <vector>

#include "hikz/estimator.h"
#include "hikz/imu_noise.h"
#include "hikz/motion.h"
#include "hikz/types.h"

namespace hikz::synthetic {

inline constexpr double kPi = std::numbers::pi;
inline constexpr double kDeg = kPi / 180.0;

/// How a 0 -> 1 transition is shaped in time.
enum class ProfileShape {
  kMinimumJerk,  ///< s = 10 tau^3 - 15 tau^4 + 6 tau^5 (Flash & Hogan 1985): smooth, like a hand
  kTrapezoidal,  ///< constant acceleration, cruise, constant deceleration: like a stepper table
};

/// s(t) in [0, 1] and its first two time derivatives.
struct ScalarProfile {
  double s = 0.0, s_dot = 0.0, s_ddot = 0.0;
};

/// The transition at time t in [0, duration]; accel_fraction is the share of the duration spent
/// accelerating (and, again, decelerating) in the trapezoidal shape, in (0, 0.5].
inline ScalarProfile profile(ProfileShape shape, double t, double duration,
                             double accel_fraction = 0.25) {
  if (t <= 0.0) return {0.0, 0.0, 0.0};
  if (t >= duration) return {1.0, 0.0, 0.0};
  if (shape == ProfileShape::kMinimumJerk) {
    const double u = t / duration;
    const double u2 = u * u, u3 = u2 * u;
    return {10 * u3 - 15 * u3 * u + 6 * u3 * u2, (30 * u2 - 60 * u3 + 30 * u3 * u) / duration,
            (60 * u - 180 * u2 + 120 * u3) / (duration * duration)};
  }
  const double ta = accel_fraction * duration;
  const double v = 1.0 / (duration - ta);  // unit distance: v (T - ta) = 1
  const double a = v / ta;
  if (t < ta) return {0.5 * a * t * t, a * t, a};
  if (t <= duration - ta) return {0.5 * a * ta * ta + v * (t - ta), v, 0.0};
  const double r = duration - t;
  return {1.0 - 0.5 * a * r * r, a * r, -a};
}

/// A motion made of phases that follow each other; each starts where the previous one ended.
class Trajectory {
 public:
  explicit Trajectory(const Quat& q_nb0 = Quat::Identity()) : q_end_(q_nb0.normalized()) {}

  /// Body held still.
  Trajectory& rest(double duration_s) { return add({Kind::kRest, duration_s}); }

  /// Straight move by displacement_n (NED), attitude held: the linear table. accel_fraction is
  /// the trapezoidal shape's share of the duration spent accelerating (see profile()).
  Trajectory& move(const Vec3& displacement_n, double duration_s,
                   ProfileShape shape = ProfileShape::kMinimumJerk, double accel_fraction = 0.25) {
    Phase p{Kind::kMove, duration_s};
    p.displacement_n = displacement_n;
    p.shape = shape;
    p.accel_fraction = accel_fraction;
    return add(p);
  }

  /// Rotation by yaw_rad about the navigation down axis, position held: the rotary plate.
  Trajectory& turn(double yaw_rad, double duration_s,
                   ProfileShape shape = ProfileShape::kMinimumJerk) {
    Phase p{Kind::kMove, duration_s};
    p.yaw_rad = yaw_rad;
    p.shape = shape;
    return add(p);
  }

  /// Move and turn at the same time, with the same profile (thesis experiment 7).
  Trajectory& move_and_turn(const Vec3& displacement_n, double yaw_rad, double duration_s,
                            ProfileShape shape = ProfileShape::kMinimumJerk) {
    Phase p{Kind::kMove, duration_s};
    p.displacement_n = displacement_n;
    p.yaw_rad = yaw_rad;
    p.shape = shape;
    return add(p);
  }

  /// Oscillation along direction_n: x = A_pp (1 - cos(2 pi f t)) / 2 over whole cycles, so it
  /// starts and ends at rest at the same place (velocity is continuous, acceleration steps).
  Trajectory& shake(const Vec3& direction_n, double peak_to_peak_m, double frequency_hz,
                    int cycles) {
    if (frequency_hz <= 0.0 || cycles <= 0) throw std::invalid_argument("shake: f, cycles > 0");
    Phase p{Kind::kShake, static_cast<double>(cycles) / frequency_hz};
    p.displacement_n = direction_n.normalized() * peak_to_peak_m;
    p.frequency_hz = frequency_hz;
    return add(p);
  }

  /// Free vibration along direction_n of a damped oscillator (natural frequency f, damping ratio
  /// zeta) released at rest from amplitude_m off its centre: the body starts where the previous
  /// phase ended, with zero velocity, and oscillates about that point less amplitude_m along
  /// direction_n, x = A (h(t) - 1), h = e^(-zeta w t) (cos(w_d t) + zeta w / w_d sin(w_d t)),
  /// w_d = w sqrt(1 - zeta^2) (velocity is continuous, acceleration steps). A structure ringing
  /// down after a shake. Its end is not at rest: end the trajectory with it, or let it decay.
  Trajectory& ring_down(const Vec3& direction_n, double amplitude_m, double frequency_hz,
                        double damping_ratio, double duration_s) {
    if (frequency_hz <= 0.0 || !(damping_ratio >= 0.0 && damping_ratio < 1.0))
      throw std::invalid_argument("ring_down: f > 0, 0 <= zeta < 1");
    Phase p{Kind::kRingDown, duration_s};
    p.displacement_n = direction_n.normalized() * amplitude_m;
    p.frequency_hz = frequency_hz;
    p.damping_ratio = damping_ratio;
    return add(p);
  }

  double duration_s() const {
    return phases_.empty() ? 0.0 : phases_.back().t0 + phases_.back().duration;
  }
  Vec3 final_position_n() const { return p_end_; }
  Quat final_attitude() const { return q_end_; }
  /// Start time of phase i (relative to the trajectory start).
  double phase_start_s(std::size_t i) const { return phases_.at(i).t0; }
  std::size_t phase_count() const { return phases_.size(); }

  /// Exact state at t (relative to the trajectory start); before 0 and after the end the body
  /// rests at the start or end pose.
  MotionState at(double t) const {
    MotionState m;
    m.t_s = t;
    if (phases_.empty() || t <= 0.0) {
      m.q_nb = phases_.empty() ? q_end_ : phases_.front().q0;
      return m;
    }
    auto it = std::upper_bound(phases_.begin(), phases_.end(), t,
                               [](double tt, const Phase& ph) { return tt < ph.t0; });
    const Phase& ph = *(it - 1);
    const double tau = t - ph.t0;
    m.p_n = ph.p0;
    m.q_nb = ph.q0;
    if (tau >= ph.duration) {  // past the end of the last phase
      m.p_n = p_end_;
      m.q_nb = q_end_;
      return m;
    }
    switch (ph.kind) {
      case Kind::kRest:
        break;
      case Kind::kMove: {
        const ScalarProfile s = profile(ph.shape, tau, ph.duration, ph.accel_fraction);
        m.p_n = ph.p0 + ph.displacement_n * s.s;
        m.v_n = ph.displacement_n * s.s_dot;
        m.a_n = ph.displacement_n * s.s_ddot;
        const Eigen::AngleAxisd yaw(ph.yaw_rad * s.s, Vec3::UnitZ());
        m.q_nb = (Quat(yaw) * ph.q0).normalized();
        // omega_nb_n = [0, 0, psi_dot]; the body sees it rotated: omega_nb_b = C_bn omega_nb_n.
        m.omega_nb_b = m.q_nb.conjugate() * Vec3(0.0, 0.0, ph.yaw_rad * s.s_dot);
        break;
      }
      case Kind::kShake: {
        const double w = 2.0 * kPi * ph.frequency_hz;
        m.p_n = ph.p0 + ph.displacement_n * (0.5 * (1.0 - std::cos(w * tau)));
        m.v_n = ph.displacement_n * (0.5 * w * std::sin(w * tau));
        m.a_n = ph.displacement_n * (0.5 * w * w * std::cos(w * tau));
        break;
      }
      case Kind::kRingDown: {
        const RingDown r = ring_down_at(ph, tau);
        m.p_n = ph.p0 + ph.displacement_n * (r.h - 1.0);
        m.v_n = ph.displacement_n * r.h_dot;
        m.a_n = ph.displacement_n * r.h_ddot;
        break;
      }
    }
    return m;
  }

 private:
  enum class Kind { kRest, kMove, kShake, kRingDown };
  struct Phase {
    Kind kind = Kind::kRest;
    double duration = 0.0;
    Vec3 displacement_n = Vec3::Zero();
    double yaw_rad = 0.0;
    ProfileShape shape = ProfileShape::kMinimumJerk;
    double accel_fraction = 0.25;
    double frequency_hz = 0.0;
    double damping_ratio = 0.0;
    // Filled by add(): where and when the phase starts.
    double t0 = 0.0;
    Vec3 p0 = Vec3::Zero();
    Quat q0 = Quat::Identity();
  };

  // h(t) of ring_down() and its derivatives: h = e^(-s t) (cos(w_d t) + s / w_d sin(w_d t)),
  // s = zeta w, so h(0) = 1, h'(0) = 0 and h'' + 2 s h' + w^2 h = 0.
  struct RingDown {
    double h = 1.0, h_dot = 0.0, h_ddot = 0.0;
  };
  static RingDown ring_down_at(const Phase& ph, double t) {
    const double w = 2.0 * kPi * ph.frequency_hz, sg = ph.damping_ratio * w;
    const double wd = w * std::sqrt(1.0 - ph.damping_ratio * ph.damping_ratio);
    const double e = std::exp(-sg * t), c = std::cos(wd * t), s = std::sin(wd * t);
    RingDown r;
    r.h = e * (c + sg / wd * s);
    r.h_dot = -e * (w * w / wd) * s;  // d/dt of the above: the cos terms cancel
    r.h_ddot = -2.0 * sg * r.h_dot - w * w * r.h;
    return r;
  }

  Trajectory& add(Phase p) {
    if (!(p.duration > 0.0)) throw std::invalid_argument("Trajectory: phase duration must be > 0");
    p.t0 = duration_s();
    p.p0 = p_end_;
    p.q0 = q_end_;
    if (p.kind == Kind::kMove) {
      p_end_ = p.p0 + p.displacement_n;
      q_end_ = (Quat(Eigen::AngleAxisd(p.yaw_rad, Vec3::UnitZ())) * p.q0).normalized();
    } else if (p.kind == Kind::kRingDown) {
      p_end_ = p.p0 + p.displacement_n * (ring_down_at(p, p.duration).h - 1.0);
    }
    phases_.push_back(p);
    return *this;
  }

  std::vector<Phase> phases_;
  Vec3 p_end_ = Vec3::Zero();
  Quat q_end_ = Quat::Identity();
};

/// The thesis experiments, each with rest before and after (every experiment starts at rest).
namespace scenarios {
/// A 0.2 m (by default) linear-table move along a NED axis or any direction.
inline Trajectory linear_move(const Vec3& displacement_n, double move_s = 2.0,
                              double rest_before_s = 2.0, double rest_after_s = 2.0,
                              ProfileShape shape = ProfileShape::kMinimumJerk,
                              const Quat& q_nb0 = Quat::Identity()) {
  Trajectory t(q_nb0);
  t.rest(rest_before_s).move(displacement_n, move_s, shape).rest(rest_after_s);
  return t;
}
/// A rotary-plate turn (+-90 deg in the thesis).
inline Trajectory yaw_turn(double yaw_rad, double turn_s = 2.0, double rest_before_s = 2.0,
                           double rest_after_s = 2.0, const Quat& q_nb0 = Quat::Identity()) {
  Trajectory t(q_nb0);
  t.rest(rest_before_s).turn(yaw_rad, turn_s).rest(rest_after_s);
  return t;
}
/// Experiment 7: 0.2 m along +x while turning +90 deg.
inline Trajectory move_and_turn(const Vec3& displacement_n, double yaw_rad, double dur_s = 2.0,
                                double rest_before_s = 2.0, double rest_after_s = 2.0,
                                const Quat& q_nb0 = Quat::Identity()) {
  Trajectory t(q_nb0);
  t.rest(rest_before_s).move_and_turn(displacement_n, yaw_rad, dur_s).rest(rest_after_s);
  return t;
}
/// The shaking table: 5 s of oscillation then 5 s at rest (ch. 4), after a rest window.
inline Trajectory shake(double frequency_hz, double peak_to_peak_m, double shake_s = 5.0,
                        double rest_before_s = 2.0, double rest_after_s = 5.0,
                        const Vec3& direction_n = Vec3::UnitX()) {
  Trajectory t;
  const int cycles = std::max(1, static_cast<int>(std::lround(shake_s * frequency_hz)));
  t.rest(rest_before_s).shake(direction_n, peak_to_peak_m, frequency_hz, cycles).rest(rest_after_s);
  return t;
}
}  // namespace scenarios

/// Constant bias plus white Gaussian noise on each accelerometer and gyroscope axis.
struct ImuErrors {
  double accel_sigma_mps2 = 0.0;  ///< per-sample standard deviation
  double gyro_sigma_radps = 0.0;
  Vec3 accel_bias_b = Vec3::Zero();
  Vec3 gyro_bias_b = Vec3::Zero();

  /// MPU-9250 datasheet noise densities at rate_hz (noise filling the Nyquist band), no bias.
  static ImuErrors mpu9250_noise(double rate_hz = mpu9250::kImuRateHz) {
    ImuErrors e;
    e.accel_sigma_mps2 = per_sample_sigma(mpu9250::kAccelNoiseDensity, rate_hz);
    e.gyro_sigma_radps = per_sample_sigma(mpu9250::kGyroNoiseDensity, rate_hz);
    return e;
  }
};

/// The Earth's field at the site, in NED.
struct MagneticReference {
  Vec3 field_n = Vec3::Zero();
  double total_T = 0.0, inclination_rad = 0.0, declination_rad = 0.0;

  /// From total intensity F, inclination I (down positive) and declination D (east positive):
  /// m_n = F [cos I cos D, cos I sin D, sin I].
  static MagneticReference from_elements(double total_T, double inclination_rad,
                                         double declination_rad) {
    MagneticReference r;
    r.total_T = total_T;
    r.inclination_rad = inclination_rad;
    r.declination_rad = declination_rad;
    r.field_n = total_T * Vec3(std::cos(inclination_rad) * std::cos(declination_rad),
                               std::cos(inclination_rad) * std::sin(declination_rad),
                               std::sin(inclination_rad));
    return r;
  }
  /// Mexicali, 2026 (shared/data/README.md, WMM2025): 45.7 uT, I = 58.0 deg, D = +10.5 deg.
  static MagneticReference mexicali() { return from_elements(45.7e-6, 58.0 * kDeg, 10.5 * kDeg); }
};

struct SimulationSettings {
  double imu_rate_hz = mpu9250::kImuRateHz;
  double mag_rate_hz = mpu9250::kMagRateHz;  ///< <= 0: no magnetometer samples
  double t0_s = 0.0;                         ///< time stamp of the first sample
  SiteEarth earth{};
  ImuErrors imu{};
  MagneticReference field = MagneticReference::mexicali();
  double mag_sigma_T = 0.0;  ///< white noise per axis per magnetometer sample
  std::uint64_t seed = 1;

  /// What the environment models would tell the estimators about this site.
  NavigationContext context() const {
    NavigationContext c;
    c.latitude_rad = earth.latitude_rad;
    c.gravity_mps2 = earth.gravity_mps2;
    c.earth_rate_radps = earth.earth_rate_radps;
    c.declination_rad = field.declination_rad;
    c.inclination_rad = field.inclination_rad;
    c.field_strength_T = field.total_T;
    return c;
  }
};

struct SyntheticRun {
  std::vector<ImuSample> imu;
  std::vector<MotionState> truth;  ///< truth[k] is the state at imu[k].t_s (t_s shifted by t0)
  std::vector<MagSample> mag;

  /// The samples of the first duration_s seconds, as the rest window (duration 0: empty).
  RestWindow rest_window(double duration_s) const {
    const double t_end = (imu.empty() ? 0.0 : imu.front().t_s) + duration_s;
    const auto n_imu = static_cast<std::size_t>(
        std::lower_bound(imu.begin(), imu.end(), t_end,
                         [](const ImuSample& s, double t) { return s.t_s < t; }) -
        imu.begin());
    const auto n_mag = static_cast<std::size_t>(
        std::lower_bound(mag.begin(), mag.end(), t_end,
                         [](const MagSample& s, double t) { return s.t_s < t; }) -
        mag.begin());
    return RestWindow{std::span<const ImuSample>(imu.data(), n_imu),
                      std::span<const MagSample>(mag.data(), n_mag)};
  }
  /// Index of the IMU sample nearest to t_s.
  std::size_t index_at(double t_s) const {
    const auto it = std::lower_bound(imu.begin(), imu.end(), t_s,
                                     [](const ImuSample& s, double t) { return s.t_s < t; });
    return std::min(static_cast<std::size_t>(it - imu.begin()), imu.size() - 1);
  }
};

/// Any Motion with MotionState at(double t) and double duration_s(), a Trajectory or a test's own
/// closed-form motion.
template <class Motion>
SyntheticRun simulate(const Motion& trajectory, const SimulationSettings& st) {
  SyntheticRun run;
  std::mt19937_64 rng(st.seed);
  std::normal_distribution<double> unit(0.0, 1.0);
  auto noise3 = [&](double sigma) {
    if (sigma <= 0.0) return Vec3::Zero().eval();
    const double x = unit(rng), y = unit(rng), z = unit(rng);
    return Vec3(sigma * x, sigma * y, sigma * z);
  };
  const double duration = trajectory.duration_s();
  const auto n_imu = static_cast<std::size_t>(std::floor(duration * st.imu_rate_hz + 1e-9)) + 1;
  run.imu.reserve(n_imu);
  run.truth.reserve(n_imu);
  for (std::size_t k = 0; k < n_imu; ++k) {
    const double t = static_cast<double>(k) / st.imu_rate_hz;
    MotionState m = trajectory.at(t);
    m.t_s = st.t0_s + t;
    ImuSample s = ideal_imu(m, st.earth);
    s.specific_force_b += st.imu.accel_bias_b + noise3(st.imu.accel_sigma_mps2);
    s.omega_b += st.imu.gyro_bias_b + noise3(st.imu.gyro_sigma_radps);
    run.imu.push_back(s);
    run.truth.push_back(m);
  }
  if (st.mag_rate_hz > 0.0) {
    const auto n_mag = static_cast<std::size_t>(std::floor(duration * st.mag_rate_hz + 1e-9)) + 1;
    run.mag.reserve(n_mag);
    for (std::size_t j = 0; j < n_mag; ++j) {
      const double t = static_cast<double>(j) / st.mag_rate_hz;
      const MotionState m = trajectory.at(t);
      MagSample s;
      s.t_s = st.t0_s + t;
      s.m_b = m.q_nb.conjugate() * st.field.field_n + noise3(st.mag_sigma_T);  // m_b = C_bn m_n
      run.mag.push_back(s);
    }
  }
  return run;
}

/// Initialises the estimator on the first rest_s seconds, then feeds every sample of the run
/// (rest window included, as the rig replays a recording) in time order, magnetometer first at
/// equal stamps. Returns one estimate per IMU sample, after finish().
inline std::vector<Estimate> replay(Estimator& estimator, const SyntheticRun& run,
                                    const NavigationContext& ctx, double rest_s) {
  estimator.initialise(ctx, run.rest_window(rest_s));
  std::vector<Estimate> track;
  track.reserve(run.imu.size());
  std::size_t j = 0;
  for (const ImuSample& s : run.imu) {
    while (j < run.mag.size() && run.mag[j].t_s <= s.t_s) estimator.add_mag(run.mag[j++]);
    track.push_back(estimator.add_imu(s));
  }
  estimator.finish(track);
  return track;
}

}  // namespace hikz::synthetic
