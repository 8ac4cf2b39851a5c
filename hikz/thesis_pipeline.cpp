#include "hikz/thesis_pipeline.h"

#include <cmath>
#include <numbers>
#include <vector>

#include "hikz/heading.h"
#include "hikz/rotation.h"

namespace hikz {

namespace {

/// Of the two Euler triples of one attitude, (r, p, y) and (r + pi, pi - p, y + pi), each angle
/// taken within pi of the previous sample's, the one nearest to it: sigma_n stays continuous
/// (roll and yaw unwrapped, pitch free to pass +-90 deg) as the Euler-rate integrator keeps it.
Vec3 euler_continuous_with(const Vec3& rpy, const Vec3& previous) {
  constexpr double pi = std::numbers::pi;
  auto near = [&](const Vec3& c) {
    Vec3 out;
    for (int i = 0; i < 3; ++i) out(i) = previous(i) + wrap_pi(c(i) - previous(i));
    return out;
  };
  const Vec3 a = near(rpy), b = near(Vec3(rpy.x() + pi, pi - rpy.y(), rpy.z() + pi));
  return (a - previous).squaredNorm() <= (b - previous).squaredNorm() ? a : b;
}

}  // namespace

ThesisPipelineSettings ThesisPipelineSettings::strapdown() { return {}; }

ThesisPipelineSettings ThesisPipelineSettings::ikz() {
  ThesisPipelineSettings s;
  s.name = "ikz";
  s.zarut = true;
  s.zero_velocity = ZeroVelocityRule::kZupt;
  s.kalman = true;
  return s;
}

ThesisPipelineSettings ThesisPipelineSettings::ikz_cf() {
  ThesisPipelineSettings s = ikz();
  s.name = "ikz_cf";
  s.complementary = true;
  return s;
}

ThesisPipelineSettings ThesisPipelineSettings::hikz() {
  ThesisPipelineSettings s = ikz_cf();
  s.name = "hikz";
  s.zero_velocity = ZeroVelocityRule::kZvob;
  s.gravity_filter = true;
  s.magnetometer = true;
  return s;
}

ThesisPipeline::ThesisPipeline(ThesisPipelineSettings s)
    : s_(std::move(s)),
      zupt_(s_.zupt),
      zarut_(s_.zarut_detector),
      kf_(s_.kalman_settings),
      gravity_(s_.gravity_lambda),
      yaw_(s_.yaw) {}

double ThesisPipeline::gravity_magnitude() const {
  // HIKZ: |g_f| from the gravity filter (2.72-2.73); the others: the site's gravity.
  return s_.gravity_filter ? gravity_.magnitude() : context().gravity_mps2;
}

Vec3 ThesisPipeline::gravity_free_acceleration_n(const Vec3& f_b, const Mat3& C_nb,
                                                 double g) const {
  const Mat3 C_bn = C_nb.transpose();
  const Vec3 g_b = C_bn * Vec3(0.0, 0.0, g);  // eq. 2.62 (NED: gravity along +z)
  Vec3 rotation_term = Vec3::Zero();
  const double w = context().earth_rate_radps, lat = context().latitude_rad;
  const Vec3 omega_ie_n = w * Vec3(std::cos(lat), 0.0, -std::sin(lat));
  if (s_.inertial_term == InertialTerm::kCoriolis) {
    rotation_term = C_bn * (2.0 * omega_ie_n.cross(v_n_));
  } else {
    // (omega + Omega) x v_b as printed; omega here is the last body rate (bias-corrected).
    rotation_term = (last_omega_b_ + C_bn * omega_ie_n).cross(C_bn * v_n_);
  }
  // Eq. 2.64 with the accelerometer read as specific force (f_b = a_b - g_b in the thesis's
  // notation), then eq. 2.65.
  return C_nb * (f_b + g_b - rotation_term);
}

void ThesisPipeline::on_initialise(const RestWindow& rest) {
  const double n = static_cast<double>(rest.imu.size());
  Vec3 f_mean = Vec3::Zero(), w_mean = Vec3::Zero();
  Vec2 tilt_mean = Vec2::Zero();
  for (const auto& s : rest.imu) {
    f_mean += s.specific_force_b;
    w_mean += s.omega_b;
    tilt_mean += tilt_from_specific_force(s.specific_force_b).head<2>();
  }
  f_mean /= n;
  w_mean /= n;
  tilt_mean /= n;
  gyro_bias_ = s_.subtract_rest_gyro_bias ? w_mean : Vec3::Zero();
  tilt_ref_ = tilt_from_specific_force(f_mean);

  // IKZ starts level (its known limitation); IKZ/CF and HIKZ start from gravity (eq. 16).
  rpy_ = s_.complementary ? tilt_ref_ : Vec3::Zero();
  gravity_.reset(f_mean);

  if (s_.magnetometer && !rest.mag.empty()) {
    Vec3 m_mean = Vec3::Zero();
    for (const auto& m : rest.mag) m_mean += s_.mag_soft_iron * (m.m_b - s_.mag_offset_T);
    m_mean /= static_cast<double>(rest.mag.size());
    const IirDesign design = design_chebyshev1(s_.mag_filter);
    for (int i = 0; i < 3; ++i) {
      mag_filter_[i] = IirFilter(design);
      mag_filter_[i].reset_to(m_mean(i));
    }
    m_f_b_ = m_mean;
    have_mag_ = true;
    rpy_.z() = heading_from_magnetometer(m_f_b_, rpy_.x(), rpy_.y(), context().declination_rad);
  } else if (s_.magnetometer) {
    const IirDesign design = design_chebyshev1(s_.mag_filter);
    for (auto& f : mag_filter_) f = IirFilter(design);
  }
  // Eq. 3.4: the yaw threshold from the mean roll and pitch at rest.
  yaw_.set_threshold(std::abs(tilt_mean.x() + tilt_mean.y()));

  // Eq. 3.1-3.3: zeta from the gravity-free n-frame acceleration of the rest sample, computed
  // exactly as the pipeline will compute it while navigating.
  const Mat3 C_nb = dcm_from_euler(rpy_);
  const double g = gravity_magnitude();
  std::vector<Vec3> a_n;
  a_n.reserve(rest.imu.size());
  for (const auto& s : rest.imu)
    a_n.push_back(gravity_free_acceleration_n(s.specific_force_b, C_nb, g));
  zvob_ = zvob_threshold(a_n);

  IkzKalmanFilter::Vec15 z = IkzKalmanFilter::Vec15::Zero();
  z.segment<3>(IkzKalmanFilter::kSigma) = rpy_;
  kf_.reset(z);
}

bool ThesisPipeline::on_mag(const MagSample& m) {
  if (!s_.magnetometer) return true;
  const Vec3 m_c = s_.mag_soft_iron * (m.m_b - s_.mag_offset_T);  // eq. 2.16-2.28
  const double F = context().field_strength_T;
  if (s_.mag_reject_fraction > 0.0 && F > 0.0 &&
      std::abs(m_c.norm() - F) > s_.mag_reject_fraction * F) {
    return false;
  }
  for (int i = 0; i < 3; ++i) m_f_b_(i) = mag_filter_[i].step(m_c(i));  // eq. 2.82
  if (!have_mag_) {
    for (int i = 0; i < 3; ++i) mag_filter_[i].reset_to(m_c(i));
    m_f_b_ = m_c;
  }
  have_mag_ = true;
  return true;
}

Estimate ThesisPipeline::on_imu(const ImuSample& s, double dt) {
  std::uint32_t flags = kFlagNone;
  const Vec3 omega_b = s.omega_b - gyro_bias_;
  last_omega_b_ = omega_b;

  // Attitude: eq. 2.57 (Euler rates, for the Kalman filter), ZARUT (2.94), integration (2.68,
  // on the rotation: AttitudeIntegration).
  const Vec3 omega_n = euler_rate_matrix(rpy_.x(), rpy_.y()) * omega_b;
  Vec3 rpy = rpy_;
  // ZARUT sees the magnitude of the angular rate, |omega_b| (= |C_nb omega_b|, the rate in n):
  // the Euler rates' norm is not a rate, and near pitch +-90 deg it grows as 1/cos(pitch) far
  // beyond the body's; the detector's filtered a* followed that spike and called the next 0.3 s
  // still, dropping real rotation (RepoIMU T-stick 11/2, docs/real-data.md). Level, and for a
  // turn about one table axis, the two norms are equal.
  const bool still = s_.zarut && zarut_.step(omega_b.norm(), dt);
  if (still) {
    flags |= kFlagStill;
  } else if (s_.attitude_integration == AttitudeIntegration::kEulerRates) {
    rpy += omega_n * dt;
  } else {
    const Quat q = quat_from_euler(rpy_) * quat_from_rotation_vector(omega_b * dt);
    rpy = euler_continuous_with(euler_from_quat(q), rpy_);
  }
  if (s_.complementary) {  // eq. 2.75
    const Vec3 ref = s_.cf.reference == CfReference::kInitialOnly
                         ? tilt_ref_
                         : tilt_from_specific_force(s.specific_force_b);
    rpy = complementary_blend(rpy, ref, s_.cf.alpha);
  }
  if (s_.gravity_filter) gravity_.step(s.specific_force_b);
  if (s_.magnetometer && have_mag_) {
    // Compass heading from the filtered field and the filtered roll/pitch (eq. 2.58 corrected),
    // made continuous with the integrator's yaw; then the correction of eq. 3.4-3.6.
    const double h = heading_from_magnetometer(m_f_b_, rpy.x(), rpy.y(), context().declination_rad);
    const double h_cont = rpy.z() + wrap_pi(h - rpy.z());
    rpy.z() = yaw_.step(s.t_s, rpy.z(), h_cont);
    if (yaw_.active()) flags |= kFlagYawCorrection;
  }

  // Position: eq. 2.62-2.65, integration (2.69), zero velocity, integration (2.70).
  const Mat3 C_nb = dcm_from_euler(rpy);
  const Vec3 a_n = gravity_free_acceleration_n(s.specific_force_b, C_nb, gravity_magnitude());
  Vec3 v = v_n_ + a_n * dt;
  bool stance = false;
  switch (s_.zero_velocity) {
    case ZeroVelocityRule::kNone:
      break;
    case ZeroVelocityRule::kZupt:
      stance = zupt_.step(a_n.norm(), dt);
      break;
    case ZeroVelocityRule::kZvob:
      stance = zvob_at_rest(zvob_, a_n);
      break;
  }
  if (stance) {
    v.setZero();
    flags |= kFlagStance;
  }
  Vec3 p = p_n_ + v * dt;

  if (s_.kalman) {  // eq. 2.83-2.88; the filtered state is the next step's previous sample
    IkzKalmanFilter::Vec15 z;
    z << a_n, v, p, omega_n, rpy;
    const auto& x = kf_.step(z, dt);
    v = x.segment<3>(IkzKalmanFilter::kV);
    p = x.segment<3>(IkzKalmanFilter::kP);
    rpy = x.segment<3>(IkzKalmanFilter::kSigma);
  }
  rpy_ = rpy;
  v_n_ = v;
  p_n_ = p;

  Estimate e;
  e.t_s = s.t_s;
  e.p_n = p;
  e.v_n = v;
  e.rpy = Vec3(rpy.x(), rpy.y(), wrap_pi(rpy.z()));
  e.q_nb = quat_from_euler(e.rpy);
  e.flags = flags;
  return e;
}

}  // namespace hikz
