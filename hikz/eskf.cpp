#include "hikz/eskf.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>

#include "hikz/heading.h"
#include "hikz/rotation.h"

namespace hikz {

namespace {

using Mat15 = EskfEstimator::Mat15;
using Vec15 = EskfEstimator::Vec15;
constexpr int kP = EskfEstimator::kP, kV = EskfEstimator::kV, kTheta = EskfEstimator::kTheta,
              kBa = EskfEstimator::kBa, kBg = EskfEstimator::kBg;

bool field_magnitude_plausible(const Vec3& m_b, double field_strength_T, double tolerance) {
  if (!(field_strength_T > 0.0)) return true;  // unknown site field: cannot judge
  return std::abs(m_b.norm() - field_strength_T) <= tolerance * field_strength_T;
}

// x (+) dx and x (-) y with the global attitude error q_true = Exp(dtheta) (x) q (Sola 2017
// sec. 7) and the accelerometer-bias error in n (see eskf.h): the smoother needs both to move
// between nominal states and error states.
EskfNominalState boxplus(const EskfNominalState& x, const Vec15& dx) {
  EskfNominalState y = x;
  y.p_n += dx.segment<3>(kP);
  // Right-invariant velocity error (see eskf.h): v_true = Exp(dtheta) v + dv.
  const Quat dq = quat_from_rotation_vector(dx.segment<3>(kTheta));
  y.v_n = dq * x.v_n + Vec3(dx.segment<3>(kV));
  y.q_nb = (dq * x.q_nb).normalized();
  y.b_a += x.q_nb.conjugate() * Vec3(dx.segment<3>(kBa));  // dba_b = C_bn dba_n
  y.b_g += dx.segment<3>(kBg);
  return y;
}
Vec15 boxminus(const EskfNominalState& a, const EskfNominalState& b) {
  Vec15 d;
  d.segment<3>(kP) = a.p_n - b.p_n;
  const Quat dq = a.q_nb * b.q_nb.conjugate();
  d.segment<3>(kTheta) = rotation_vector_from_quat(dq);
  d.segment<3>(kV) = a.v_n - dq * b.v_n;
  d.segment<3>(kBa) = b.q_nb * Vec3(a.b_a - b.b_a);
  d.segment<3>(kBg) = a.b_g - b.b_g;
  return d;
}

void symmetrise(Mat15& P) { P = 0.5 * (P + P.transpose()).eval(); }

}  // namespace

EskfEstimator::EskfEstimator(const EskfSettings& settings)
    : settings_(settings), detector_(settings.detector) {}

Vec3 EskfEstimator::earth_rate_n() const {
  if (!settings_.model_earth_rate) return Vec3::Zero();
  const double lat = context().latitude_rad;
  return context().earth_rate_radps * Vec3(std::cos(lat), 0.0, -std::sin(lat));
}

void EskfEstimator::on_initialise(const RestWindow& rest) {
  const NavigationContext& ctx = context();
  const double g = ctx.gravity_mps2;
  const RestImuStatistics stats = summarise_rest(rest.imu);
  const Vec3 f_mean = stats.mean_specific_force_b;
  // At rest |f| = g; half of it already means the "rest" window is no rest (or wrong units).
  if (!(f_mean.norm() > 0.5 * g && f_mean.norm() < 1.5 * g)) {
    throw EstimatorError("eskf: the rest window's mean specific force (" +
                         std::to_string(f_mean.norm()) + " m/s^2) is not gravity (" +
                         std::to_string(g) + " m/s^2)");
  }

  detector_ = ZeroVelocityGlrt(settings_.detector);
  if (settings_.calibrate_detector_from_rest) {
    detector_cal_ = detector_.calibrate_from_rest(rest.imu);
  } else {
    detector_cal_ = GlrtRestCalibration{};
    detector_cal_.rest = stats;
    detector_cal_.stance_threshold = detector_.stance_threshold();
    detector_cal_.still_threshold = detector_.still_threshold();
  }
  const double sigma_a = std::max(stats.sigma_a_mps2, settings_.detector.min_sigma_a_mps2);
  const double sigma_g = std::max(stats.sigma_g_radps, settings_.detector.min_sigma_g_radps);
  const double n = static_cast<double>(stats.samples);

  // Attitude from gravity. The accelerometer bias along the measured vertical is what makes
  // |f_mean| differ from the site's g (b_a = (|f| - g) u); its horizontal part is
  // indistinguishable from tilt and is left at zero (P0 below carries the ambiguity).
  const Vec3 u = f_mean.normalized();
  x_ = EskfNominalState{};
  x_.b_a = (f_mean.norm() - g) * u;
  const double roll = std::atan2(-f_mean.y(), -f_mean.z());
  const double pitch = std::atan2(f_mean.x(), std::hypot(f_mean.y(), f_mean.z()));

  // Heading from the rest window's mean field, when there is one the site model agrees with.
  heading_aided_ = false;
  rest_field_T_ = 0.0;
  rest_dip_rad_ = 0.0;
  double yaw = 0.0;
  if (settings_.use_magnetometer) {
    Vec3 m_sum = Vec3::Zero();
    std::size_t m_count = 0;
    for (const MagSample& m : rest.mag) {
      if (!std::isfinite(m.t_s) || !all_finite(m.m_b)) continue;
      if (!field_magnitude_plausible(m.m_b, ctx.field_strength_T, settings_.mag_field_tolerance))
        continue;
      m_sum += m.m_b;
      ++m_count;
    }
    if (m_count > 0) {
      const Vec3 m_mean = m_sum / static_cast<double>(m_count);
      const Vec3 m_level = level_magnetic_field(m_mean, roll, pitch);
      rest_field_T_ = m_level.norm();
      rest_dip_rad_ = std::atan2(m_level.z(), m_level.head<2>().norm());
      if (m_level.head<2>().norm() > settings_.mag_min_horizontal_fraction * m_level.norm()) {
        yaw = heading_from_level_field(m_level, ctx.declination_rad);
        heading_aided_ = true;
      }
    }
  }
  x_.q_nb = quat_from_euler(Vec3(roll, pitch, yaw));
  const Mat3 C_nb = x_.q_nb.toRotationMatrix();
  // Gyro bias: the rest mean, less the Earth rate the body sees when that is modelled.
  x_.b_g = stats.mean_omega_b - C_nb.transpose() * earth_rate_n();

  // Initial covariance, built as J Sigma J^T from independent sources:
  //   beta (2): horizontal accelerometer bias in n, sigma = accel_bias_initial_sigma;
  //   nbar (3): mean accelerometer noise over the rest window, in n, sigma_a / sqrt(n);
  //   psi  (1): heading error; bg (3): rest-mean gyro noise, sigma_g / sqrt(n).
  // The attitude was chosen so that C_nb (f_mean - b_a) = -g_n; linearising that with the
  // global error gives g_n x dtheta = C_nb (dba + nbar) (with g_n = [0, 0, g]), i.e.
  //   dtheta_x = (beta_y + nbar_y) / g,  dtheta_y = -(beta_x + nbar_x) / g,
  // and along the vertical dba_z(n) = -nbar_z. Tilt and horizontal bias are then correlated
  // exactly as the physics says: invisible at rest, separated by the first rotation.
  Eigen::Matrix<double, kN, 9> J = Eigen::Matrix<double, kN, 9>::Zero();
  J(kBa + 0, 0) = 1.0;                  // beta_x (the bias error is held in n)
  J(kBa + 1, 1) = 1.0;                  // beta_y
  J(kBa + 2, 4) = -1.0;                 // -nbar_z along the vertical
  J(kTheta + 0, 1) = 1.0 / g;           // beta_y
  J(kTheta + 1, 0) = -1.0 / g;          // beta_x
  J(kTheta + 0, 3) = 1.0 / g;           // nbar_y
  J(kTheta + 1, 2) = -1.0 / g;          // nbar_x
  J(kTheta + 2, 5) = 1.0;               // psi
  J.block<3, 3>(kBg, 6).setIdentity();  // bg
  Eigen::Matrix<double, 9, 1> sd;
  const double s_nbar = sigma_a / std::sqrt(n);
  const double s_psi =
      heading_aided_ ? settings_.mag_heading_sigma_rad : settings_.yaw_initial_sigma_no_mag_rad;
  const double s_bg = sigma_g / std::sqrt(n);
  sd << settings_.accel_bias_initial_sigma, settings_.accel_bias_initial_sigma, s_nbar, s_nbar,
      s_nbar, s_psi, s_bg, s_bg, s_bg;
  P_ = J * sd.array().square().matrix().asDiagonal() * J.transpose();
  P_.block<3, 3>(kP, kP) += Mat3::Identity() * std::pow(settings_.position_initial_sigma_m, 2);
  P_.block<3, 3>(kV, kV) += Mat3::Identity() * std::pow(settings_.velocity_initial_sigma_mps, 2);
  symmetrise(P_);

  q_accel_ = two_sided_psd(settings_.accel_noise_density);
  q_gyro_ = two_sided_psd(settings_.gyro_noise_density);
  q_accel_bias_ = settings_.accel_bias_random_walk * settings_.accel_bias_random_walk;
  q_gyro_bias_ = settings_.gyro_bias_random_walk * settings_.gyro_bias_random_walk;
  if (settings_.zaru_rate_sigma_radps > 0.0) {
    zaru_sigma_ = settings_.zaru_rate_sigma_radps;
  } else if (settings_.calibrate_detector_from_rest) {
    zaru_sigma_ = sigma_g;  // this run's per-sample gyro noise
  } else {
    zaru_sigma_ = per_sample_sigma(settings_.gyro_noise_density, 1.0 / nominal_dt_s());
  }

  gyro_sigma_per_sample_ = sigma_g;
  accel_sigma_per_sample_ = sigma_a;
  motion_tilt_sigma_ = motion_vel_sigma_ = 0.0;
  vertical_ring_.assign(settings_.detector.window_samples, Eigen::Vector2d::Zero());
  vertical_next_ = vertical_count_ = 0;
  stance_accel_sigma_ =
      settings_.stance_accel_sigma_mps2 > 0.0
          ? settings_.stance_accel_sigma_mps2
          : settings_.zupt_velocity_sigma_mps /
                (static_cast<double>(settings_.detector.window_samples) * nominal_dt_s());
  pending_rotation_.setIdentity();
  pending_steps_ = 0;
  pending_noise_var_ = 0.0;
  pending_time_s_ = 0.0;
  rotation_stretches_ = 0;
  max_segment_steps_ =
      std::max<std::size_t>(2, static_cast<std::size_t>(settings_.max_segment_s / nominal_dt_s()));
  have_prev_ = false;
  in_stance_ = false;
  prev_zupt_ = false;
  pending_flags_ = 0;
  mag_rejected_since_s_ = -1.0;
  reference_refused_since_s_ = -1.0;
  last_mag_t_s_ = -1.0;
  // The compass error's correlation time: the time the gyro's own heading error (white noise
  // and bias random walk, the process model above: q_g t + q_bg t^3 / 3) takes to reach the
  // compass's sigma. Before that the gyro holds the heading better than any pose-dependent
  // compass error can; beyond it the compass bounds the drift. 274 s with the defaults (3 deg,
  // MPU-9250 noise, 13 deg/h per 10 s bias walk).
  if (settings_.mag_error_correlation_s > 0.0) {
    mag_correlation_s_ = settings_.mag_error_correlation_s;
  } else {
    const double target = settings_.mag_heading_sigma_rad * settings_.mag_heading_sigma_rad;
    double lo = 0.0, hi = 1.0;
    auto var = [&](double t) { return q_gyro_ * t + q_gyro_bias_ * t * t * t / 3.0; };
    while (var(hi) < target && hi < 1e7) hi *= 2.0;
    for (int i = 0; i < 60; ++i) {
      const double mid = 0.5 * (lo + hi);
      (var(mid) < target ? lo : hi) = mid;
    }
    mag_correlation_s_ = hi;
  }
  zupt_count_ = zaru_count_ = mag_updates_ = segments_smoothed_ = vibration_count_ = 0;
  rotation_applied_ = false;
  reset_vibration_window();
  rest_settled_ = false;
  current_ = nullptr;
  lead_.assign(std::max<std::size_t>(
                   1, static_cast<std::size_t>(settings_.smoothing_lead_s / nominal_dt_s())),
               StepRecord{});
  lead_head_ = lead_size_ = 0;
  records_.clear();
  smoothed_.clear();
}

void EskfEstimator::predict(const ImuSample& s, double dt, bool not_rotating, Mat15& F) {
  // Trapezoidal (second-order) strapdown step between the previous and this sample: the
  // MPU-9250 gives instantaneous samples, and rest-to-rest moves then integrate to the
  // analytic displacement to O(dt^2). Sola 2017 sec. 5.3 (nominal kinematics) with Earth rate.
  const ImuSample& a = have_prev_ ? prev_ : s;
  const Vec3 w_ie = earth_rate_n();
  const Vec3 omega_b = 0.5 * (a.omega_b + s.omega_b) - x_.b_g;
  const Mat3 C0 = x_.q_nb.toRotationMatrix();
  // q_{k+1} = Exp(-w_ie dt) (x) q_k (x) Exp(omega dt): body rate on the right, the navigation
  // frame's own rotation on the left (zero-order quaternion integrator, Sola 2017 sec. 4.6).
  const Quat q1 =
      (quat_from_rotation_vector(-w_ie * dt) * x_.q_nb * quat_from_rotation_vector(omega_b * dt))
          .normalized();
  const Mat3 C1 = q1.toRotationMatrix();
  const Vec3 f_n = 0.5 * (C0 * (a.specific_force_b - x_.b_a) + C1 * (s.specific_force_b - x_.b_a));
  const Vec3 g_n(0.0, 0.0, context().gravity_mps2);
  const Vec3 a_n = f_n + g_n - 2.0 * w_ie.cross(x_.v_n);  // Coriolis is zero when w_ie is
  const Vec3 v0 = x_.v_n;
  const Vec3 v1 = x_.v_n + a_n * dt;
  // Bounds on what the sensors' scale-factor errors s_g, s_a have done since the last ZUPT (see
  // EskfSettings::gyro_scale_factor_sigma). A gyro scale error turns the attitude by s_g omega dt
  // about omega; only its horizontal part (in n) is a tilt, and a tilt e lets gravity into the
  // velocity at g e. A yaw error only turns the velocity, by |v| e, which a ZUPT does not test.
  // An accelerometer scale error adds s_a |a| to the acceleration; at rest the rest window's mean
  // absorbed it along gravity, so only the departure from rest, a = C f + g_n, counts. Both are
  // constant over a stride, so the bounds add linearly (a random walk would grow as sqrt(t)).
  const Vec3 omega_n = C0 * omega_b;
  motion_tilt_sigma_ += settings_.gyro_scale_factor_sigma * omega_n.head<2>().norm() * dt;
  motion_vel_sigma_ +=
      (settings_.accel_scale_factor_sigma * (f_n + g_n).norm() + g_n.norm() * motion_tilt_sigma_) *
      dt;
  x_.p_n += 0.5 * (x_.v_n + v1) * dt;
  x_.v_n = v1;
  x_.q_nb = q1;

  // Error-state transition, global angular error and right-invariant velocity error
  // dv = v_true - Exp(dtheta) v (Barrau & Bonnabel 2017; the velocity block of their SE_2(3)
  // error). With dv_plain = v_true - v, dv = dv_plain - [v]x dtheta, and the specific-force term
  // of the plain error, -[C f]x dtheta, cancels against d/dt [v]x dtheta = [C f + g]x dtheta:
  //   dp' = dv - [v]x dtheta,  dv' = [g_n]x dtheta - dba_n - [v]x C dbg (+ Earth-rate terms),
  //   dtheta' = -[w_ie]x dtheta - C dbg,  dba_n' = [omega_nb_n]x dba_n.
  // The transition no longer contains the measured specific force. With the plain error it did,
  // and at rest its noise (0.05 m/s^2 per sample, 5 mrad of direction) told the filter that the
  // specific force had turned, which separates tilt from horizontal bias: the estimate then
  // wandered along that unobservable direction, 1-3 mrad in 10 s with the 60 mg prior
  // (docs/tilt-accuracy.md). Linearising at -g_n only when the detector said stance left every
  // false "moving" decision at rest to do the same. Only a rotation of the body separates the
  // two (a linear move rotates the velocity error by the tilt and undoes it at the next rest),
  // which dba_n' keeps.
  const Mat3 C = 0.5 * (C0 + C1);
  const Mat3 I3 = Mat3::Identity();
  const Vec3 v_mid = 0.5 * (v0 + x_.v_n);
  const Mat3 dC = bias_frame_rotation(C1 * C0.transpose(), not_rotating, dt);
  // The transition's 3x3 blocks (rows and columns p, v, theta, b_a, b_g; the rest 0, b_g's I):
  //   F = [I dt.I A 0 0; 0 B G D E; 0 0 T 0 K; 0 0 0 dC 0; 0 0 0 0 I]
  const Mat3 A = -skew(v_mid) * dt, B = I3 - 2.0 * skew(w_ie) * dt, G = skew(g_n) * dt,
             D = -0.5 * (I3 + dC) * dt, E = -skew(v_mid) * C * dt, T = I3 - skew(w_ie) * dt,
             K = -C * dt;
  F.setIdentity();
  F.block<3, 3>(kP, kV) = I3 * dt;
  F.block<3, 3>(kP, kTheta) = A;
  F.block<3, 3>(kV, kV) = B;
  F.block<3, 3>(kV, kTheta) = G;
  F.block<3, 3>(kV, kBa) = D;
  F.block<3, 3>(kV, kBg) = E;
  F.block<3, 3>(kTheta, kTheta) = T;
  F.block<3, 3>(kTheta, kBg) = K;
  F.block<3, 3>(kBa, kBa) = dC;
  // P <- F P F^T through those blocks: 17 products of a 3x3 block with a 3x15 strip instead of
  // two dense 15x15 products (a third of the multiplications; profiled with callgrind: predict
  // was 45 % of the forward filter's instructions, mostly those products). First M = F P by block
  // rows, then M F^T by block columns; the result is made exactly symmetric from its upper
  // triangle.
  const Mat15 M = [&] {
    Mat15 m;
    auto row = [&](int b) { return P_.middleRows<3>(b); };
    m.middleRows<3>(kP) = row(kP) + dt * row(kV) + A * row(kTheta);
    m.middleRows<3>(kV) = B * row(kV) + G * row(kTheta) + D * row(kBa) + E * row(kBg);
    m.middleRows<3>(kTheta) = T * row(kTheta) + K * row(kBg);
    m.middleRows<3>(kBa) = dC * row(kBa);
    m.middleRows<3>(kBg) = row(kBg);
    return m;
  }();
  auto col = [&](int b) { return M.middleCols<3>(b); };
  P_.middleCols<3>(kP) = col(kP) + dt * col(kV) + col(kTheta) * A.transpose();
  P_.middleCols<3>(kV) = col(kV) * B.transpose() + col(kTheta) * G.transpose() +
                         col(kBa) * D.transpose() + col(kBg) * E.transpose();
  P_.middleCols<3>(kTheta) = col(kTheta) * T.transpose() + col(kBg) * K.transpose();
  P_.middleCols<3>(kBa) = col(kBa) * dC.transpose();
  P_.middleCols<3>(kBg) = col(kBg);
  P_.triangularView<Eigen::StrictlyLower>() = P_.transpose();
  // Q_i of Sola 2017 eq. 262 with the white noises as PSDs: sigma_n^2 dt^2 = (q / dt) dt^2. The
  // noises are isotropic, so rotating them into n (global error) leaves them unchanged; the gyro
  // noise reaches dv through -[v]x as it reaches dtheta through -I. Q is symmetric: so is P.
  const Mat3 Sv = skew(v_mid);
  P_.block<3, 3>(kV, kV) += (q_accel_ * I3 + q_gyro_ * Sv * Sv.transpose()) * dt;
  P_.block<3, 3>(kV, kTheta) += q_gyro_ * Sv * dt;
  P_.block<3, 3>(kTheta, kV) += q_gyro_ * Sv.transpose() * dt;
  P_.diagonal().segment<3>(kTheta).array() += q_gyro_ * dt;
  P_.diagonal().segment<3>(kBa).array() += q_accel_bias_ * dt;
  P_.diagonal().segment<3>(kBg).array() += q_gyro_bias_ * dt;
}

template <int M>
bool EskfEstimator::update(const Eigen::Matrix<double, M, 1>& y,
                           const Eigen::Matrix<double, M, kN>& H,
                           const Eigen::Matrix<double, M, M>& R, double gate_chi2,
                           bool update_biases) {
  // P H^T and H P H^T over the 3-column blocks of H that are not zero (one or two of five for
  // every update here: a ZUPT reads v alone, a ZARU theta and b_g).
  Eigen::Matrix<double, kN, M> PHt = Eigen::Matrix<double, kN, M>::Zero();
  std::array<bool, 5> used{};
  for (int b = 0; b < 5; ++b) {
    used[static_cast<std::size_t>(b)] = !H.template middleCols<3>(3 * b).isZero(0.0);
    if (used[static_cast<std::size_t>(b)])
      PHt.noalias() +=
          P_.template middleCols<3>(3 * b) * H.template middleCols<3>(3 * b).transpose();
  }
  Eigen::Matrix<double, M, M> S = R;
  for (int b = 0; b < 5; ++b)
    if (used[static_cast<std::size_t>(b)])
      S.noalias() += H.template middleCols<3>(3 * b) * PHt.template middleRows<3>(3 * b);
  const Eigen::LLT<Eigen::Matrix<double, M, M>> llt(S);
  if (llt.info() != Eigen::Success) return false;
  const double nis = y.dot(llt.solve(y));
  last_nis_ = nis;
  if (gate_chi2 > 0.0 && nis > gate_chi2) return false;
  // K = P H^T S^-1, S symmetric: K^T = S^-1 H P.
  Eigen::Matrix<double, kN, M> K = llt.solve(PHt.transpose()).transpose();
  if (!update_biases) K.template middleRows<6>(kBa).setZero();
  const Vec15 dx = K * y;
  // Joseph form (Bucy & Joseph 1968; Sola 2017 eq. 274), valid for any gain, expanded as
  //   (I - KH) P (I - KH)^T + K R K^T = P - K (PH^T)^T - (PH^T) K^T + K S K^T,
  // which costs O(15^2 M) instead of the O(15^3) of the factored form (profiled: the factored
  // products were 45 % of the filter's time at 500 Hz with two updates per sample at rest).
  // Only the upper triangle is formed; the lower one is its mirror, so P stays exactly symmetric.
  const Eigen::Matrix<double, M, kN> SKt = S * K.transpose();
  Mat15 dP;
  dP.template triangularView<Eigen::Upper>() = K * (SKt - PHt.transpose()) - PHt * K.transpose();
  P_.template triangularView<Eigen::Upper>() += dP;
  P_.template triangularView<Eigen::StrictlyLower>() = P_.transpose();
  inject(dx);
  return true;
}

Mat3 EskfEstimator::bias_frame_rotation(const Mat3& step_rotation, bool not_rotating, double dt) {
  // The bias error in n turns with the body, dba_n <- dR dba_n. A rotation that the gyro noise
  // alone could have produced carries no information, but applying it still transfers what the
  // ZUPTs know of the vertical bias (0.08 mg after a 3 s rest) to the horizontal one (60 mg):
  // a turn by phi makes the horizontal bias visible with gain phi P_hh / P_zz, 5e5 phi, so
  // 3e-5 rad of noise over a 50 ms false "rotating" decision moved the tilt by ~1 mrad
  // (measured: 1.7 mrad rms of roll over 10 s at rest). The step rotations are therefore held
  // back while their product is within k sigma of what gyro white noise gives over that many
  // steps (k = the detector's threshold_k_sigma), and applied in one piece once it is not: a real
  // turn is applied whole and exact (at 0.1 rad/s one step is 30 sigma), noise is never applied.
  rotation_applied_ = false;
  if (not_rotating) {
    pending_rotation_.setIdentity();
    pending_steps_ = 0;
    pending_noise_var_ = 0.0;
    pending_time_s_ = 0.0;
    return Mat3::Identity();
  }
  pending_rotation_ = (step_rotation * pending_rotation_).eval();
  ++pending_steps_;
  // The noise of each step's angle is sigma_g dt_k (per-sample noise times that step's own dt),
  // so the held-back product has variance sigma_g^2 sum dt_k^2. With host timestamps that come
  // in bursts (steps of 2 ms and of 500 ms in one log at a nominal 10 ms) sigma_g dt sqrt(n)
  // with the newest dt understated it by up to 250x after a long step, and the gate then let gyro
  // noise through as a rotation (measured on a static MPU6050 log: 12-16 deg of tilt wander).
  pending_noise_var_ += std::pow(gyro_sigma_per_sample_ * dt, 2);
  pending_time_s_ += dt;
  //
  // A fixed k sigma sqrt(n) is crossed sooner or later by the random walk of a long false
  // "rotating" stretch (the law of the iterated logarithm), and each crossing applied a noise
  // rotation (0.5-1 mrad of tilt on the static wedges). The boundary is therefore
  // z_n sigma sqrt(n) with z_n^2 = 4 ln n + 2 ln(pi^2 / (6 alpha)): by the union bound over n,
  // noise crosses it with probability at most sum_n exp(-z_n^2 / 2) = alpha over the whole
  // stretch. It is never below the detector's k, and grows slowly (n = 1: 3.2, 100: 5.4,
  // 10 000: 6.9 for alpha = 0.01), so a real turn (30 sigma per step at 0.1 rad/s) still
  // crosses it on its first step and is applied whole.
  if (pending_steps_ == 1) ++rotation_stretches_;
  const double n = static_cast<double>(pending_steps_);
  // The gyro bias is known only to sigma_bg (P's bias block): over the held-back time T it
  // turns the estimate by up to sigma_bg T, which is no more a rotation of the body than noise is.
  const double bias_var = P_.block<3, 3>(kBg, kBg).trace() / 3.0;
  const double noise_rad =
      std::sqrt(pending_noise_var_ + bias_var * pending_time_s_ * pending_time_s_);
  //
  // The same bound is spent over the stretches too: stretch j gets alpha_j = alpha 6 / (pi^2 j^2),
  // so that noise crosses it with probability at most alpha over the whole run, not alpha per
  // stretch. A body at rest whose detector flickers between "still" and "not still" (gyro noise
  // near gamma_g) opens hundreds of stretches; at alpha each, one of them sooner or later applied
  // a noise rotation, and at rest that one rotation is what couples the vertical bias (known to
  // 0.08 mg from the ZUPTs) to the horizontal one (60 mg), gain 1 / phi: measured on a static
  // MPU6050 log, a 4e-4 rad noise rotation at 589 s made the correlation 0.29 and the next 10 s
  // of vertical velocity noise moved the horizontal bias by 50 mg and the tilt by 3 deg. It grows
  // as sqrt(4 ln j): 1000 stretches add 3 to z, still far below a real turn (30 sigma per step).
  const double pi2_6 = std::numbers::pi * std::numbers::pi / 6.0;
  const double j = static_cast<double>(std::max<std::size_t>(rotation_stretches_, 1));
  const double z =
      std::max(settings_.detector.threshold_k_sigma,
               std::sqrt(4.0 * std::log(n) + 4.0 * std::log(j) + 2.0 * std::log(pi2_6) +
                         2.0 * std::log(pi2_6 / settings_.rotation_gate_false_alarm)));
  const double angle_rad = Eigen::AngleAxisd(pending_rotation_).angle();
  if (angle_rad <= z * noise_rad) return Mat3::Identity();
  const Mat3 out = pending_rotation_;
  pending_rotation_.setIdentity();
  pending_steps_ = 0;
  pending_noise_var_ = 0.0;
  pending_time_s_ = 0.0;
  rotation_applied_ = true;
  return out;
}

void EskfEstimator::inject(const Vec15& dx) {
  x_ = boxplus(x_, dx);
  // ESKF reset (Sola 2017 sec. 6.3 and 7.3): re-expressing the error about the corrected
  // nominal has the Jacobian G = I + [dtheta/2]x on the attitude block. It is left at
  // identity here, as Sola notes most implementations do (the term is second order): with
  // the 60 mg prior, the tilt/bias ambiguity holds 60 mrad of tilt variance, and G rotated a
  // little of it into yaw at every correction, so that yaw looked observable at rest (measured:
  // yaw sigma 52 -> 19 mrad in 12 s of rest without a single compass update).
}

bool EskfEstimator::zero_velocity_update(bool force) {
  Eigen::Matrix<double, 3, kN> H = Eigen::Matrix<double, 3, kN>::Zero();
  // The body's velocity is zero: v_b = C_bn v_n = 0. With the right-invariant error its
  // invariant innovation C_nb z_b - v = -v has the constant Jacobian dv (Barrau & Bonnabel 2017,
  // sec. 4; Hartley et al. 2020 for contact velocities): no attitude term. Linearising
  // v_true = Exp(dtheta) v + dv at the estimate instead gives -[v]x dtheta, with v the noise that
  // the ZUPT is removing: at rest it coupled the innovation to itself along the 60 mrad
  // tilt/bias direction (measured: 15 mrad of roll in 10 s).
  H.block<3, 3>(0, kV).setIdentity();
  const Vec3 y = -x_.v_n;
  const double s2 = settings_.zupt_velocity_sigma_mps * settings_.zupt_velocity_sigma_mps;
  const Mat3 R = Mat3::Identity() * s2;
  // The gate is there for one case: a body gliding at constant velocity (a table's cruise, a
  // pendulum through the bottom of a small swing), which a test on specific force passes. It judges
  // the velocity against P and the ZUPT's noise, and against the error that P does not hold: the
  // scale-factor errors (motion_vel_sigma_, see predict), which after a foot's swing (1000 deg/s,
  // 5 g) amount to 0.1-0.2 m/s. Without them the gate refused every stance of a walk (measured:
  // NIS 30-90 at the end of a foot's swing on the OpenShoe walks; the filter, once locked out,
  // never recovered: closure 6-80 % of the path), while a glide at the bottom of a pendulum's
  // swing, 0.1-0.3 m/s after a slow swing whose scale-factor bound is a few mm/s, is still refused.
  const bool gated = !force && (!settings_.zupt_gate_only_without_rotation ||
                                diagnostics_.detector.reference_valid);
  bool ok = true;
  if (gated) {
    const double nis = zupt_velocity_nis();
    last_nis_ = std::isfinite(nis) ? nis : 0.0;
    ok = nis <= settings_.zupt_gate_chi2;
  }
  if (ok) ok = update<3>(y, H, R, 0.0);
  // The ZUPT re-anchors the velocity: the scale-factor bounds start again from zero.
  if (ok) motion_tilt_sigma_ = motion_vel_sigma_ = 0.0;
  diagnostics_.zupt_nis = last_nis_;
  diagnostics_.zupt_tried = true;
  diagnostics_.zupt_applied = ok;
  if (ok) ++zupt_count_;
  return ok;
}

double EskfEstimator::zupt_velocity_nis() const {
  const double s2 = settings_.zupt_velocity_sigma_mps * settings_.zupt_velocity_sigma_mps;
  const Mat3 S =
      P_.block<3, 3>(kV, kV) + Mat3::Identity() * (s2 + motion_vel_sigma_ * motion_vel_sigma_);
  const Eigen::LLT<Mat3> llt(S);
  if (llt.info() != Eigen::Success) return std::numeric_limits<double>::infinity();
  return x_.v_n.dot(llt.solve(x_.v_n));
}

void EskfEstimator::push_vertical_residual(const ImuSample& s) {
  const Vec3 f_n = x_.q_nb * Vec3(s.specific_force_b - x_.b_a);
  vertical_ring_[vertical_next_] = f_n.head<2>();
  vertical_next_ = (vertical_next_ + 1) % vertical_ring_.size();
  vertical_count_ = std::min(vertical_count_ + 1, vertical_ring_.size());
}

bool EskfEstimator::vertical_consistent() {
  diagnostics_.vertical_nis = 0.0;
  if (vertical_count_ < vertical_ring_.size()) return false;
  Eigen::Vector2d m = Eigen::Vector2d::Zero();
  for (const Eigen::Vector2d& h : vertical_ring_) m += h;
  const double w = static_cast<double>(vertical_ring_.size());
  m /= w;
  // h = [C_nb (f - b_a)]_xy = a_h + [dtheta x g_n]_xy + dba_n,xy + noise (global attitude error,
  // bias error in n): H_theta = rows x, y of -[g_n]x, H_ba = rows x, y of I.
  const double g = context().gravity_mps2;
  Eigen::Matrix<double, 2, kN> H = Eigen::Matrix<double, 2, kN>::Zero();
  H(0, kTheta + 1) = g;
  H(1, kTheta + 0) = -g;
  H(0, kBa + 0) = 1.0;
  H(1, kBa + 1) = 1.0;
  const double r = accel_sigma_per_sample_ * accel_sigma_per_sample_ / w +
                   stance_accel_sigma_ * stance_accel_sigma_;
  const Eigen::Matrix2d S = H * P_ * H.transpose() + r * Eigen::Matrix2d::Identity();
  const double nis = m.dot(S.ldlt().solve(m));
  diagnostics_.vertical_nis = nis;
  return nis <= settings_.zupt_vertical_gate_chi2;
}

bool EskfEstimator::zero_rate_update(const ImuSample& s) {
  // At rest the gyro reads omega = b_g + C_bn w_ie + noise. With C_true = Exp(dtheta) C the
  // Earth-rate term adds C_bn [w_ie]x dtheta (negligible on a bench, kept for exactness).
  const Vec3 w_ie = earth_rate_n();
  const Mat3 C_bn = x_.q_nb.toRotationMatrix().transpose();
  Eigen::Matrix<double, 3, kN> H = Eigen::Matrix<double, 3, kN>::Zero();
  H.block<3, 3>(0, kTheta) = C_bn * skew(w_ie);
  H.block<3, 3>(0, kBg).setIdentity();
  const Vec3 y = s.omega_b - C_bn * w_ie - x_.b_g;
  const Mat3 R = Mat3::Identity() * (zaru_sigma_ * zaru_sigma_);
  const bool ok = update<3>(y, H, R, settings_.zaru_gate_chi2);
  diagnostics_.zaru_nis = last_nis_;
  diagnostics_.zaru_tried = true;
  diagnostics_.zaru_applied = ok;
  if (ok) ++zaru_count_;
  return ok;
}

void EskfEstimator::reset_vibration_window() { vib_ = VibrationWindow{}; }

void EskfEstimator::accumulate_vibration_window(const ImuSample& s, double dt) {
  // a = C_nb (f - b_a) + g_n, the acceleration the filter integrates (Coriolis, zero without
  // Earth rate and at the few cm/s of a vibration, left out).
  const Vec3 a =
      x_.q_nb * Vec3(s.specific_force_b - x_.b_a) + Vec3(0.0, 0.0, context().gravity_mps2);
  VibrationWindow& v = vib_;
  if (v.samples++ == 0) {  // the first sample opens the window: tau = 0, w = 0, s = 0
    v.a_prev = a;
    return;
  }
  // Trapezoids, as predict() integrates; each interval weighs its end values by its dt.
  const Vec3 w_prev = v.w;
  v.w += 0.5 * (v.a_prev + a) * dt;
  v.s += 0.5 * (w_prev + v.w) * dt;
  v.a_prev = a;
  v.T += dt;
  const double tau = v.T;
  v.sum_tau += tau * dt;
  v.sum_tau2 += tau * tau * dt;
  v.sum_a += a * dt;
  v.sum_a2 += a.cwiseProduct(a) * dt;
  v.sum_w += v.w * dt;
  v.sum_w2 += v.w.cwiseProduct(v.w) * dt;
  v.sum_w_tau += v.w * (tau * dt);
  v.sum_s += v.s * dt;
  v.sum_s2 += v.s.cwiseProduct(v.s) * dt;
  v.sum_s_tau += v.s * (tau * dt);
}

bool EskfEstimator::vibration_window_update() {
  // The window [t0, t] (T = t - t0) held no ZUPT, no turn and no time gap. See docs/vibration.md.
  const VibrationWindow& v = vib_;
  diagnostics_.vibration_window_closed = true;
  diagnostics_.vibration_nis = diagnostics_.vibration_cycles = diagnostics_.vibration_accel_ratio =
      0.0;
  diagnostics_.vibration_trend_nis = 0.0;
  const double T = v.T;
  const auto n = static_cast<double>(v.samples - 1);
  if (!(T > 0.0) || n < 2.0) return false;
  // 1. Is there motion at all? Under noise alone sum_i var(a_i) / sigma_a^2 is chi-square with
  //    about 3n degrees of freedom over n: mean 3, std sqrt(6 / n); k of the detector's.
  const Vec3 a_mean = v.sum_a / T;
  const Vec3 var_a = (v.sum_a2 / T - a_mean.cwiseProduct(a_mean)).cwiseMax(0.0);
  const double sa2 = accel_sigma_per_sample_ * accel_sigma_per_sample_;
  const double ratio = var_a.sum() / sa2;
  diagnostics_.vibration_accel_ratio = ratio;
  if (ratio <= 3.0 + settings_.detector.threshold_k_sigma * std::sqrt(6.0 / n)) return false;
  // 2. Does it go back and forth? Rice's mean frequency of the velocity excursion
  //    u = w - mean(w): omega^2 = var(du/dt) / var(u), du/dt = a less its noise.
  const Vec3 w_mean = v.sum_w / T;
  const Vec3 var_u = (v.sum_w2 / T - w_mean.cwiseProduct(w_mean)).cwiseMax(0.0);
  const double a_sig2 = var_a.sum() - 3.0 * sa2;
  const double u2 = var_u.sum();
  const double cycles = u2 > 0.0 ? std::sqrt(a_sig2 / u2) * T / (2.0 * std::numbers::pi) : 0.0;
  diagnostics_.vibration_cycles = cycles;
  if (cycles < settings_.vibration_min_cycles) return false;
  const double omega = 2.0 * std::numbers::pi * cycles / T;
  const double g = context().gravity_mps2;
  const Mat3 Sg = skew(Vec3(0.0, 0.0, g));
  const Mat3 C = x_.q_nb.toRotationMatrix();
  // 3. Does it stay in place? In place the excursion u has no trend: its least-squares slope
  //    beta over the window (a mean acceleration) is what the cycles leave, 12 rms(u_i) /
  //    (omega T^2) for a sinusoid of any phase and any number of cycles, plus the filter's own
  //    acceleration error [g]x dtheta - dba_n (at mid-window: + (T/2) [g]x C dbg) from P, plus
  //    the slope of the accelerometer's noise, 1.2 q_a / T, and of the tilt the gyro noise walks,
  //    g^2 q_g T / 3. A speed-up or a slow-down under vibration fails it.
  const double tau_mean = v.sum_tau / T;
  const double tau_var = v.sum_tau2 / T - tau_mean * tau_mean;
  const Vec3 beta = (v.sum_w_tau / T - w_mean * tau_mean) / tau_var;
  Eigen::Matrix<double, 3, kN> J = Eigen::Matrix<double, 3, kN>::Zero();
  J.block<3, 3>(0, kTheta) = Sg;
  J.block<3, 3>(0, kBa) = -Mat3::Identity();
  J.block<3, 3>(0, kBg) = 0.5 * T * Sg * C;
  Mat3 B = J * P_ * J.transpose();
  for (int i = 0; i < 3; ++i) {
    const double leak = 12.0 * std::sqrt(var_u(i)) / (omega * T * T);
    B(i, i) += leak * leak + 1.2 * q_accel_ / T + (i < 2 ? g * g * q_gyro_ * T / 3.0 : 0.0);
  }
  const Eigen::LLT<Mat3> trend(B);
  if (trend.info() != Eigen::Success) return false;
  diagnostics_.vibration_trend_nis = beta.dot(trend.solve(beta));
  if (diagnostics_.vibration_trend_nis > settings_.vibration_gate_chi2) return false;
  diagnostics_.vibration_tried = true;

  // The displacement about the window's mean, x(tau) = s(tau) - mean(w) tau, per axis: its
  // variance sets the residual of the mean velocity, (p(t) - p(t0)) / T.
  const Vec3 x_mean = v.sum_s / T - w_mean * (v.sum_tau / T);
  const Vec3 x2_mean = v.sum_s2 / T - 2.0 * w_mean.cwiseProduct(v.sum_s_tau / T) +
                       w_mean.cwiseProduct(w_mean) * (v.sum_tau2 / T);
  const Vec3 var_x = (x2_mean - x_mean.cwiseProduct(x_mean)).cwiseMax(0.0);

  // The filter's estimate of the window's mean velocity: its velocity now less the excursion
  // from the window's mean to now. The measurement says it is zero.
  const Vec3 m = x_.v_n - (v.w - w_mean);
  const Vec3 y = -m;
  // mean over tau of dv(tau), from the error state now: dv' = [g]x dtheta - dba_n and
  // dtheta' = -C dbg (predict), integrated back over the window:
  //   mean dv = dv - (T/2) [g]x dtheta + (T/2) dba_n - (T^2/6) [g]x C dbg.
  // The -[v]x dtheta of the right-invariant error is left out, as in the ZUPT: v is what the
  // update removes.
  Eigen::Matrix<double, 3, kN> H = Eigen::Matrix<double, 3, kN>::Zero();
  H.block<3, 3>(0, kV).setIdentity();
  H.block<3, 3>(0, kTheta) = -0.5 * T * Sg;
  H.block<3, 3>(0, kBa) = 0.5 * T * Mat3::Identity();
  H.block<3, 3>(0, kBg) = -(T * T / 6.0) * Sg * C;
  // Noise, per axis: the residual (p(t) - p(t0)) / T of a vibration of random phase,
  // var = 2 var(x) / T^2; the accelerometer's white noise inside the window's mean, q_a T / 3;
  // on the horizontal axes the gyro's, through the tilt it walks during the window, g^2 q_g
  // T^3 / 20.
  Mat3 R = Mat3::Zero();
  for (int i = 0; i < 3; ++i) {
    R(i, i) = 2.0 * var_x(i) / (T * T) + q_accel_ * T / 3.0 +
              (i < 2 ? g * g * q_gyro_ * T * T * T / 20.0 : 0.0);
  }
  const bool ok = update<3>(y, H, R, settings_.vibration_gate_chi2);
  diagnostics_.vibration_nis = last_nis_;
  diagnostics_.vibration_applied = ok;
  if (ok) ++vibration_count_;
  return ok;
}

Estimate EskfEstimator::on_imu(const ImuSample& s, double dt) {
  const bool gap = dt > gate.gap_factor * nominal_dt_s();
  if (gap) {
    // The trapezoid may not straddle a gap in the data, and the detector's rest reference cannot
    // be carried across it (the body may have turned unseen). The detector's window is kept: a
    // window that straddles a gap holds samples from both sides, and if the body moved in between
    // they disagree and the test says "moving", the safe side. Forgetting the window instead made
    // every "gap" cost W samples without any zero-velocity decision, and host timestamps that
    // arrive in bursts (a static MPU6050 log: 4.5 "gaps" of 50-500 ms a second at a mean 10 ms,
    // no sample lost) then left ZUPT and ZARU off 80 % of the time at rest.
    detector_.forget_reference();
    have_prev_ = false;
  }
  detector_.set_gyro_bias(x_.b_g + x_.q_nb.conjugate() * earth_rate_n());
  const ZeroVelocityDecision d = detector_.update(s);
  diagnostics_.detector = d;
  diagnostics_.zupt_tried = diagnostics_.zaru_tried = false;
  diagnostics_.zupt_applied = diagnostics_.zaru_applied = false;
  diagnostics_.vibration_window_closed = diagnostics_.vibration_tried = false;
  diagnostics_.vibration_applied = false;

  if (settings_.smoothing) {
    if ((prev_zupt_ && !d.stance) || records_.size() >= max_segment_steps_) {
      if (rest_settled_) {
        // Leaving a settled rest: the lead of rest samples (the detector's late samples of the
        // onset among them) opens the new segment, anchored in the rest.
        for (std::size_t i = 0; i < lead_size_; ++i)
          records_.push_back(lead_[(lead_head_ + lead_.size() - lead_size_ + i) % lead_.size()]);
        lead_size_ = 0;
      } else {
        close_segment();  // the body leaves rest: the previous rest-to-rest segment is complete
      }
      rest_settled_ = false;
    } else if (prev_zupt_ && !rest_settled_ &&
               s.t_s - stance_since_s_ >= settings_.smoothing_settle_s) {
      // Settled in the next rest: the ZUPTs pin the state, so the rest of this rest gains nothing
      // from smoothing. Close the segment now; while the rest lasts only its newest
      // smoothing_lead_s are kept, in a ring, to open the next segment (profiled: smoothing whole
      // rests was 80 % of the filter's time and held three 15x15 matrices per rest sample).
      close_segment();
      rest_settled_ = true;
      lead_size_ = 0;
    }
  }

  Mat15 F;
  predict(s, dt, d.still, F);
  push_vertical_residual(s);
  if (settings_.smoothing) {
    if (rest_settled_) {
      current_ = &lead_[lead_head_];
      lead_head_ = (lead_head_ + 1) % lead_.size();
      lead_size_ = std::min(lead_size_ + 1, lead_.size());
    } else {
      records_.emplace_back();
      current_ = &records_.back();
    }
    StepRecord& r = *current_;
    r.t_s = s.t_s;
    r.F = F;
    r.x_prior = x_;
    r.P_prior = P_;
  }

  // A rest the detector's reference alone refuses while the velocity says rest: see
  // EskfSettings::reference_renew_after_s. The detector takes a new reference from the next
  // still window.
  diagnostics_.reference_renewed = false;
  if (settings_.reference_renew_after_s > 0.0 && d.refused_by_reference &&
      zupt_velocity_nis() <= settings_.zupt_gate_chi2) {
    if (reference_refused_since_s_ < 0.0) {
      reference_refused_since_s_ = s.t_s;
    } else if (s.t_s - reference_refused_since_s_ >= settings_.reference_renew_after_s) {
      detector_.renew_reference();
      reference_refused_since_s_ = -1.0;
      diagnostics_.reference_renewed = true;
    }
  } else {
    reference_refused_since_s_ = -1.0;
  }
  if (d.stance && !in_stance_) stance_since_s_ = s.t_s;
  in_stance_ = d.stance;
  const bool force = d.stance && s.t_s - stance_since_s_ >= settings_.zupt_force_after_s;
  std::uint32_t flags = kFlagNone;
  bool confirmed = d.stance && s.t_s - stance_since_s_ >= settings_.zupt_min_stance_s;
  diagnostics_.vertical_refused = false;
  if (confirmed && settings_.zupt_vertical_gate && !force && !vertical_consistent()) {
    confirmed = false;
    diagnostics_.vertical_refused = true;
  }
  if (confirmed && zero_velocity_update(force)) flags |= kFlagStance;
  if (d.still && zero_rate_update(s)) flags |= kFlagStill;
  prev_zupt_ = (flags & kFlagStance) != 0;
  if (settings_.vibration_update) {
    // A window runs while there is no ZUPT, no turn beyond gyro noise and no gap; it is judged
    // once it spans vibration_window_s, and the next one starts after it.
    if (gap || prev_zupt_ || rotation_applied_) {
      reset_vibration_window();
    } else {
      accumulate_vibration_window(s, dt);
      if (vib_.T >= settings_.vibration_window_s) {
        if (vibration_window_update()) flags |= kFlagVibration;
        reset_vibration_window();
        accumulate_vibration_window(s, dt);  // this sample opens the next window
      }
    }
  }
  flags |= pending_flags_;
  pending_flags_ = 0;

  if (settings_.smoothing) {
    StepRecord& r = *current_;
    r.x_post = x_;
    r.P_post = P_;
    r.flags = flags;
  }
  prev_ = s;
  have_prev_ = true;
  return make_estimate(s.t_s, x_, flags);
}

bool EskfEstimator::on_mag(const MagSample& s) {
  if (!settings_.use_magnetometer || !heading_aided_) {
    // Without an absolute heading at the start the navigation frame is the initial body
    // heading; a compass would fight it, so the samples are accepted and not used.
    return true;
  }
  const NavigationContext& ctx = context();
  if (!field_magnitude_plausible(s.m_b, ctx.field_strength_T, settings_.mag_field_tolerance)) {
    return false;  // a nearby motor or steel part: the heading would be wrong
  }
  const Mat3 C = x_.q_nb.toRotationMatrix();
  if (!field_matches_rest(C * s.m_b)) return false;  // not the field the rest window saw
  const Vec3 rpy = euler_from_dcm(C);
  const Vec3 m_level = level_magnetic_field(s.m_b, rpy.x(), rpy.y());
  if (m_level.head<2>().norm() < settings_.mag_min_horizontal_fraction * m_level.norm()) {
    return false;
  }
  const double d = C(0, 0) * C(0, 0) + C(1, 0) * C(1, 0);
  if (d < 1e-4) return false;  // pitch within 0.6 deg of vertical: yaw undefined
  // Yaw only: H = dtheta_z. yaw = atan2(C10, C00) also moves with dtheta_x,y by
  // -C20 (C00, C10) / d, but the "measured" heading is levelled with the estimated roll and pitch,
  // so it moves with them too, by ~tan(inclination) times a tilt error (1.6 at 58 deg). Letting
  // the compass correct tilt closed a loop: tilt moved the heading, the heading moved the tilt
  // (measured: 150 mrad of tilt in 30 s at rest). Yaw-only keeps the compass on the one angle it
  // observes; the tilt comes from gravity, ZUPT and ZARU.
  Eigen::Matrix<double, 1, kN> H = Eigen::Matrix<double, 1, kN>::Zero();
  H(0, kTheta + 2) = 1.0;
  Eigen::Matrix<double, 1, 1> y;
  y(0) = wrap_pi(heading_from_level_field(m_level, ctx.declination_rad) - rpy.z());
  Eigen::Matrix<double, 1, 1> R;
  R(0) = settings_.mag_heading_sigma_rad * settings_.mag_heading_sigma_rad;

  // The gate judges one sample: its error is sigma_m whether or not it is correlated with the
  // next one's.
  const double S = (H * P_ * H.transpose())(0) + R(0);
  diagnostics_.mag_nis = y(0) * y(0) / S;
  ++diagnostics_.mag_tried;
  if (y(0) * y(0) / S > settings_.mag_gate_chi2) {
    if (mag_rejected_since_s_ < 0.0) mag_rejected_since_s_ = s.t_s;
    if (s.t_s - mag_rejected_since_s_ < settings_.mag_reacquire_after_s) return false;
    // The compass has disagreed for long with a field of the rest window's magnitude and dip
    // (field_matches_rest above): trust it again by admitting that the yaw is uncertain by the
    // innovation (adding to a diagonal keeps P positive definite). The update below still
    // weighs it with the correlated-error R, so the yaw turns towards it over many samples
    // instead of jumping to one of them.
    P_(kTheta + 2, kTheta + 2) += y(0) * y(0);
  }
  // The compass error is not white: residual hard and soft iron, the sensor's misalignment and
  // the building's steel give each pose and place its own heading error, which stays as long as
  // the body stays (or comes back). Taken as white at 100 Hz, 3 deg became 0.3 deg within a
  // second; the filter then followed the pose-dependent error and, through the yaw-bias
  // correlation, moved the gyro bias after it (measured on RepoIMU T-stick trials: 3-7 deg of
  // pose-dependent heading error, gyro bias dragged by 0.3 deg/s in 40 s, eskf 1.2-38 deg
  // against 0.8-2.2 deg of bare gyro integration). A first-order Gauss-Markov error of
  // correlation time tau sampled every dt carries the information of white noise of variance
  // sigma^2 2 tau / dt (Maybeck 1979, vol. 1 sec. 4.11; Bar-Shalom et al. 2001 sec. 8.3), and
  // that also makes the compass's weight independent of its sample rate.
  const double dt_m = last_mag_t_s_ < 0.0 ? nominal_dt_s() : s.t_s - last_mag_t_s_;
  last_mag_t_s_ = s.t_s;
  R(0) *= std::max(1.0, 2.0 * mag_correlation_s_ / std::max(dt_m, nominal_dt_s()));
  mag_rejected_since_s_ = -1.0;
  // Nor does a heading reading tell the biases anything that rest does not tell better (ZARU
  // sees each gyro axis directly; a compass sees one combination of them, through a pose-dependent
  // error): the update leaves both bias blocks alone (a Schmidt "consider" update: the gain
  // rows are zeroed and the Joseph form keeps P consistent with that gain).
  if (!update<1>(y, H, R, 0.0, /*update_biases=*/false)) return false;
  ++mag_updates_;
  pending_flags_ |= kFlagYawCorrection;
  if (settings_.smoothing && current_ != nullptr) {
    // The update belongs to the posterior of the last IMU step (before the next prediction).
    current_->x_post = x_;
    current_->P_post = P_;
  }
  return true;
}

bool EskfEstimator::field_matches_rest(const Vec3& m_n) const {
  // A disturbance d added to the rest field F changes its magnitude by up to |d| and its
  // direction by up to asin(|d| / F): the magnitude test and this dip test are one bound,
  // |d| <= tolerance F, on the two things a yaw-only compass can check without knowing yaw. The
  // rest window's own field is the reference (the site model may be unknown, or off by the
  // building's steel that is also in the rest window; judged against the WMM only, a field that
  // kept its magnitude but turned passed).
  if (!(rest_field_T_ > 0.0)) return true;
  const double norm = m_n.norm();
  if (!(norm > 0.0)) return false;
  const double tol = settings_.mag_field_tolerance;
  if (std::abs(norm - rest_field_T_) > tol * rest_field_T_) return false;
  const double dip = std::atan2(m_n.z(), m_n.head<2>().norm());
  return std::abs(dip - rest_dip_rad_) <= std::asin(std::min(1.0, tol));
}

Estimate EskfEstimator::make_estimate(double t_s, const EskfNominalState& x,
                                      std::uint32_t flags) const {
  Estimate e;
  e.t_s = t_s;
  e.p_n = x.p_n;
  e.v_n = x.v_n;
  e.q_nb = x.q_nb;
  e.rpy = euler_from_quat(x.q_nb);
  e.flags = flags;
  return e;
}

void EskfEstimator::close_segment() {
  if (records_.empty()) return;
  // Rauch-Tung-Striebel backward pass (Rauch, Tung & Striebel 1965) in error-state form: the
  // smoothed error about step k's posterior is G_k times the smoothed state's error about step
  // k+1's prior, G_k = P+_k F_{k+1}^T (P-_{k+1})^-1. Smoothed covariances are not needed for
  // the mean recursion nor reported, so they are not formed, and neither is G_k: only its
  // product with one vector, P+_k (F_{k+1}^T ((P-_{k+1})^-1 d)): one Cholesky factorisation and
  // three matrix-vector products instead of a 15x15 product and a 15-column pivoting solve.
  // records_[k].x_post is overwritten by the smoothed state once step k is done.
  for (std::size_t k = records_.size() - 1; k-- > 0;) {
    StepRecord& r0 = records_[k];
    const StepRecord& r1 = records_[k + 1];
    const Vec15 d = boxminus(r1.x_post, r1.x_prior);
    Vec15 u;
    const Eigen::LLT<Mat15> llt(r1.P_prior);
    if (llt.info() == Eigen::Success)
      u = llt.solve(d);
    else
      u = Eigen::LDLT<Mat15>(r1.P_prior).solve(d);  // semi-definite to rounding
    const Vec15 dx = r0.P_post * (r1.F.transpose() * u);
    r0.x_post = boxplus(r0.x_post, dx);
  }
  for (const StepRecord& r : records_) {
    smoothed_.push_back(make_estimate(r.t_s, r.x_post, r.flags | kFlagSmoothed));
  }
  records_.clear();  // keeps the capacity: the next segment reuses it
  ++segments_smoothed_;
}

void EskfEstimator::finish(std::vector<Estimate>& track) {
  if (!settings_.smoothing) return;
  close_segment();
  // Both sequences are in time order; copy the smoothed values onto the matching entries and
  // keep each entry's own flags (the gate's time-gap and magnetometer flags among them).
  std::size_t j = 0;
  for (Estimate& e : track) {
    if ((e.flags & kFlagInvalidInput) != 0) continue;
    while (j < smoothed_.size() && smoothed_[j].t_s < e.t_s) ++j;
    if (j == smoothed_.size()) break;
    if (smoothed_[j].t_s != e.t_s) continue;
    const std::uint32_t flags = e.flags | kFlagSmoothed;
    e = smoothed_[j];
    e.flags = flags;
  }
  smoothed_.clear();
}

}  // namespace hikz
