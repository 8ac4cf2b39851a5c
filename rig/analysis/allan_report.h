#pragma once
// The Allan deviation of the six channels of a static log (hikz/allan_variance.h), written as a
// CSV table and a standalone log-log SVG plot with the fitted noise lines.
#include <array>
#include <span>
#include <string>
#include <vector>

#include "hikz/allan_variance.h"
#include "hikz/types.h"

namespace rig::analysis {

/// One channel: its curve and the coefficients read from it.
struct AllanChannel {
  std::string name;  ///< gyro_x ... accel_z
  std::string unit;  ///< rad/s or m/s^2
  std::vector<hikz::AllanPoint> points;
  hikz::AllanNoiseFit fit;
};

struct AllanAnalysis {
  double rate_hz = 0.0;
  std::size_t samples = 0;
  double duration_s = 0.0;
  std::array<AllanChannel, 6> channels;  ///< gyro x, y, z, accel x, y, z
};

/// Allan deviation of every axis, treating the samples as uniformly spaced at `rate_hz`.
/// Throws std::invalid_argument for fewer than 4 samples or a non-positive rate.
AllanAnalysis analyse_allan(std::span<const hikz::ImuSample> samples, double rate_hz,
                            const hikz::AllanFitSettings& settings = {});

/// `tau_s,clusters,gyro_x_radps,...,accel_z_mps2`, one line per tau.
std::string allan_csv(const AllanAnalysis& a);
/// A standalone SVG: two log-log panels (gyro, accel), one curve per axis, and dashed lines of
/// the fitted white noise (slope -1/2), rate random walk (+1/2) and bias-instability floor.
std::string allan_svg(const AllanAnalysis& a, const std::string& title);

}  // namespace rig::analysis
