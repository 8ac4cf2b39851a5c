#include "hikz/zero_velocity_glrt.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "hikz/estimator.h"

namespace hikz {

namespace {

double model_threshold(double dof, std::size_t window_samples, double k_sigma) {
  const double w = static_cast<double>(window_samples);
  return (dof + k_sigma * std::sqrt(2.0 * dof)) / w;
}

void require_window(std::size_t window_samples) {
  if (window_samples < 2) {
    throw EstimatorError("zero-velocity GLRT: the window needs at least 2 samples");
  }
}

}  // namespace

double glrt_model_threshold(std::size_t window_samples, double k_sigma) {
  const double w = static_cast<double>(window_samples);
  return model_threshold(6.0 * w - 2.0, window_samples, k_sigma);
}

double are_model_threshold(std::size_t window_samples, double k_sigma) {
  const double w = static_cast<double>(window_samples);
  return model_threshold(3.0 * w, window_samples, k_sigma);
}

double reference_model_threshold(std::size_t window_samples, std::size_t reference_samples,
                                 double k_sigma) {
  const double w = static_cast<double>(window_samples);
  const double n = static_cast<double>(std::max<std::size_t>(reference_samples, 1));
  const double mean = 3.0 * w * (1.0 + 1.0 / n);
  const double var = 6.0 * w + 12.0 * w / n + 6.0 * w * w / (n * n);
  return (mean + k_sigma * std::sqrt(var)) / w;
}

RestImuStatistics summarise_rest(std::span<const ImuSample> rest) {
  if (rest.size() < 2) {
    throw EstimatorError("zero-velocity GLRT: a rest window needs at least 2 samples, got " +
                         std::to_string(rest.size()));
  }
  RestImuStatistics r;
  r.samples = rest.size();
  const double n = static_cast<double>(rest.size());
  for (const auto& s : rest) {
    r.mean_specific_force_b += s.specific_force_b;
    r.mean_omega_b += s.omega_b;
  }
  r.mean_specific_force_b /= n;
  r.mean_omega_b /= n;
  double ss_a = 0.0, ss_g = 0.0;
  for (const auto& s : rest) {
    ss_a += (s.specific_force_b - r.mean_specific_force_b).squaredNorm();
    ss_g += (s.omega_b - r.mean_omega_b).squaredNorm();
  }
  // Pooled over 3 axes, unbiased (n - 1) per axis.
  r.sigma_a_mps2 = std::sqrt(ss_a / (3.0 * (n - 1.0)));
  r.sigma_g_radps = std::sqrt(ss_g / (3.0 * (n - 1.0)));
  return r;
}

GlrtStatistics glrt_statistics(std::span<const ImuSample> window,
                               const ZeroVelocityGlrtSettings& st) {
  GlrtStatistics out;
  if (window.empty()) return out;
  Vec3 sum_f = Vec3::Zero();
  for (const auto& s : window) sum_f += s.specific_force_b;
  const double norm = sum_f.norm();
  // Skog 2010 eq. 11: deviation from g along the window's mean specific-force direction.
  const Vec3 g_dir = norm > 0.0 ? Vec3(st.gravity_mps2 * sum_f / norm) : Vec3::Zero();
  double acc = 0.0, gyr = 0.0;
  for (const auto& s : window) {
    acc += (s.specific_force_b - g_dir).squaredNorm();
    gyr += (s.omega_b - st.gyro_bias_radps).squaredNorm();
  }
  const double w = static_cast<double>(window.size());
  const double inv_va = 1.0 / (st.sigma_a_mps2 * st.sigma_a_mps2);
  const double inv_vg = 1.0 / (st.sigma_g_radps * st.sigma_g_radps);
  out.rate_statistic = gyr * inv_vg / w;
  out.statistic = acc * inv_va / w + out.rate_statistic;
  return out;
}

ZeroVelocityGlrt::ZeroVelocityGlrt(const ZeroVelocityGlrtSettings& settings) : settings_(settings) {
  require_window(settings_.window_samples);
  if (!(settings_.sigma_a_mps2 > 0.0) || !(settings_.sigma_g_radps > 0.0)) {
    throw EstimatorError("zero-velocity GLRT: sigma_a and sigma_g must be positive");
  }
  ring_.resize(settings_.window_samples);
  derive_thresholds();
}

void ZeroVelocityGlrt::derive_thresholds() {
  const std::size_t w = settings_.window_samples;
  const double k = settings_.threshold_k_sigma;
  stance_threshold_ =
      settings_.stance_threshold > 0.0 ? settings_.stance_threshold : glrt_model_threshold(w, k);
  still_threshold_ =
      settings_.still_threshold > 0.0 ? settings_.still_threshold : are_model_threshold(w, k);
}

GlrtRestCalibration ZeroVelocityGlrt::calibrate_from_rest(std::span<const ImuSample> rest) {
  GlrtRestCalibration cal;
  cal.rest = summarise_rest(rest);
  settings_.sigma_a_mps2 = std::max(cal.rest.sigma_a_mps2, settings_.min_sigma_a_mps2);
  settings_.sigma_g_radps = std::max(cal.rest.sigma_g_radps, settings_.min_sigma_g_radps);
  settings_.gravity_mps2 = cal.rest.mean_specific_force_b.norm();
  settings_.gyro_bias_radps = cal.rest.mean_omega_b;

  const std::size_t w = settings_.window_samples;
  const double k = settings_.threshold_k_sigma;
  double stance = glrt_model_threshold(w, k);
  double still = are_model_threshold(w, k);
  if (rest.size() >= w) {
    // Sliding windows overlap, so they are not independent, but mean and variance estimates
    // over them stay unbiased.
    const std::size_t n = rest.size() - w + 1;
    double s1 = 0.0, s2 = 0.0, g1 = 0.0, g2 = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      const GlrtStatistics t = glrt_statistics(rest.subspan(i, w), settings_);
      s1 += t.statistic;
      s2 += t.statistic * t.statistic;
      g1 += t.rate_statistic;
      g2 += t.rate_statistic * t.rate_statistic;
    }
    const double dn = static_cast<double>(n);
    cal.rest_windows = n;
    cal.rest_statistic_mean = s1 / dn;
    cal.rest_statistic_std =
        std::sqrt(std::max(0.0, s2 / dn - cal.rest_statistic_mean * cal.rest_statistic_mean));
    const double g_mean = g1 / dn;
    const double g_std = std::sqrt(std::max(0.0, g2 / dn - g_mean * g_mean));
    stance = std::max(stance, cal.rest_statistic_mean + k * cal.rest_statistic_std);
    still = std::max(still, g_mean + k * g_std);
  }
  settings_.stance_threshold = stance;
  settings_.still_threshold = still;
  derive_thresholds();
  cal.stance_threshold = stance_threshold_;
  cal.still_threshold = still_threshold_;
  reset();
  // The rest window is the first reference: the body is at rest and has not rotated.
  reference_valid_ = true;
  f_ref_ = cal.rest.mean_specific_force_b;
  reference_samples_ = std::min(rest.size(), settings_.reference_max_samples);
  rotation_since_reference_rad_ = 0.0;
  return cal;
}

