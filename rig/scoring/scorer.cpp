#include "rig/scoring/scorer.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "hikz/pipelines.h"
#include "hikz/rotation.h"
#include "hikz/shm_analysis.h"
#include "hikz/spectrum.h"

namespace rig::scoring {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::size_t index_at(const Recording& r, double t) {
  const auto it = std::lower_bound(r.imu.begin(), r.imu.end(), t,
                                   [](const hikz::ImuSample& s, double x) { return s.t_s < x; });
  return std::min<std::size_t>(static_cast<std::size_t>(it - r.imu.begin()), r.imu.size() - 1);
}

double yaw_of(const hikz::Quat& q) { return hikz::euler_from_quat(q).z(); }

/// Median over full cycles (period 1/f) of max - min of x.
double median_peak_to_peak(const std::vector<double>& x, double fs, double f) {
  const auto n = static_cast<std::size_t>(std::round(fs / f));
  return n < 2 ? kNaN : median_cycle_peak_to_peak(x, n);
}

/// The steady part of a sine step (ramps excluded).
std::pair<std::size_t, std::size_t> steady_window(const Recording& r, const StepRecord& s,
                                                  double ramp_s) {
  return {index_at(r, s.start_s + ramp_s), index_at(r, s.end_s - ramp_s)};
}
}  // namespace

double median_cycle_peak_to_peak(std::span<const double> x, std::size_t n) {
  if (n == 0 || x.size() < n) return std::numeric_limits<double>::quiet_NaN();
  std::vector<double> p2p;
  for (std::size_t b = 0; b + n <= x.size(); b += n) {
    const auto [lo, hi] = std::minmax_element(x.begin() + static_cast<std::ptrdiff_t>(b),
                                              x.begin() + static_cast<std::ptrdiff_t>(b + n));
    p2p.push_back(*hi - *lo);
  }
  std::nth_element(p2p.begin(), p2p.begin() + static_cast<std::ptrdiff_t>(p2p.size() / 2),
                   p2p.end());
  return p2p[p2p.size() / 2];
}

const char* to_string(Verdict v) {
  switch (v) {
    case Verdict::kPass:
      return "PASS";
    case Verdict::kFail:
      return "FAIL";
    case Verdict::kNotJudged:
      return "NOT_JUDGED";
    case Verdict::kMissing:
      return "MISSING";
  }
  return "?";
}

const JudgedMetric* AlgorithmScore::find(const std::string& name) const {
  for (const auto& m : metrics)
    if (m.metric.name == name) return &m;
  return nullptr;
}

std::vector<Metric> score_track(const RunRecording& run, const std::vector<hikz::Estimate>& raw) {
  return score_track(run, std::vector<hikz::Estimate>(raw));
}

std::vector<Metric> score_track(const RunRecording& run, std::vector<hikz::Estimate>&& aligned) {
  const Recording& r = run.data;
  align_initial_heading_in_place(aligned, r.truth);
  const std::vector<hikz::Estimate>& track = aligned;
  std::vector<Metric> out = trajectory_metrics(track, r.truth);

  int turn = 0, rest = 0, sine = 0;
  double worst_turn = 0.0, worst_drift = 0.0;
  for (const auto& s : run.steps) {
    const std::size_t i0 = index_at(r, s.start_s), i1 = index_at(r, s.end_s);
    if (s.kind == "turn" || s.kind == "move_turn") {
      ++turn;
      const double e = hikz::wrap_pi(track[i1].rpy.z() - yaw_of(r.truth[i1].q_nb));
      out.push_back({"yaw_error_turn_" + std::to_string(turn), e, "rad"});
      worst_turn = std::max(worst_turn, std::abs(e));
    } else if (s.kind == "rest") {
      ++rest;
      const double d =
          ((track[i1].p_n - track[i0].p_n) - (r.truth[i1].p_n - r.truth[i0].p_n)).norm();
      out.push_back({"rest_drift_" + std::to_string(rest), d, "m"});
      worst_drift = std::max(worst_drift, d);
    } else if (s.kind == "sine") {
      ++sine;
      const double f = s.commanded.at("frequency_hz");
      const auto [a, b] = steady_window(r, s, 2.0 / f);
      std::vector<double> x_est, x_true;
      for (std::size_t i = a; i < b; ++i) {
        x_est.push_back(track[i].p_n.x());
        x_true.push_back(r.truth[i].p_n.x());
      }
      const double fs = 1.0 / (r.imu[1].t_s - r.imu[0].t_s);
      hikz::DominantFrequencySettings ds;
      ds.min_hz = 0.5;
      const auto df =
          x_est.size() > 8 ? hikz::dominant_frequency(x_est, fs, ds) : hikz::DominantFrequency{};
      const std::string k = std::to_string(sine);
      out.push_back({"dominant_frequency_error_" + k, df.found ? df.frequency_hz - f : kNaN, "Hz"});
      out.push_back({"peak_to_peak_error_" + k,
                     median_peak_to_peak(x_est, fs, f) - median_peak_to_peak(x_true, fs, f), "m"});
    }
  }
  if (turn > 0) out.push_back({"max_abs_yaw_error_turns", worst_turn, "rad"});
  if (rest > 0) out.push_back({"max_rest_drift", worst_drift, "m"});

  // Zero-velocity detection against commanded rest: a sample is at rest when the truth neither
  // moves nor turns.
  double tp = 0, fp = 0, fn = 0;
  for (std::size_t i = 0; i < track.size(); ++i) {
    const bool truth_rest = r.truth[i].v_n.norm() == 0.0 && r.truth[i].omega_nb_b.norm() == 0.0;
    const bool said_rest = (track[i].flags & hikz::kFlagStance) != 0;
    tp += truth_rest && said_rest;
    fp += !truth_rest && said_rest;
    fn += truth_rest && !said_rest;
  }
  out.push_back({"zero_velocity_precision", tp + fp > 0 ? tp / (tp + fp) : kNaN, "1"});
  out.push_back({"zero_velocity_recall", tp + fn > 0 ? tp / (tp + fn) : kNaN, "1"});
  return out;
}

