#pragma once
// Scores each algorithm's estimates against the executed ground truth of a run, and judges the
// metrics against the scenario's limits.
#include <map>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "rig/run/rig_backend.h"
#include "rig/scoring/metrics.h"

namespace rig::scoring {

/// kMissing: a limit named a metric that the algorithm does not produce (the run fails).
enum class Verdict { kPass, kFail, kNotJudged, kMissing };
const char* to_string(Verdict v);

struct JudgedMetric {
  Metric metric;
  std::optional<double> min, max;
  Verdict verdict = Verdict::kNotJudged;
};

struct AlgorithmScore {
  std::string algorithm;
  std::vector<JudgedMetric> metrics;
  const JudgedMetric* find(const std::string& name) const;
};

/// Every metric of one navigation pipeline's track (documented in docs/run-record.md):
/// trajectory metrics, the yaw error at the end of each turn, the drift during each rest,
/// zero-velocity detection precision/recall against commanded rest, and for sine steps the
/// dominant frequency and peak-to-peak of the estimated displacement along the shaking axis.
std::vector<Metric> score_track(const RunRecording& run, const std::vector<hikz::Estimate>& track);
/// The same, taking the track over (it is heading-aligned in place instead of in a copy).
std::vector<Metric> score_track(const RunRecording& run, std::vector<hikz::Estimate>&& track);

/// The structural monitoring chain (thesis 3.4) on the raw accelerometer, for each sine step.
std::vector<Metric> score_shm(const RunRecording& run);

/// The peak-to-peak the scorer reports for an oscillation: the median over whole cycles of
/// max - min of x, cycles of samples_per_cycle samples from the first; NaN with no whole cycle.
double median_cycle_peak_to_peak(std::span<const double> x, std::size_t samples_per_cycle);

/// Applies the scenario's limits (algorithm "*" matches every algorithm).
AlgorithmScore judge(const std::string& algorithm, const std::vector<Metric>& metrics,
                     const std::vector<scenario::MetricLimit>& limits);

}  // namespace rig::scoring
