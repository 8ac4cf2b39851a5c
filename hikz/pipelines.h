#pragma once
// Pipelines selectable by name, and the offline runner that feeds a whole recording.
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "hikz/estimator.h"

namespace hikz {

/// Names of every pipeline, in the order reports list them.
const std::vector<std::string>& pipeline_names();
/// A pipeline with its default settings. Throws EstimatorError naming the known pipelines when
/// the name is unknown.
std::unique_ptr<Estimator> make_estimator(std::string_view name);

/// A time interval [begin, end] in the recording's time base, s.
struct TimeInterval {
  double begin_s = 0.0;
  double end_s = 0.0;
};

/// Runs an estimator over a whole recording: initialises it from the samples inside `rest`,
/// feeds IMU and magnetometer samples merged by time (a magnetometer sample is delivered before
/// the first IMU sample that is not earlier than it), then calls finish() for the offline pass.
/// Returns one estimate per IMU sample.
std::vector<Estimate> run_offline(Estimator& estimator, const NavigationContext& ctx,
                                  std::span<const ImuSample> imu, std::span<const MagSample> mag,
                                  TimeInterval rest);

}  // namespace hikz