void ZeroVelocityGlrt::propagate_reference(const ImuSample& s) {
  if (!reference_valid_ || !have_last_) return;
  const double dt = s.t_s - last_.t_s;
  if (!(dt > 0.0)) return;
  // A vector fixed in n, seen from a body turning at omega: v_b <- Exp(-omega dt) v_b.
  const Vec3 omega = 0.5 * (s.omega_b + last_.omega_b) - settings_.gyro_bias_radps;
  const double angle = omega.norm() * dt;
  if (angle > 0.0) f_ref_ = Eigen::AngleAxisd(-angle, omega.normalized()) * f_ref_;
  // The sum of the step angles bounds the net rotation (conservative for wobbles).
  rotation_since_reference_rad_ += angle;
  if (rotation_since_reference_rad_ > settings_.reference_max_rotation_rad) {
    reference_valid_ = false;
  }
}

void ZeroVelocityGlrt::update_reference(const ImuSample& s, const Vec3& window_mean_f) {
  if (!settings_.use_rest_reference) return;
  if (!reference_valid_) {
    reference_valid_ = true;
    f_ref_ = window_mean_f;
    reference_samples_ = settings_.window_samples;
  } else {
    reference_samples_ = std::min(reference_samples_ + 1, settings_.reference_max_samples);
    f_ref_ += (s.specific_force_b - f_ref_) / static_cast<double>(reference_samples_);
  }
  rotation_since_reference_rad_ = 0.0;
}

