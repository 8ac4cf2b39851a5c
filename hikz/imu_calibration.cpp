#include "hikz/imu_calibration.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

namespace hikz {

StaticStatistics static_statistics(std::span<const ImuSample> samples) {
  if (samples.size() < 2)
    throw std::invalid_argument("static_statistics: needs at least 2 samples");
  StaticStatistics s;
  s.samples = samples.size();
  s.start_s = samples.front().t_s;
  s.end_s = samples.back().t_s;
  // Two passes: the mean first, then the spread about it (a single pass of sums of squares loses
  // every digit of a 0.003 m/s^2 spread on top of 9.8 m/s^2).
  for (const ImuSample& x : samples) {
    s.mean_specific_force_b += x.specific_force_b;
    s.mean_omega_b += x.omega_b;
  }
  const auto n = static_cast<double>(samples.size());
  s.mean_specific_force_b /= n;
  s.mean_omega_b /= n;
  Vec3 var_f = Vec3::Zero(), var_w = Vec3::Zero();
  for (const ImuSample& x : samples) {
    var_f += (x.specific_force_b - s.mean_specific_force_b).cwiseAbs2();
    var_w += (x.omega_b - s.mean_omega_b).cwiseAbs2();
  }
  s.std_specific_force_b = (var_f / (n - 1.0)).cwiseSqrt();
  s.std_omega_b = (var_w / (n - 1.0)).cwiseSqrt();
  return s;
}

StaticBiasEstimate estimate_static_bias(std::span<const ImuSample> samples, const Vec3& up_b,
                                        double gravity_mps2, const Vec3& earth_rate_b) {
  if (std::abs(up_b.norm() - 1.0) > 1e-9)
    throw std::invalid_argument("estimate_static_bias: up_b must be a unit vector");
  if (!(gravity_mps2 > 0.0))
    throw std::invalid_argument("estimate_static_bias: gravity must be positive");
  StaticBiasEstimate e;
  e.statistics = static_statistics(samples);
  e.gyro_bias_radps = e.statistics.mean_omega_b - earth_rate_b;
  e.accel_bias_mps2 = e.statistics.mean_specific_force_b - gravity_mps2 * up_b;
  const double root_n = std::sqrt(static_cast<double>(e.statistics.samples));
  e.gyro_bias_white_error_radps = e.statistics.std_omega_b / root_n;
  e.accel_bias_white_error_mps2 = e.statistics.std_specific_force_b / root_n;
  return e;
}

// ---------------------------------------------------------------------------------------------

namespace {
struct Block {
  std::size_t begin = 0, end = 0;  // samples [begin, end)
  Vec3 mean_f = Vec3::Zero(), mean_w = Vec3::Zero();
  double spread_f = 0.0, spread_w = 0.0;  // norm of the per-axis standard deviations
  bool still = false;
};

double percentile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  const auto i = static_cast<std::size_t>(q * static_cast<double>(v.size() - 1));
  return v[i];
}

/// The rate a rest's mean may differ from the others' by: every rest reads the same gyro bias
/// plus at most the Earth rate (7.3e-5 rad/s); a turn at constant rate reads its rate.
constexpr double kMaxRestRateOffsetRadps = 0.01;
}  // namespace

std::vector<StaticStatistics> find_rests(std::span<const ImuSample> x,
                                         const RestDetectionSettings& s) {
  for (std::size_t i = 1; i < x.size(); ++i)
    if (!(x[i].t_s > x[i - 1].t_s))
      throw std::invalid_argument("find_rests: timestamps must increase (sample " +
                                  std::to_string(i) + ")");
  if (x.size() < 4) throw std::invalid_argument("find_rests: the log is too short");
  const double rate_hz = static_cast<double>(x.size() - 1) / (x.back().t_s - x.front().t_s);
  const auto per_block =
      std::max<std::size_t>(2, static_cast<std::size_t>(std::lround(s.block_s * rate_hz)));
  if (x.size() < 2 * per_block)
    throw std::invalid_argument("find_rests: the log is shorter than two blocks");

  std::vector<Block> blocks;
  for (std::size_t b = 0; b + per_block <= x.size(); b += per_block) {
    const StaticStatistics st = static_statistics(x.subspan(b, per_block));
    blocks.push_back({b, b + per_block, st.mean_specific_force_b, st.mean_omega_b,
                      st.std_specific_force_b.norm(), st.std_omega_b.norm(), false});
  }
  std::vector<double> sf, sw;
  for (const Block& b : blocks) {
    sf.push_back(b.spread_f);
    sw.push_back(b.spread_w);
  }
  // The quietest tenth of the blocks show the sensor's own noise (a calibration log rests most
  // of the time).
  const double floor_f = percentile(sf, 0.1), floor_w = percentile(sw, 0.1);
  std::vector<double> wx, wy, wz;
  for (Block& b : blocks) {
    b.still = b.spread_f <= s.spread_factor * floor_f && b.spread_w <= s.spread_factor * floor_w;
    if (b.still) {
      wx.push_back(b.mean_w.x());
      wy.push_back(b.mean_w.y());
      wz.push_back(b.mean_w.z());
    }
  }
  if (wx.empty()) return {};
  const Vec3 rest_rate(percentile(wx, 0.5), percentile(wy, 0.5), percentile(wz, 0.5));
  for (Block& b : blocks)
    if (b.still && (b.mean_w - rest_rate).cwiseAbs().maxCoeff() > kMaxRestRateOffsetRadps)
      b.still = false;

  std::vector<StaticStatistics> rests;
  const auto close_run = [&](std::size_t begin, std::size_t end) {
    // Trim the ends: the table settles and the DLPF catches up.
    const auto trim = static_cast<std::size_t>(std::lround(s.trim_s * rate_hz));
    if (end <= begin + 2 * trim + 2) return;
    const auto span = x.subspan(begin + trim, end - begin - 2 * trim);
    if (span.back().t_s - span.front().t_s < s.min_rest_s) return;
    rests.push_back(static_statistics(span));
  };
  std::size_t run_begin = 0;
  bool in_run = false;
  Vec3 last_f = Vec3::Zero();
  for (std::size_t i = 0; i < blocks.size(); ++i) {
    const Block& b = blocks[i];
    const bool continues = in_run && b.still && (b.mean_f - last_f).norm() <= s.max_step_mps2;
    if (in_run && !continues) {
      close_run(run_begin, blocks[i - 1].end);
      in_run = false;
    }
    if (b.still && !in_run) {
      in_run = true;
      run_begin = b.begin;
    }
    if (b.still) last_f = b.mean_f;
  }
  if (in_run) close_run(run_begin, blocks.back().end);
  return rests;
}

