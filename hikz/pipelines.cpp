#include "hikz/pipelines.h"

#include <algorithm>

#include "hikz/eskf.h"
#include "hikz/thesis_pipeline.h"

namespace hikz {

const std::vector<std::string>& pipeline_names() {
  static const std::vector<std::string> names = {"strapdown", "ikz", "ikz_cf", "hikz", "eskf"};
  return names;
}

std::unique_ptr<Estimator> make_estimator(std::string_view name) {
  if (name == "strapdown")
    return std::make_unique<ThesisPipeline>(ThesisPipelineSettings::strapdown());
  if (name == "ikz") return std::make_unique<ThesisPipeline>(ThesisPipelineSettings::ikz());
  if (name == "ikz_cf") return std::make_unique<ThesisPipeline>(ThesisPipelineSettings::ikz_cf());
  if (name == "hikz") return std::make_unique<ThesisPipeline>(ThesisPipelineSettings::hikz());
  if (name == "eskf") return std::make_unique<EskfEstimator>(EskfSettings{});
  std::string known;
  for (const auto& n : pipeline_names()) known += (known.empty() ? "" : ", ") + n;
  throw EstimatorError("unknown pipeline '" + std::string(name) + "' (known: " + known + ")");
}

std::vector<Estimate> run_offline(Estimator& est, const NavigationContext& ctx,
                                  std::span<const ImuSample> imu, std::span<const MagSample> mag,
                                  TimeInterval rest) {
  auto in_rest = [&](double t) { return t >= rest.begin_s && t <= rest.end_s; };
  const auto ib =
      std::find_if(imu.begin(), imu.end(), [&](const ImuSample& s) { return in_rest(s.t_s); });
  const auto ie = std::find_if(ib, imu.end(), [&](const ImuSample& s) { return !in_rest(s.t_s); });
  const auto mb =
      std::find_if(mag.begin(), mag.end(), [&](const MagSample& s) { return in_rest(s.t_s); });
  const auto me = std::find_if(mb, mag.end(), [&](const MagSample& s) { return !in_rest(s.t_s); });
  RestWindow window{std::span<const ImuSample>(ib, ie), std::span<const MagSample>(mb, me)};
  est.initialise(ctx, window);

  std::vector<Estimate> track;
  track.reserve(imu.size());
  std::size_t k = 0;
  for (const auto& s : imu) {
    while (k < mag.size() && !(mag[k].t_s > s.t_s)) est.add_mag(mag[k++]);
    track.push_back(est.add_imu(s));
  }
  est.finish(track);
  return track;
}

}  // namespace hikz