std::vector<Metric> score_shm(const RunRecording& run) {
  const Recording& r = run.data;
  std::vector<Metric> out;
  int sine = 0;
  for (std::size_t k = 0; k < run.steps.size(); ++k) {
    const auto& s = run.steps[k];
    if (s.kind != "sine") continue;
    ++sine;
    // The analysis sees the oscillation and the rest after it (thesis: 5 s shake, 5 s rest).
    double end = s.end_s;
    if (k + 1 < run.steps.size() && run.steps[k + 1].kind == "rest") end = run.steps[k + 1].end_s;
    const std::size_t i0 = index_at(r, s.start_s), i1 = index_at(r, end);
    std::vector<double> ax;
    for (std::size_t i = i0; i < i1; ++i) ax.push_back(r.imu[i].specific_force_b.x());
    const double fs = 1.0 / (r.imu[1].t_s - r.imu[0].t_s);
    const std::string n = std::to_string(sine);
    const double f = s.commanded.at("frequency_hz");
    const double stroke =
        s.executed.count("stroke_m") ? s.executed.at("stroke_m") : s.commanded.at("stroke_m");
    try {
      const hikz::ShmResult res = hikz::analyze_shm(ax, fs, {});
      const bool ok = res.status == hikz::ShmStatus::kOk;
      out.push_back(
          {"dominant_frequency_error_" + n, ok ? res.dominant_frequency_hz - f : kNaN, "Hz"});
      out.push_back({"peak_to_peak_error_" + n, ok ? res.peak_to_peak_m - stroke : kNaN, "m"});
      out.push_back({"dominant_frequency_" + n, ok ? res.dominant_frequency_hz : kNaN, "Hz"});
      out.push_back({"peak_to_peak_" + n, ok ? res.peak_to_peak_m : kNaN, "m"});
      // The truth beside it (the structure's executed stroke), for comparison with the
      // thesis's camera measurement.
      out.push_back({"truth_peak_to_peak_" + n, stroke, "m"});
    } catch (const hikz::ShmError&) {
      out.push_back({"dominant_frequency_error_" + n, kNaN, "Hz"});
      out.push_back({"peak_to_peak_error_" + n, kNaN, "m"});
    }
  }
  return out;
}

AlgorithmScore judge(const std::string& algorithm, const std::vector<Metric>& metrics,
                     const std::vector<scenario::MetricLimit>& limits) {
  AlgorithmScore score;
  score.algorithm = algorithm;
  for (const auto& m : metrics) {
    JudgedMetric j;
    j.metric = m;
    for (const auto& l : limits) {
      if (l.metric != m.name || (l.algorithm != "*" && l.algorithm != algorithm)) continue;
      j.min = l.min;
      j.max = l.max;
      const bool ok =
          std::isfinite(m.value) && (!l.min || m.value >= *l.min) && (!l.max || m.value <= *l.max);
      j.verdict = ok ? Verdict::kPass : Verdict::kFail;
    }
    score.metrics.push_back(j);
  }
  return score;
}

}  // namespace rig::scoring