void ZeroVelocityGlrt::adapt_threshold(double statistic, double dt_s) {
  // Otsu's split (Otsu 1979) of the distribution of log10 T: the threshold that best separates
  // the still and the moving populations of this recording, whatever its device, rate or gait.
  // Online and causal: the histogram forgets with adaptive_memory_s; one pass over the bins per
  // sample, no allocation. The bins are kept unscaled (hist_scale_), so forgetting costs one
  // multiplication, and renormalised before the new counts' weight 1 / scale grows large.
  const double decay = std::exp(-std::max(0.0, dt_s) / settings_.adaptive_memory_s);
  const double x = std::log10(std::max(statistic, 1e-300));
  const int bin = std::clamp(static_cast<int>((x - kHistLo) / (kHistHi - kHistLo) * kHistBins), 0,
                             kHistBins - 1);
  auto bin_at = [this](int i) -> double& { return hist_[static_cast<std::size_t>(i)]; };
  hist_scale_ *= decay;
  if (hist_scale_ < 1e-12) {
    for (double& h : hist_) h *= hist_scale_;
    hist_total_ *= hist_scale_;
    hist_sum_ *= hist_scale_;
    hist_scale_ = 1.0;
  }
  const double weight = 1.0 / hist_scale_;
  bin_at(bin) += weight;
  hist_total_ += weight;
  hist_sum_ += weight * bin;
  const double total = hist_total_, sum = hist_sum_;
  double w0 = 0.0, s0 = 0.0, best = -1.0;
  int split = -1;
  double best_m0 = 0.0, best_m1 = 0.0, best_w0 = 0.0;
  for (int i = 0; i < kHistBins - 1; ++i) {
    w0 += bin_at(i);
    s0 += bin_at(i) * i;
    const double w1 = total - w0;
    if (w0 <= 0.0 || w1 <= 0.0) continue;
    const double m0 = s0 / w0, m1 = (sum - s0) / w1;
    const double between = w0 * w1 * (m1 - m0) * (m1 - m0);
    if (between > best) {
      best = between;
      split = i;
      best_m0 = m0;
      best_m1 = m1;
      best_w0 = w0;
    }
  }
  adapted_threshold_ = 0.0;
  if (split < 0 || !(total > 0.0)) return;
  const double bin_decades = (kHistHi - kHistLo) / kHistBins;
  const double f0 = best_w0 / total;
  if ((best_m1 - best_m0) * bin_decades < settings_.adaptive_min_separation_decades) return;
  if (f0 < settings_.adaptive_min_class_fraction ||
      1.0 - f0 < settings_.adaptive_min_class_fraction)
    return;
  adapted_threshold_ = std::pow(10.0, kHistLo + (split + 1) * bin_decades);
}

