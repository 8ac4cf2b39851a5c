#include "rig/replay/replay_runner.h"

#include <chrono>
#include <cmath>
#include <fstream>
#include <numbers>
#include <stdexcept>

#include "hikz/rest_detection.h"
#include "hikz/units.h"
#include "rig/record/run_record.h"
#include "rig/replay/log_reader.h"
#include "rig/replay/replay_metrics.h"
#include "rig/run/recording.h"
#include "rig/run/run_writer.h"
#include "rig/version.h"

namespace rig::replay {

namespace fs = std::filesystem;

namespace {
using Clock = std::chrono::steady_clock;
using hikz::kDegPerRad;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

record::MetricRecord metric(double value, const char* unit) {
  return record::metric_record(value, unit, std::nullopt, std::nullopt,
                               scoring::Verdict::kNotJudged);
}

std::array<double, 4> wxyz(const hikz::Quat& q) { return {q.w(), q.x(), q.y(), q.z()}; }

/// The scores the format's reference allows (docs/replay.md, "Scoring a replay"), into `alg`.
void score(const ReferenceSpec& spec, const ReplayLog& data,
           const std::vector<hikz::Estimate>& track, record::AlgorithmRecord& alg) {
  auto& m = alg.metrics;
  if (spec.orientation_columns) {
    // estimates and reference rows come from the same IMU rows: pair them by time
    std::vector<hikz::Quat> est, ref;
    std::size_t k = 0;
    for (const auto& r : data.reference) {
      while (k < track.size() && track[k].t_s < r.t_s) ++k;
      if (k < track.size() && track[k].t_s == r.t_s) {
        est.push_back(track[k].q_nb);
        ref.push_back(r.q_rb);
      }
    }
    m["orientation_samples"] = metric(static_cast<double>(est.size()), "1");
    if (const auto fit = fit_two_rotations(est, ref)) {
      m["orientation_rms_deg"] = metric(fit->rms_deg, "deg");
      m["orientation_max_deg"] = metric(fit->max_deg, "deg");
      alg.orientation_fit = record::OrientationFit{wxyz(fit->left), wxyz(fit->right)};
    } else {
      m["orientation_rms_deg"] = metric(0.0, "deg");
      m["orientation_rms_deg"].value.reset();
    }
  }
  if (spec.closed_loop) {
    const Closure c = closure_of(track);
    m["closure"] = metric(c.fraction(), "1");
    m["closure_distance"] = metric(c.closure_m, "m");
    m["path_length"] = metric(c.path_m, "m");
    m["horizontal_closure"] = metric(c.horizontal_fraction(), "1");
    m["horizontal_closure_distance"] = metric(c.horizontal_closure_m, "m");
    m["horizontal_path_length"] = metric(c.horizontal_path_m, "m");
  }
  if (spec.stationary) {
    if (const auto t = static_tilt(track, data.imu)) {
      m["static_tilt_rms_deg"] = metric(t->rms_deg, "deg");
      m["static_tilt_max_deg"] = metric(t->max_deg, "deg");
      m["static_tilt_final_deg"] = metric(t->final_deg, "deg");
    }
  }
}

record::RowCountsRecord counts_record(const RowCounts& c) {
  return {c.read,
          c.dropped(),
          c.dropped_first,
          c.dropped_repeated_time,
          c.dropped_backwards_time,
          c.dropped_non_finite,
          c.dropped_unchanged,
          c.dropped_truncated_last};
}
}  // namespace

ReplayResult run_replay(const ReplaySource& src, const ReplayOptions& opt) {
  const auto t_start = Clock::now();
  ReplayResult result;
  record::RunRecord& rec = result.record;
  if (opt.write_files && fs::exists(opt.out_dir / "record.json"))
    throw std::runtime_error(
        (opt.out_dir / "record.json").string() +
        " already exists: replay into a new folder so that no result is overwritten");

  const env::Site site = src.site ? *src.site : src.format.site.value_or(env::Site{});
  const env::Environment environment = env::make_environment(site);
  auto read = read_log(src.format, src.input, src.mag_input, environment.field.total_T);
  if (!read) {
    result.input_error = read.error();
    result.outcome = "ERROR";
    return result;
  }
  ReplayLog data = std::move(read).value();

  rec.started_utc = run::utc_now_iso8601();
  rec.software = {"rig", software_version()};
  rec.scenario = {src.input.stem().string(), "", "replay of " + src.input.string(), 0};
  rec.repetition = 0;
  rec.seed = 0;
  rec.rig.kind = "replay";
  rec.rig.info = std::map<std::string, std::string>{{"format", src.format.name},
                                                    {"device", src.format.description}};
  rec.run_id = opt.write_files ? opt.out_dir.filename().string() : std::string();
  rec.site = record::site_record(environment);
  rec.steps.emplace();
  rec.references.emplace();
  rec.timing.emplace();

  // The rest window: the run's record, the format, or the detector, in that order.
  record::ReplayRestWindowRecord rest_window;
  hikz::TimeInterval rest{};
  if (src.rest || src.format.rest) {
    rest = src.rest ? *src.rest : *src.format.rest;
    rest_window.source = src.rest ? "record" : "format";
  } else if (const auto found = hikz::detect_rest_window(data.imu)) {
    rest = found->interval;
    rest_window.source = "detected";
    rest_window.accel_std_threshold_mps2 = found->accel_std_threshold_mps2;
    rest_window.gyro_std_threshold_radps = found->gyro_std_threshold_radps;
  } else {
    rest_window.source = "none";  // none found: the record says so, the log is refused below
  }
  const bool have_rest = rest_window.source != "none";
  std::size_t rest_samples = 0;
  for (const auto& s : data.imu)
    if (s.t_s >= rest.begin_s && s.t_s <= rest.end_s) ++rest_samples;
  rest_window.begin_s = rest.begin_s;
  rest_window.end_s = rest.end_s;
  rest_window.imu_samples = rest_samples;

  record::ReplayRecord& replay = rec.replay.emplace();
  replay.inputs = {src.input.string()};
  if (src.mag_input) replay.inputs.push_back(src.mag_input->string());
  replay.format_name = src.format.name;
  replay.format_file = src.format.file;
  replay.origin = src.origin;
  replay.imu_rows = counts_record(data.imu_rows);
  replay.mag_rows = counts_record(data.mag_rows);
  replay.rest_window = rest_window;
  if (src.format.reference.orientation_columns)
    replay.reference =
        std::pair<std::uint64_t, std::uint64_t>{data.reference.size(), data.reference_rows_missing};
  rec.recording =
      record::RecordingRecord{data.imu.size(), data.mag.size(), rest.begin_s, rest.end_s};
  if (opt.write_files) {
    fs::create_directories(opt.out_dir);
    result.dir = opt.out_dir;
  }
  auto finish = [&](const std::string& outcome, const std::string& reason) {
    result.outcome = outcome;
    rec.outcome = outcome;
    rec.reason = reason;
    rec.finished_utc = run::utc_now_iso8601();
    rec.timing->total_s = seconds_since(t_start);
    if (opt.write_files) record::write_run_record(result.dir / "record.json", rec);
    return result;
  };
  if (!have_rest || rest_samples == 0) {
    // A log the estimators cannot start on is a bad input (exit 2), not an estimator's failure;
    // the record still says why, so that a campaign of replays keeps it.
    const std::string why =
        have_rest ? "the rest window holds no IMU sample"
                  : "no rest window found: no interval of at least 1 s where the accelerometer and "
                    "gyroscope norms are quiet; give rest_window_s in the format";
    result.input_error = io::CsvError{io::ErrorKind::kInvalidInput, src.input.string(), 0, 0, why};
    return finish("ERROR", why);
  }

  record::FilesRecord files;
  if (opt.write_files) {
    run::write_series_atomically(result.dir / "imu.csv", run::format_imu_csv,
                                 std::span<const hikz::ImuSample>(data.imu));
    run::write_series_atomically(result.dir / "mag.csv", run::format_mag_csv,
                                 std::span<const hikz::MagSample>(data.mag));
    files.imu = "imu.csv";
    files.mag = "mag.csv";
  }
  const auto t_est = Clock::now();
  const std::vector<std::string>& names =
      opt.algorithms.empty() ? hikz::pipeline_names() : opt.algorithms;
  std::map<std::string, record::AlgorithmRecord> algorithms;
  try {
    const hikz::NavigationContext ctx = environment.navigation_context();
    for (const auto& name : names) {
      auto est = hikz::make_estimator(name);
      const auto track = hikz::run_offline(*est, ctx, data.imu, data.mag, rest);
      if (opt.write_files) {
        const std::string file = "estimates_" + name + ".csv";
        run::write_series_atomically(result.dir / file, run::format_estimates_csv,
                                     std::span<const hikz::Estimate>(track));
        files.estimates[name] = file;
      }
      record::AlgorithmRecord& a = algorithms[name];
      a.outcome = "NOT_JUDGED";
      a.rejected_imu_samples = est->rejected_imu_samples();
      a.rejected_mag_samples = est->rejected_mag_samples();
      score(src.format.reference, data, track, a);
    }
  } catch (const std::exception& e) {
    rec.algorithms = algorithms;
    rec.files = files;
    return finish("ERROR", std::string("estimation failed: ") + e.what());
  }
  rec.algorithms = std::move(algorithms);
  rec.files = std::move(files);
  rec.timing->estimate_and_score_s = seconds_since(t_est);
  return finish("PASS", "");
}

}  // namespace rig::replay
