#include "rig/runner/scenario_runner.h"

#include <chrono>
#include <cmath>
#include <ctime>
#include <numbers>
#include <optional>

#include <fmt/core.h>

#include "hikz/pipelines.h"
#include "rig/calibration/calibration_file.h"
#include "rig/run/run_writer.h"
#include "rig/scenario/scenario_loader.h"
#include "rig/scoring/scorer.h"
#include "rig/version.h"
#include "hikz/units.h"

namespace rig::runner {

namespace {
using Clock = std::chrono::steady_clock;
using hikz::kDegPerRad;
using run::estimated_run_bytes;
using run::format_estimates_csv;
using run::format_imu_csv;
using run::format_mag_csv;
using run::format_truth_csv;
using run::make_run_id;
using run::staging_dir_name;
using run::utc_now_iso8601;
using run::write_series_atomically;

nlohmann::json number_or_null(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

nlohmann::json score_json(const scoring::AlgorithmScore& score, std::string& outcome) {
  nlohmann::json metrics = nlohmann::json::object();
  bool any_fail = false;
  for (const auto& m : score.metrics) {
    nlohmann::json j = {{"value", number_or_null(m.metric.value)}, {"unit", m.metric.unit},
                        {"verdict", scoring::to_string(m.verdict)}};
    j["min"] = m.min ? nlohmann::json(*m.min) : nlohmann::json(nullptr);
    j["max"] = m.max ? nlohmann::json(*m.max) : nlohmann::json(nullptr);
    any_fail |= m.verdict == scoring::Verdict::kFail;
    metrics[m.metric.name] = j;
  }
  outcome = any_fail ? "FAIL" : "PASS";
  return metrics;
}
}  // namespace

RunResult run_scenario(const scenario::Scenario& sc, RigBackend& rig, int repetition, const RunOptions& opt) {
  const auto t_start = Clock::now();
  const std::uint64_t seed = sc.seed + static_cast<std::uint64_t>(repetition);
  RunResult result;
  nlohmann::json& rec = result.record;
  rec["schema"] = "hikz-rig/run-record";
  rec["schema_version"] = kRunRecordSchemaVersion;
  rec["started_utc"] = utc_now_iso8601();
  rec["software"] = {{"name", "rig"}, {"version", software_version()}};
  rec["scenario"] = {{"name", sc.name}, {"file", sc.file}, {"description", sc.description},
                     {"schema_version", sc.schema_version}};
  rec["repetition"] = repetition;
  rec["seed"] = seed;
  rec["rig"] = {{"kind", rig.kind()}};
  std::string run_id;
  // Files go to a staging folder that is renamed to the run id once record.json is in it, so a
  // folder named by a run id is always a whole run (an interrupted one leaves only `.*.partial`).
  std::filesystem::path staging;
  if (opt.write_files) {
    std::filesystem::create_directories(opt.results_dir);
    do {
      run_id = make_run_id(opt.results_dir, sc.name, repetition, seed);
      staging = opt.results_dir / staging_dir_name(run_id);
    } while (!std::filesystem::create_directory(staging));  // another writer took the id: next
  }
  rec["run_id"] = run_id;

  auto finish = [&](const std::string& outcome, const std::string& reason) {
    result.outcome = outcome;
    rec["outcome"] = outcome;
    rec["reason"] = reason;
    rec["finished_utc"] = utc_now_iso8601();
    rec["timing"]["total_s"] = seconds_since(t_start);
    if (opt.write_files) {
      try {
        io::write_file_atomically(staging / "record.json", rec.dump(2) + "\n");
      } catch (const io::WriteError& e) {
        // Whatever the rig wrote as it went (raw captures) stays in the staging folder.
        throw io::WriteError(std::string("the run record could not be written: ") + e.what() + "; the run (" + outcome +
                         ": " + reason + ") is not in " + opt.results_dir.string() + "; what was written is in " +
                         staging.string());
      }
      result.dir = opt.results_dir / run_id;
      std::filesystem::rename(staging, result.dir);
    }
    return result;
  };

  // Room for the run's files before anything moves: a full disk found at the end would cost
  // the run (and a full disk mid-run stops the serial rigs, whose raw captures fail).
  if (opt.write_files) {
    std::error_code ec;
    const auto space = std::filesystem::space(opt.results_dir, ec);
    const double duration_s = scenario::nominal_duration_s(sc);
    const std::uintmax_t need = estimated_run_bytes(duration_s * sc.imu.rate_hz, duration_s * sc.imu.mag_rate_hz,
                                                    opt.write_series ? sc.algorithms.size() : 0);
    if (!ec && space.available < need)
      return finish("ERROR", fmt::format("not enough room for the run's files: {:.1f} MiB free in {}, the run needs about "
                                         "{:.1f} MiB; nothing was moved",
                                         static_cast<double>(space.available) / 1048576.0, opt.results_dir.string(),
                                         static_cast<double>(need) / 1048576.0));
  }

  RunRecording run;
  try {
    const auto t0 = Clock::now();
    rig.set_run_folder(staging);
    run = rig.execute(sc, seed);
    rec["timing"]["execute_s"] = seconds_since(t0);
  } catch (const RigAbort& e) {
    const RunProgress& p = e.progress;
    rec["progress"] = {{"phase", p.phase},         {"steps_total", p.steps_total}, {"steps_done", p.steps_done},
                       {"failed_step", p.failed_step}, {"elapsed_s", p.elapsed_s},   {"imu_samples", p.imu_samples},
                       {"mag_samples", p.mag_samples}, {"safe_stop_sent", p.safe_stop_sent},
                       {"stopped_by_operator", p.stopped_by_operator}};
    rec["rig"]["info"] = e.rig_info;
    if (p.stopped_by_operator) return finish("ABORTED", e.what());
    return finish("ERROR", std::string("the rig failed: ") + e.what());
  } catch (const std::exception& e) {
    return finish("ERROR", std::string("the rig failed: ") + e.what());
  }
  rec["rig"]["info"] = run.rig_info;
  const env::Environment environment = env::make_environment(sc.site);
  rec["site"] = run::site_record(environment);
  nlohmann::json steps = nlohmann::json::array();
  for (const auto& s : run.steps)
    steps.push_back({{"kind", s.kind}, {"label", s.label}, {"start_s", s.start_s}, {"end_s", s.end_s},
                     {"commanded", s.commanded}, {"executed", s.executed}});
  rec["steps"] = steps;
  rec["recording"] = {{"imu_samples", run.data.imu.size()},
                      {"mag_samples", run.data.mag.size()},
                      {"rest_window_s", {run.data.rest.begin_s, run.data.rest.end_s}}};

  const auto t_est = Clock::now();
  std::string overall = "PASS";
  std::string reason;
  nlohmann::json algorithms = nlohmann::json::object();
  nlohmann::json files = {{"imu", "imu.csv"}, {"mag", "mag.csv"}, {"truth", "truth.csv"}};
  std::string write_error;  ///< the first file that could not be written
  // The estimators see the recording corrected by the scenario's calibration file, if any; the
  // files written below keep the raw readings.
  // Without one they see the recording itself (no copy: a copy is a recording's size again).
  std::optional<Recording> corrected;
  if (!sc.calibration_file.empty()) {
    const auto correction = calibration::load_imu_correction(sc.calibration_file);
    if (!correction) return finish("ERROR", "calibration: " + correction.error().to_string());
    corrected = run.data;
    for (auto& sample : corrected->imu) sample = correction.value().apply(sample);
    for (auto& reading : corrected->mag) reading = correction.value().apply(reading);
    rec["calibration"] = sc.calibration_file;
  }
  const Recording& input = corrected ? *corrected : run.data;
  try {
    const hikz::NavigationContext ctx = environment.navigation_context();
    for (const auto& name : sc.algorithms) {
      std::vector<scoring::Metric> metrics;
      if (name == "shm") {
        metrics = scoring::score_shm(run);
      } else {
        auto est = hikz::make_estimator(name);
        auto track = hikz::run_offline(*est, ctx, input.imu, input.mag, input.rest);
        if (opt.write_files && opt.write_series) {
          const std::string file = "estimates_" + name + ".csv";
          try {
            write_series_atomically(staging / file, format_estimates_csv, std::span<const hikz::Estimate>(track));
            files["estimates"][name] = file;
          } catch (const io::WriteError& e) {
            if (write_error.empty()) write_error = e.what();  // scored all the same, below
          }
        }
        metrics = scoring::score_track(run, std::move(track));  // aligned in place: no second track
      }
      const auto score = scoring::judge(name, metrics, sc.limits);
      std::string outcome;
      nlohmann::json mj = score_json(score, outcome);
      // A limit on a metric this algorithm does not produce is a scenario mistake: say so.
      for (const auto& l : sc.limits) {
        if ((l.algorithm == name || l.algorithm == "*") && !score.find(l.metric)) {
          outcome = "FAIL";
          mj[l.metric] = {{"value", nullptr}, {"unit", ""}, {"verdict", "MISSING"}};
          reason += "limit on '" + l.metric + "' for " + name + ": no such metric; ";
        }
      }
      if (outcome == "FAIL") overall = "FAIL";
      algorithms[name] = {{"outcome", outcome}, {"metrics", mj}};
    }
  } catch (const std::exception& e) {
    rec["algorithms"] = algorithms;
    return finish("ERROR", std::string("estimation failed: ") + e.what());
  }
  rec["algorithms"] = algorithms;
  rec["timing"]["estimate_and_score_s"] = seconds_since(t_est);
  nlohmann::json refs = nlohmann::json::array();
  for (const auto& r : sc.references)
    refs.push_back({{"source", r.source}, {"algorithm", r.algorithm}, {"metric", r.metric}, {"value", r.value}, {"unit", r.unit}});
  rec["references"] = refs;
  if (opt.write_files && opt.write_series) {
    const auto series = [&](const char* key, auto format, auto samples) {
      try {
        write_series_atomically(staging / files[key].get<std::string>(), format, samples);
      } catch (const io::WriteError& e) {
        files.erase(key);
        if (write_error.empty()) write_error = e.what();
      }
    };
    series("imu", format_imu_csv, std::span<const hikz::ImuSample>(run.data.imu));
    series("mag", format_mag_csv, std::span<const hikz::MagSample>(run.data.mag));
    series("truth", format_truth_csv, std::span<const hikz::MotionState>(run.data.truth));
    rec["files"] = files;  // what was written
  }
  // A file that could not be written (disk full) costs the run its files, not its scores: the
  // estimators saw the whole recording.
  if (!write_error.empty())
    return finish("ERROR", "the time series could not all be written: " + write_error +
                               " (the scores are from the whole recording; `files` lists what was written)");
  if (overall == "FAIL" && reason.empty()) reason = "a metric is outside its limits";
  return finish(overall, reason);
}

}  // namespace rig::runner