// ---------------------------------------------------------------------------------------------

std::string AxisDirection::name() const {
  if (axis < 0 || axis > 2) return "none";
  return std::string(sign > 0 ? "+" : "-") + "xyz"[axis];
}

AxisDirection classify_rest(const StaticStatistics& rest, const SixPositionSettings& settings) {
  const Vec3& f = rest.mean_specific_force_b;
  AxisDirection d{-1, +1};
  if (!(f.norm() > 0.0)) return d;
  Eigen::Index i = 0;
  f.cwiseAbs().maxCoeff(&i);
  const double cos_angle = std::abs(f(i)) / f.norm();
  if (cos_angle < std::cos(settings.max_axis_angle_rad)) return d;
  return {static_cast<int>(i), f(i) > 0.0 ? +1 : -1};
}

SixPositionResult six_position_calibration(std::span<const StaticStatistics> rests,
                                           double gravity_mps2,
                                           const SixPositionSettings& settings) {
  if (!(gravity_mps2 > 0.0))
    throw std::invalid_argument("six_position_calibration: gravity must be positive");
  SixPositionResult r;
  constexpr std::size_t kNone = static_cast<std::size_t>(-1);
  std::array<std::size_t, 6> chosen;  // +x, -x, +y, -y, +z, -z
  chosen.fill(kNone);
  for (std::size_t k = 0; k < rests.size(); ++k) {
    const AxisDirection d = classify_rest(rests[k], settings);
    r.directions.push_back(d);
    if (d.axis < 0) continue;
    const auto slot = static_cast<std::size_t>(2 * d.axis + (d.sign > 0 ? 0 : 1));
    if (chosen[slot] == kNone || rests[k].samples > rests[chosen[slot]].samples) chosen[slot] = k;
  }
  std::string missing;
  for (std::size_t slot = 0; slot < 6; ++slot)
    if (chosen[slot] == kNone)
      missing += (missing.empty() ? "" : ", ") +
                 AxisDirection{static_cast<int>(slot / 2), slot % 2 ? -1 : +1}.name();
  if (!missing.empty())
    throw std::invalid_argument("six-position test: no rest with " + missing + " up (found " +
                                std::to_string(rests.size()) + " rest(s))");
  Vec3 f_sum = Vec3::Zero(), w_sum = Vec3::Zero();
  for (std::size_t j = 0; j < 3; ++j) {
    const Vec3& up = rests[chosen[2 * j]].mean_specific_force_b;
    const Vec3& down = rests[chosen[2 * j + 1]].mean_specific_force_b;
    r.accel_gain.col(static_cast<Eigen::Index>(j)) = (up - down) / (2.0 * gravity_mps2);
    f_sum += up + down;
    w_sum += rests[chosen[2 * j]].mean_omega_b + rests[chosen[2 * j + 1]].mean_omega_b;
  }
  // sum_k M (g u_k) = 0 over the six directions, so the mean of the six readings is b for any
  // M: every rest averages into every axis' bias.
  r.accel_bias_mps2 = f_sum / 6.0;
  r.accel_scale = r.accel_gain.diagonal();
  r.gyro_bias_radps = w_sum / 6.0;
  r.rest_used.assign(chosen.begin(), chosen.end());
  return r;
}

}  // namespace hikz
