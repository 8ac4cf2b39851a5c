#pragma once
// Synthetic shaking-table record (thesis ch. 4): the platform starts at one end of its stroke,
// runs whole cycles d(t) = S/2 (1 - cos(2 pi f t)) for ~oscillation_s, then rests. The
// acceleration along the shaking axis is the exact second derivative, sampled, plus an
// MPU-9250-like accelerometer error: white noise of the datasheet density (300 ug/sqrt(Hz)),
// a constant bias and optionally the static gravity component.
#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>
#include <vector>

namespace test_support {

struct ShakingTableRecord {
  double sample_rate_hz = 500.0;
  std::vector<double> t_s;
  std::vector<double> displacement_m;
  std::vector<double> acceleration_mps2;  ///< what the accelerometer reads along the shaking axis
  std::size_t cycles = 0;
};

struct ShakingTableOptions {
  double frequency_hz = 6.25;
  double stroke_m = 0.0116;  ///< peak-to-peak displacement
  double oscillation_s = 5.0;
  double rest_s = 5.0;
  double sample_rate_hz = 500.0;
  double noise_density_g_per_rthz = 300e-6;  ///< MPU-9250 datasheet
  double bias_mps2 = 0.2;    ///< ~20 mg, inside the MPU-9250's +-60 mg zero-g offset
  double static_mps2 = 0.0;  ///< gravity component along the axis (0 if horizontal)
  std::uint64_t seed = 1;
};

inline ShakingTableRecord make_shaking_table_record(const ShakingTableOptions& o) {
  constexpr double kG = 9.80665;
  ShakingTableRecord r;
  r.sample_rate_hz = o.sample_rate_hz;
  r.cycles = static_cast<std::size_t>(std::lround(o.oscillation_s * o.frequency_hz));
  const double t_stop = static_cast<double>(r.cycles) / o.frequency_hz;
  const auto n =
      static_cast<std::size_t>(std::lround((o.oscillation_s + o.rest_s) * o.sample_rate_hz));
  const double w = 2.0 * std::numbers::pi * o.frequency_hz;
  // White noise of one-sided density D sampled at fs has variance D^2 fs / 2.
  const double sigma = o.noise_density_g_per_rthz * kG * std::sqrt(o.sample_rate_hz / 2.0);
  std::mt19937_64 rng(o.seed);
  std::normal_distribution<double> noise(0.0, sigma);
  for (std::size_t i = 0; i < n; ++i) {
    const double t = static_cast<double>(i) / o.sample_rate_hz;
    const bool moving = t < t_stop;
    r.t_s.push_back(t);
    r.displacement_m.push_back(moving ? 0.5 * o.stroke_m * (1.0 - std::cos(w * t)) : 0.0);
    const double a = moving ? 0.5 * o.stroke_m * w * w * std::cos(w * t) : 0.0;
    r.acceleration_mps2.push_back(a + o.static_mps2 + o.bias_mps2 +
                                  (sigma > 0.0 ? noise(rng) : 0.0));
  }
  return r;
}

}  // namespace test_support