ZeroVelocityDecision ZeroVelocityGlrt::update(const ImuSample& s) {
  const double step_dt = have_last_ ? s.t_s - last_.t_s : 0.0;
  propagate_reference(s);
  last_ = s;
  have_last_ = true;
  ring_[next_] = s;
  next_ = (next_ + 1) % ring_.size();
  count_ = std::min(count_ + 1, ring_.size());
  ZeroVelocityDecision d;
  d.t_s = s.t_s;
  d.window_full = count_ == ring_.size();
  // The statistics are sums, so the ring's order does not matter; before it fills, use what
  // there is (never decided as stance: see below).
  const std::span<const ImuSample> window(ring_.data(), count_);
  const GlrtStatistics t = glrt_statistics(window, settings_);
  d.statistic = t.statistic;
  d.rate_statistic = t.rate_statistic;
  if (settings_.adaptive_threshold && d.window_full) adapt_threshold(t.statistic, step_dt);
  d.stance = d.window_full && t.statistic < current_stance_threshold();
  d.still = d.window_full && t.rate_statistic < still_threshold_;
  Vec3 mean_f = Vec3::Zero();
  for (const ImuSample& w : window) mean_f += w.specific_force_b;
  mean_f /= static_cast<double>(window.size());
  if (settings_.use_rest_reference && reference_valid_) {
    double acc = 0.0;
    for (const ImuSample& w : window) acc += (w.specific_force_b - f_ref_).squaredNorm();
    d.reference_statistic =
        acc / (settings_.sigma_a_mps2 * settings_.sigma_a_mps2 * static_cast<double>(count_));
    d.reference_valid = true;
    const double gamma_ref = reference_model_threshold(settings_.window_samples, reference_samples_,
                                                       settings_.threshold_k_sigma);
    const bool reference_agrees = d.reference_statistic < gamma_ref;
    d.refused_by_reference =
        d.stance && d.still && t.statistic < stance_threshold_ && !reference_agrees;
    d.stance = d.stance && reference_agrees;
  }
  // Only a rest as still as the rest window (T below the rest-window gamma) makes a reference: a
  // foot's stance, accepted by the adapted gamma, still rolls, and a reference taken from it
  // refused the rest of that stance at the noise-level gamma_ref.
  if (d.stance && t.statistic < stance_threshold_) update_reference(s, mean_f);
  return d;
}

void ZeroVelocityGlrt::forget_reference() {
  reference_valid_ = false;
  reference_samples_ = 0;
  rotation_since_reference_rad_ = 0.0;
  // The reference is carried from sample to sample with the gyro; across the gap it is not.
  have_last_ = false;
}

void ZeroVelocityGlrt::renew_reference() {
  reference_valid_ = false;
  reference_samples_ = 0;
  rotation_since_reference_rad_ = 0.0;
}

void ZeroVelocityGlrt::reset() {
  next_ = 0;
  count_ = 0;
  have_last_ = false;
  // Whatever happened during a gap, the body may have turned: the reference is gone.
  reference_valid_ = false;
  reference_samples_ = 0;
  rotation_since_reference_rad_ = 0.0;
}

std::vector<ZeroVelocityDecision> detect_zero_velocity(std::span<const ImuSample> samples,
                                                       const ZeroVelocityGlrt& detector) {
  ZeroVelocityGlrt glrt = detector;
  std::vector<ZeroVelocityDecision> stream;
  stream.reserve(samples.size());
  for (const ImuSample& s : samples) stream.push_back(glrt.update(s));
  std::vector<ZeroVelocityDecision> out(samples.size());
  if (samples.empty()) return out;
  const std::size_t n = samples.size();
  const std::size_t w = detector.settings().window_samples;
  const std::size_t half = w / 2;
  for (std::size_t k = 0; k < n; ++k) {
    // The centred window [k - half, k - half + W - 1] ends at that sample; shifted inwards at
    // both ends of the span.
    const std::size_t end = std::min(n - 1, std::max(w - 1, k + (w - 1 - half)));
    out[k] = stream[end];
    out[k].t_s = samples[k].t_s;
  }
  return out;
}

std::vector<ZeroVelocityDecision> detect_zero_velocity(std::span<const ImuSample> samples,
                                                       const ZeroVelocityGlrtSettings& settings) {
  return detect_zero_velocity(samples, ZeroVelocityGlrt(settings));
}

}  // namespace hikz
