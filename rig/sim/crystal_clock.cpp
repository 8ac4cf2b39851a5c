#include "rig/sim/crystal_clock.h"

#include <algorithm>
#include <cmath>
#include <iterator>

namespace rig::sim {

namespace {
constexpr double kSegmentS = 0.01;
}

CrystalClock::CrystalClock(double ppm, double jitter_ppm, std::uint64_t seed)
    : ppm_(ppm), jitter_ppm_(jitter_ppm), state_(seed * 0x9E3779B97F4A7C15ull + 1) {
  if (jitter_ppm_ > 0.0) segments_.push_back({0.0, 0.0, ppm_});
}

void CrystalClock::extend_to(double t_s) {
  while (segments_.back().t0 + kSegmentS <= t_s) {
    const Segment& b = segments_.back();
    // a normal step of the random walk from two uniforms (Box-Muller), splitmix64 underneath
    auto uniform = [this] {
      std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
      z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
      z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
      return (static_cast<double>((z ^ (z >> 31)) >> 11) + 0.5) / 9007199254740992.0;
    };
    const double n =
        std::sqrt(-2.0 * std::log(uniform())) * std::cos(2.0 * 3.141592653589793 * uniform());
    segments_.push_back({b.t0 + kSegmentS, b.d0 + (1.0 + b.ppm * 1e-6) * kSegmentS,
                         b.ppm + jitter_ppm_ * std::sqrt(kSegmentS) * n});
  }
}

double CrystalClock::device_time_at(double t_s) {
  if (segments_.empty()) return t_s * (1.0 + ppm_ * 1e-6);
  extend_to(t_s);
  auto it = std::upper_bound(segments_.begin(), segments_.end(), t_s,
                             [](double t, const Segment& s) { return t < s.t0; });
  const Segment& s = *std::prev(it == segments_.begin() ? std::next(it) : it);
  return s.d0 + (1.0 + s.ppm * 1e-6) * (t_s - s.t0);
}

double CrystalClock::physical_time_at(double d_s) const {
  if (segments_.empty()) return d_s / (1.0 + ppm_ * 1e-6);
  auto it = std::upper_bound(segments_.begin(), segments_.end(), d_s,
                             [](double v, const Segment& s) { return v < s.d0; });
  const Segment& s = *std::prev(it == segments_.begin() ? std::next(it) : it);
  return s.t0 + (d_s - s.d0) / (1.0 + s.ppm * 1e-6);
}

}  // namespace rig::sim
