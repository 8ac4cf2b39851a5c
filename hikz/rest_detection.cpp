#include "hikz/rest_detection.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace hikz {

namespace {

/// Standard deviation of x[j..i] (inclusive) from prefix sums of (x - offset) and its square.
double window_std(const std::vector<double>& s1, const std::vector<double>& s2, std::size_t j,
                  std::size_t i) {
  const double n = static_cast<double>(i - j + 1);
  const double sum = s1[i + 1] - s1[j];
  const double sum2 = s2[i + 1] - s2[j];
  const double var = std::max(0.0, (sum2 - sum * sum / n) / n);
  return std::sqrt(var);
}

struct Prefix {
  std::vector<double> s1, s2;
  explicit Prefix(const std::vector<double>& x) : s1(x.size() + 1, 0.0), s2(x.size() + 1, 0.0) {
    const double offset = x.empty() ? 0.0 : x.front();  // conditioning: sums of small numbers
    for (std::size_t k = 0; k < x.size(); ++k) {
      const double d = x[k] - offset;
      s1[k + 1] = s1[k] + d;
      s2[k + 1] = s2[k] + d * d;
    }
  }
};

}  // namespace

std::optional<DetectedRest> detect_rest_window(std::span<const ImuSample> imu,
                                               const RestDetectorSettings& st) {
  const std::size_t n = imu.size();
  if (n < st.min_window_samples || st.min_window_samples < 2) return std::nullopt;
  std::vector<double> fa(n), wg(n);
  for (std::size_t k = 0; k < n; ++k) {
    fa[k] = imu[k].specific_force_b.norm();
    wg[k] = imu[k].omega_b.norm();
  }
  const Prefix pa(fa), pg(wg);

  // Every window ending at sample i: [j(i), i] with t_i - t_j <= window_s.
  struct Window {
    std::size_t j, i;
    double sa, sg;
  };
  std::vector<Window> windows;
  windows.reserve(n);
  std::size_t j = 0;
  for (std::size_t i = 0; i < n; ++i) {
    while (imu[i].t_s - imu[j].t_s > st.window_s) ++j;
    if (i - j + 1 < st.min_window_samples) continue;
    // Only windows that are (nearly) full: a window cut short at the start of the record is
    // statistically weaker than the others.
    if (imu[i].t_s - imu[j].t_s < 0.5 * st.window_s) continue;
    windows.push_back({j, i, window_std(pa.s1, pa.s2, j, i), window_std(pg.s1, pg.s2, j, i)});
  }
  if (windows.empty()) return std::nullopt;
  double floor_a = std::numeric_limits<double>::infinity(), floor_g = floor_a;
  for (const Window& w : windows) {
    floor_a = std::min(floor_a, w.sa);
    floor_g = std::min(floor_g, w.sg);
  }
  const double thr_a =
      std::min(std::max(st.quiet_factor * floor_a, st.accel_std_floor_mps2), st.accel_std_max_mps2);
  const double thr_g =
      std::min(std::max(st.quiet_factor * floor_g, st.gyro_std_floor_radps), st.gyro_std_max_radps);

  // Samples covered by at least one quiet window (difference array over the covered ranges).
  std::vector<int> cover(n + 1, 0);
  for (const Window& w : windows) {
    if (w.sa <= thr_a && w.sg <= thr_g) {
      ++cover[w.j];
      --cover[w.i + 1];
    }
  }
  std::vector<std::pair<std::size_t, std::size_t>> runs;  // inclusive sample indices
  int depth = 0;
  std::size_t start = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const bool was = depth > 0;
    depth += cover[k];
    const bool is = depth > 0;
    if (is && !was) start = k;
    if (!is && was) runs.emplace_back(start, k - 1);
  }
  if (depth > 0) runs.emplace_back(start, n - 1);
  if (runs.empty()) return std::nullopt;

  auto length = [&](const std::pair<std::size_t, std::size_t>& r) {
    return imu[r.second].t_s - imu[r.first].t_s;
  };
  const auto* chosen = &runs.front();
  bool found = false;
  for (const auto& r : runs) {
    if (length(r) >= st.preferred_min_duration_s) {
      chosen = &r;
      found = true;
      break;
    }
  }
  if (!found) {
    for (const auto& r : runs)
      if (length(r) > length(*chosen)) chosen = &r;
  }
  DetectedRest out;
  out.interval = {imu[chosen->first].t_s, imu[chosen->second].t_s};
  out.accel_std_threshold_mps2 = thr_a;
  out.gyro_std_threshold_radps = thr_g;
  out.samples = chosen->second - chosen->first + 1;
  return out;
}

}  // namespace hikz
