#include "hikz/allan_variance.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace hikz {
namespace {
/// IEEE 952 annex C: the flat floor of bias instability is B sqrt(2 ln 2 / pi).
const double kBiasInstabilityFloor = std::sqrt(2.0 * std::log(2.0) / 3.14159265358979323846);
}  // namespace

std::vector<std::size_t> octave_cluster_sizes(std::size_t n) {
  std::vector<std::size_t> m;
  for (std::size_t k = 1; 2 * k <= n; k *= 2) m.push_back(k);
  return m;
}

std::vector<AllanPoint> allan_deviation(std::span<const double> y, double rate_hz,
                                        std::span<const std::size_t> cluster_sizes) {
  if (!(rate_hz > 0.0)) throw std::invalid_argument("allan_deviation: the rate must be positive");
  const double tau0 = 1.0 / rate_hz;
  const std::size_t n = y.size();
  // theta_k = tau0 sum_{i<k} y_i, k = 0..n. Long sums lose digits when the series has a large
  // mean (gravity on an accelerometer axis), so the mean is removed first: a constant does not
  // change any second difference.
  double mean = 0.0;
  for (double v : y) mean += v;
  mean = n ? mean / static_cast<double>(n) : 0.0;
  std::vector<double> theta(n + 1, 0.0);
  for (std::size_t i = 0; i < n; ++i) theta[i + 1] = theta[i] + (y[i] - mean) * tau0;

  std::vector<AllanPoint> out;
  for (std::size_t m : cluster_sizes) {
    if (m == 0 || 2 * m >= n + 1) continue;
    const std::size_t terms = n + 1 - 2 * m;  // second differences over theta_0..theta_n
    double sum = 0.0;
    for (std::size_t k = 0; k < terms; ++k) {
      const double d = theta[k + 2 * m] - 2.0 * theta[k + m] + theta[k];
      sum += d * d;
    }
    const double tau = static_cast<double>(m) * tau0;
    out.push_back(
        {tau, std::sqrt(sum / (2.0 * tau * tau * static_cast<double>(terms))), terms, n / m});
  }
  return out;
}

std::vector<AllanPoint> allan_deviation(std::span<const double> samples, double rate_hz) {
  const auto m = octave_cluster_sizes(samples.size());
  return allan_deviation(samples, rate_hz, m);
}

std::optional<double> fit_fixed_slope(std::span<const AllanPoint> p, double slope, double tau_ref_s,
                                      const AllanFitSettings& s) {
  const auto log_slope = [&](std::size_t a, std::size_t b) {
    return std::log(p[b].deviation / p[a].deviation) / std::log(p[b].tau_s / p[a].tau_s);
  };
  // Each point is weighted by 1 / tau, the number of independent clusters it averages (its
  // equivalent degrees of freedom grow as n / m for every power-law noise at m << n).
  double sum_log = 0.0, sum_w = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p[i].clusters < s.min_clusters || p[i].tau_s < s.min_tau_s || !(p[i].deviation > 0.0))
      continue;
    // The local slope: to both neighbours when there are two, else to the one there is.
    bool on_line = true;
    int neighbours = 0;
    if (i > 0 && p[i - 1].deviation > 0.0 && p[i - 1].tau_s >= s.min_tau_s) {
      on_line = on_line && std::abs(log_slope(i - 1, i) - slope) <= s.slope_tolerance;
      ++neighbours;
    }
    if (i + 1 < p.size() && p[i + 1].deviation > 0.0 && p[i + 1].clusters >= s.min_clusters) {
      on_line = on_line && std::abs(log_slope(i, i + 1) - slope) <= s.slope_tolerance;
      ++neighbours;
    }
    if (!on_line || neighbours == 0) continue;
    const double w = 1.0 / p[i].tau_s;
    sum_log += w * (std::log(p[i].deviation) + slope * std::log(tau_ref_s / p[i].tau_s));
    sum_w += w;
  }
  if (sum_w == 0.0) return std::nullopt;
  return std::exp(sum_log / sum_w);
}

AllanNoiseFit fit_allan_noise(std::span<const AllanPoint> p, const AllanFitSettings& s) {
  AllanNoiseFit fit;
  fit.white_ieee = fit_fixed_slope(p, -0.5, 1.0, s);
  if (fit.white_ieee) fit.white_density = std::sqrt(2.0) * *fit.white_ieee;
  fit.rate_random_walk_ieee = fit_fixed_slope(p, 0.5, 3.0, s);
  if (fit.rate_random_walk_ieee)
    fit.rate_random_walk_density = std::sqrt(2.0) * *fit.rate_random_walk_ieee;
  // Bias instability: the minimum of the curve, when it is an interior minimum (a curve that
  // still falls at its longest tau has not reached its floor).
  const AllanPoint* best = nullptr;
  std::size_t best_i = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p[i].clusters < s.min_clusters || p[i].tau_s < s.min_tau_s) continue;
    if (!best || p[i].deviation < best->deviation) {
      best = &p[i];
      best_i = i;
    }
  }
  const bool interior = best && best_i > 0 && p[best_i - 1].tau_s >= s.min_tau_s &&
                        best_i + 1 < p.size() && p[best_i + 1].clusters >= s.min_clusters;
  if (interior) {
    fit.bias_instability = best->deviation / kBiasInstabilityFloor;
    fit.bias_instability_tau_s = best->tau_s;
  }
  return fit;
}

}  // namespace hikz
