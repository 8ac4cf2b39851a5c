#pragma once
// Overlapping Allan deviation of a uniformly sampled rate (gyro) or specific-force (accel)
// series, and the noise coefficients read from it as in IEEE Std 952-1997, annex C.
//
// Convention (the project's one, hikz/imu_noise.h): a datasheet density N is ONE-SIDED. IEEE 952
// writes its coefficients against the TWO-SIDED PSD of the driving white noise:
//   white rate/specific-force noise, slope -1/2:  sigma(tau) = N_ieee / sqrt(tau),
//                                                 N_ieee = sigma(1 s) = N / sqrt(2)
//   rate random walk, slope +1/2:                 sigma(tau) = K_ieee sqrt(tau / 3),
//                                                 K_ieee = sigma(3 s) = K / sqrt(2)
//   bias instability, flat floor:                 sigma_min = B sqrt(2 ln 2 / pi) = 0.664 B
// so the one-sided densities are sqrt(2) times the values read at tau = 1 s and 3 s. Angle
// random walk in deg/sqrt(h) is N_ieee in deg/s/sqrt(Hz) times 60.
#include <optional>
#include <span>
#include <vector>

namespace hikz {

struct AllanPoint {
  double tau_s = 0.0;
  double deviation = 0.0;    ///< Allan deviation, unit of the samples
  std::size_t terms = 0;     ///< number of second differences averaged (n + 1 - 2m)
  std::size_t clusters = 0;  ///< independent (non-overlapping) clusters, n / m: the precision
};

/// Cluster sizes m = 1, 2, 4, ... with 2m <= n for n samples (at least one second difference).
std::vector<std::size_t> octave_cluster_sizes(std::size_t n);

/// Overlapping Allan deviation (IEEE 952 annex C, every overlapping cluster), for n samples:
///   sigma^2(m tau0) = 1 / (2 (m tau0)^2 (n + 1 - 2m)) sum_{k=0}^{n-2m} (theta_{k+2m} - 2
///   theta_{k+m} + theta_k)^2
/// with theta the integral of the samples (theta_k = tau0 sum_{i<k} y_i). O(n) per tau.
/// Cluster sizes m outside [1, n / 2] are skipped. Throws std::invalid_argument for a
/// non-positive rate.
std::vector<AllanPoint> allan_deviation(std::span<const double> samples, double rate_hz,
                                        std::span<const std::size_t> cluster_sizes);
/// The same at octave-spaced taus.
std::vector<AllanPoint> allan_deviation(std::span<const double> samples, double rate_hz);

/// Settings of the slope fits: a point belongs to a slope's region when the local log-log slope
/// to its neighbours is within `slope_tolerance` of the slope. Points averaging fewer than
/// `min_clusters` independent clusters are too uncertain to use (their deviation scatters by
/// roughly 1 / sqrt(2 clusters) or more).
struct AllanFitSettings {
  double slope_tolerance = 0.15;
  std::size_t min_clusters = 10;
  /// Shorter taus are left out: below a few time constants of the sensor's low-pass filter the
  /// curve falls under the white-noise line (an MPU-9250 at DLPF_CFG 1: tau < ~0.05 s).
  double min_tau_s = 0.0;
};

/// Coefficients of IEEE 952 in its own (two-sided) form and the one-sided densities of the
/// project's convention. A field is nullopt when the curve shows no region of that slope.
struct AllanNoiseFit {
  std::optional<double> white_ieee;        ///< N_ieee = sigma(1 s) of the -1/2 line, unit*sqrt(s)
  std::optional<double> white_density;     ///< one-sided density = sqrt(2) N_ieee, unit/sqrt(Hz)
  std::optional<double> bias_instability;  ///< B = sigma_min / 0.664, unit
  std::optional<double> bias_instability_tau_s;  ///< where the minimum is
  std::optional<double> rate_random_walk_ieee;   ///< K_ieee = sigma(3 s) of the +1/2 line
  std::optional<double>
      rate_random_walk_density;  ///< one-sided K = sqrt(2) K_ieee, unit/s/sqrt(Hz)
};

/// Value at tau_ref of the line of log-log slope `slope` through the points of that slope
/// (mean of log sigma_i + slope log(tau_ref / tau_i), weighted by 1 / tau_i: the longest taus
/// average the fewest clusters); nullopt when no point has that slope. A point counts when the
/// slopes to both its neighbours (or its one neighbour at an end) are on the line.
std::optional<double> fit_fixed_slope(std::span<const AllanPoint> points, double slope,
                                      double tau_ref_s, const AllanFitSettings& settings = {});

AllanNoiseFit fit_allan_noise(std::span<const AllanPoint> points,
                              const AllanFitSettings& settings = {});

}  // namespace hikz
