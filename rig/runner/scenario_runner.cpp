#include "rig/runner/scenario_runner.h"

#include <fmt/core.h>

#include <chrono>
#include <cmath>
#include <ctime>
#include <numbers>
#include <optional>

#include "hikz/pipelines.h"
#include "hikz/units.h"
#include "rig/calibration/calibration_file.h"
#include "rig/run/run_writer.h"
#include "rig/scenario/scenario_loader.h"
#include "rig/scoring/scorer.h"
#include "rig/version.h"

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

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

record::AlgorithmRecord score_record(const scoring::AlgorithmScore& score) {
  record::AlgorithmRecord a;
  bool any_fail = false;
  for (const auto& m : score.metrics) {
    a.metrics[m.metric.name] =
        record::metric_record(m.metric.value, m.metric.unit, m.min, m.max, m.verdict);
    any_fail |= m.verdict == scoring::Verdict::kFail;
  }
  a.outcome = any_fail ? "FAIL" : "PASS";
  return a;
}
}  // namespace

RunResult run_scenario(const scenario::Scenario& sc, RigBackend& rig, int repetition,
                       const RunOptions& opt) {
  const auto t_start = Clock::now();
  const std::uint64_t seed = sc.seed + static_cast<std::uint64_t>(repetition);
  RunResult result;
  record::RunRecord& rec = result.record;
  rec.started_utc = utc_now_iso8601();
  rec.software = {"rig", software_version()};
  rec.scenario = {sc.name, sc.file, sc.description, sc.schema_version};
  rec.repetition = repetition;
  rec.seed = seed;
  rec.rig.kind = rig.kind();
  rec.timing.emplace();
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
  rec.run_id = run_id;

  auto finish = [&](const std::string& outcome, const std::string& reason) {
    result.outcome = outcome;
    rec.outcome = outcome;
    rec.reason = reason;
    rec.finished_utc = utc_now_iso8601();
    rec.timing->total_s = seconds_since(t_start);
    if (opt.write_files) {
      try {
        record::write_run_record(staging / "record.json", rec);
      } catch (const io::WriteError& e) {
        // Whatever the rig wrote as it went (raw captures) stays in the staging folder.
        throw io::WriteError(std::string("the run record could not be written: ") + e.what() +
                             "; the run (" + outcome + ": " + reason + ") is not in " +
                             opt.results_dir.string() + "; what was written is in " +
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
    const std::uintmax_t need =
        estimated_run_bytes(duration_s * sc.imu.rate_hz, duration_s * sc.imu.mag_rate_hz,
                            opt.write_series ? sc.algorithms.size() : 0);
    if (!ec && space.available < need)
      return finish(
          "ERROR",
          fmt::format(
              "not enough room for the run's files: {:.1f} MiB free in {}, the run needs about "
              "{:.1f} MiB; nothing was moved",
              static_cast<double>(space.available) / 1048576.0, opt.results_dir.string(),
              static_cast<double>(need) / 1048576.0));
  }

  RunRecording run;
  try {
    const auto t0 = Clock::now();
    rig.set_run_folder(staging);
    run = rig.execute(sc, seed);
    rec.timing->execute_s = seconds_since(t0);
  } catch (const RigAbort& e) {
    const RunProgress& p = e.progress;
    rec.progress = p;
    rec.rig.info = e.rig_info;
    if (p.stopped_by_operator) return finish("ABORTED", e.what());
    return finish("ERROR", std::string("the rig failed: ") + e.what());
  } catch (const std::exception& e) {
    return finish("ERROR", std::string("the rig failed: ") + e.what());
  }
  rec.rig.info = run.rig_info;
  const env::Environment environment = env::make_environment(sc.site);
  rec.site = record::site_record(environment);
  rec.steps = run.steps;
  rec.recording = record::RecordingRecord{run.data.imu.size(), run.data.mag.size(),
                                          run.data.rest.begin_s, run.data.rest.end_s};

  const auto t_est = Clock::now();
  std::string overall = "PASS";
  std::string reason;
  std::map<std::string, record::AlgorithmRecord> algorithms;
  record::FilesRecord files{"imu.csv", "mag.csv", "truth.csv", {}};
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
    rec.calibration = sc.calibration_file;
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
            write_series_atomically(staging / file, format_estimates_csv,
                                    std::span<const hikz::Estimate>(track));
            files.estimates[name] = file;
          } catch (const io::WriteError& e) {
            if (write_error.empty()) write_error = e.what();  // scored all the same, below
          }
        }
        metrics = scoring::score_track(run, std::move(track));  // aligned in place: no second track
      }
      const auto score = scoring::judge(name, metrics, sc.limits);
      record::AlgorithmRecord a = score_record(score);
      // A limit on a metric this algorithm does not produce is a scenario mistake: say so.
      for (const auto& l : sc.limits) {
        if ((l.algorithm == name || l.algorithm == "*") && !score.find(l.metric)) {
          a.outcome = "FAIL";
          a.metrics[l.metric] = record::MetricRecord{std::nullopt, "", std::nullopt, std::nullopt,
                                                     scoring::Verdict::kMissing};
          reason += "limit on '" + l.metric + "' for " + name + ": no such metric; ";
        }
      }
      if (a.outcome == "FAIL") overall = "FAIL";
      algorithms[name] = std::move(a);
    }
  } catch (const std::exception& e) {
    rec.algorithms = algorithms;
    return finish("ERROR", std::string("estimation failed: ") + e.what());
  }
  rec.algorithms = std::move(algorithms);
  rec.timing->estimate_and_score_s = seconds_since(t_est);
  rec.references.emplace();
  for (const auto& r : sc.references)
    rec.references->push_back({r.source, r.algorithm, r.metric, r.value, r.unit});
  if (opt.write_files && opt.write_series) {
    const auto series = [&](std::optional<std::string>& file, auto format, auto samples) {
      try {
        write_series_atomically(staging / *file, format, samples);
      } catch (const io::WriteError& e) {
        file.reset();
        if (write_error.empty()) write_error = e.what();
      }
    };
    series(files.imu, format_imu_csv, std::span<const hikz::ImuSample>(run.data.imu));
    series(files.mag, format_mag_csv, std::span<const hikz::MagSample>(run.data.mag));
    series(files.truth, format_truth_csv, std::span<const hikz::MotionState>(run.data.truth));
    rec.files = files;  // what was written
  }
  // A file that could not be written (disk full) costs the run its files, not its scores: the
  // estimators saw the whole recording.
  if (!write_error.empty())
    return finish("ERROR",
                  "the time series could not all be written: " + write_error +
                      " (the scores are from the whole recording; `files` lists what was written)");
  if (overall == "FAIL" && reason.empty()) reason = "a metric is outside its limits";
  return finish(overall, reason);
}

}  // namespace rig::runner
