#include "rig/record/run_record.h"

#include <cmath>
#include <fstream>
#include <sstream>

#include "rig/io/files.h"
#include "rig/record/json_fields.h"

namespace rig::record {

using detail::Field;
using detail::number_or_null;
using nlohmann::json;

namespace detail {

json read_json_file(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw RecordError(file.string() + ": cannot be read");
  std::ostringstream text;
  text << in.rdbuf();
  try {
    return json::parse(text.str());
  } catch (const json::parse_error& e) {
    // The parser's message carries "line L, column C".
    throw RecordError(file.string() + ": not valid JSON: " + e.what());
  }
}

void check_schema(const Field& top, const char* schema, int version) {
  if (!top.j.is_object())
    top.fail(std::string("not a ") + schema + " document (expected an object)");
  const auto s = top.find("schema");
  if (!s || !s->j.is_string() || s->j.get<std::string>() != schema)
    throw RecordError(top.where + ": field \"schema\": not a " + schema + " file (schema " +
                      (s ? s->j.dump() : std::string("missing")) + ")");
  const auto v = top.find("schema_version");
  if (!v || !v->j.is_number_integer() || v->j.get<std::int64_t>() != version)
    throw RecordError(top.where + ": field \"schema_version\": " + schema +
                      " schema_version must be " + std::to_string(version) +
                      " (this rig reads version " + std::to_string(version) + "; found " +
                      (v ? v->j.dump() : std::string("none")) + ")");
}

}  // namespace detail

// ------------------------------------------------------------------------------------------------

std::optional<scoring::Verdict> verdict_from_string(const std::string& text) {
  for (const auto v : {scoring::Verdict::kPass, scoring::Verdict::kFail,
                       scoring::Verdict::kNotJudged, scoring::Verdict::kMissing})
    if (text == scoring::to_string(v)) return v;
  return std::nullopt;
}

MetricRecord metric_record(double value, std::string unit, std::optional<double> min,
                           std::optional<double> max, scoring::Verdict verdict) {
  MetricRecord m;
  if (std::isfinite(value)) m.value = value;
  m.unit = std::move(unit);
  m.min = min;
  m.max = max;
  m.verdict = verdict;
  return m;
}

const MetricRecord* AlgorithmRecord::find(const std::string& metric) const {
  const auto it = metrics.find(metric);
  return it == metrics.end() ? nullptr : &it->second;
}

const MetricRecord* RunRecord::metric(const std::string& algorithm, const std::string& name) const {
  if (!algorithms) return nullptr;
  const auto it = algorithms->find(algorithm);
  return it == algorithms->end() ? nullptr : it->second.find(name);
}

std::optional<double> RunRecord::metric_value(const std::string& algorithm,
                                              const std::string& name) const {
  const MetricRecord* m = metric(algorithm, name);
  if (m == nullptr || !m->value || !std::isfinite(*m->value)) return std::nullopt;
  return m->value;
}

SiteRecord site_record(const env::Environment& environment) {
  constexpr double kDegPerRad = 180.0 / 3.14159265358979323846;
  const env::Site& site = environment.site;
  SiteRecord s;
  s.name = site.name;
  s.latitude_deg = site.latitude_deg;
  s.longitude_deg = site.longitude_deg;
  s.height_m = site.height_m;
  s.decimal_year = site.decimal_year;
  s.gravity_mps2 = environment.gravity_mps2;
  s.magnetic_model = environment.magnetic_model;
  s.magnetic_model_valid = (environment.field.flags & hikz::kWmmFlagDateOutsideValidity) == 0;
  s.declination_deg = environment.field.declination_rad * kDegPerRad;
  s.inclination_deg = environment.field.inclination_rad * kDegPerRad;
  s.field_uT = environment.field.total_T * 1e6;
  return s;
}

// ------------------------------------------------------------------------------------------------
// Writing

namespace {

json metric_json(const MetricRecord& m) {
  json j = {{"value", number_or_null(m.value)},
            {"unit", m.unit},
            {"verdict", scoring::to_string(m.verdict)}};
  if (m.verdict != scoring::Verdict::kMissing) {
    j["min"] = number_or_null(m.min);
    j["max"] = number_or_null(m.max);
  }
  return j;
}

json algorithm_json(const AlgorithmRecord& a) {
  json metrics = json::object();
  for (const auto& [name, m] : a.metrics) metrics[name] = metric_json(m);
  json j = {{"outcome", a.outcome}, {"metrics", metrics}};
  if (a.rejected_imu_samples) j["rejected_imu_samples"] = *a.rejected_imu_samples;
  if (a.rejected_mag_samples) j["rejected_mag_samples"] = *a.rejected_mag_samples;
  if (a.orientation_fit)
    j["orientation_fit"] = {{"left_wxyz", a.orientation_fit->left_wxyz},
                            {"right_wxyz", a.orientation_fit->right_wxyz}};
  return j;
}

json counts_json(const RowCountsRecord& c) {
  return {{"read", c.read},
          {"dropped", c.dropped},
          {"dropped_first", c.dropped_first},
          {"dropped_repeated_time", c.dropped_repeated_time},
          {"dropped_backwards_time", c.dropped_backwards_time},
          {"dropped_non_finite", c.dropped_non_finite},
          {"dropped_unchanged", c.dropped_unchanged},
          {"dropped_truncated_last", c.dropped_truncated_last}};
}

json replay_json(const ReplayRecord& r) {
  json rest = {{"source", r.rest_window.source},
               {"begin_s", r.rest_window.begin_s},
               {"end_s", r.rest_window.end_s},
               {"imu_samples", r.rest_window.imu_samples}};
  if (r.rest_window.accel_std_threshold_mps2)
    rest["accel_std_threshold_mps2"] = *r.rest_window.accel_std_threshold_mps2;
  if (r.rest_window.gyro_std_threshold_radps)
    rest["gyro_std_threshold_radps"] = *r.rest_window.gyro_std_threshold_radps;
  json j = {{"inputs", r.inputs},
            {"format", {{"name", r.format_name}, {"file", r.format_file}}},
            {"origin", r.origin},
            {"rows", {{"imu", counts_json(r.imu_rows)}, {"mag", counts_json(r.mag_rows)}}},
            {"rest_window", rest}};
  if (r.reference)
    j["reference"] = {{"orientation_samples", r.reference->first},
                      {"orientation_rows_missing", r.reference->second}};
  return j;
}

json site_json(const SiteRecord& s) {
  return {{"name", s.name},
          {"latitude_deg", s.latitude_deg},
          {"longitude_deg", s.longitude_deg},
          {"height_m", s.height_m},
          {"decimal_year", s.decimal_year},
          {"gravity_mps2", s.gravity_mps2},
          {"magnetic_model", s.magnetic_model},
          {"magnetic_model_valid", s.magnetic_model_valid},
          {"declination_deg", s.declination_deg},
          {"inclination_deg", s.inclination_deg},
          {"field_uT", s.field_uT}};
}

json progress_json(const RunProgress& p) {
  return {{"phase", p.phase},
          {"steps_total", p.steps_total},
          {"steps_done", p.steps_done},
          {"failed_step", p.failed_step},
          {"elapsed_s", p.elapsed_s},
          {"imu_samples", p.imu_samples},
          {"mag_samples", p.mag_samples},
          {"safe_stop_sent", p.safe_stop_sent},
          {"stopped_by_operator", p.stopped_by_operator}};
}
}  // namespace

json to_json(const RunRecord& r) {
  json j;
  j["schema"] = kRunRecordSchema;
  j["schema_version"] = kRunRecordSchemaVersion;
  j["run_id"] = r.run_id;
  j["outcome"] = r.outcome;
  j["reason"] = r.reason;
  j["started_utc"] = r.started_utc;
  j["finished_utc"] = r.finished_utc;
  j["software"] = {{"name", r.software.name}, {"version", r.software.version}};
  j["scenario"] = {{"name", r.scenario.name},
                   {"file", r.scenario.file},
                   {"description", r.scenario.description},
                   {"schema_version", r.scenario.schema_version}};
  j["repetition"] = r.repetition;
  j["seed"] = r.seed;
  j["rig"] = {{"kind", r.rig.kind}};
  if (r.rig.info) j["rig"]["info"] = *r.rig.info;
  if (r.replay) j["replay"] = replay_json(*r.replay);
  if (r.site) j["site"] = site_json(*r.site);
  if (r.steps) {
    json steps = json::array();
    for (const auto& s : *r.steps)
      steps.push_back({{"kind", s.kind},
                       {"label", s.label},
                       {"start_s", s.start_s},
                       {"end_s", s.end_s},
                       {"commanded", s.commanded},
                       {"executed", s.executed}});
    j["steps"] = steps;
  }
  if (r.recording)
    j["recording"] = {{"imu_samples", r.recording->imu_samples},
                      {"mag_samples", r.recording->mag_samples},
                      {"rest_window_s", {r.recording->rest_begin_s, r.recording->rest_end_s}}};
  if (r.algorithms) {
    json algorithms = json::object();
    for (const auto& [name, a] : *r.algorithms) algorithms[name] = algorithm_json(a);
    j["algorithms"] = algorithms;
  }
  if (r.references) {
    json refs = json::array();
    for (const auto& x : *r.references)
      refs.push_back({{"source", x.source},
                      {"algorithm", x.algorithm},
                      {"metric", x.metric},
                      {"value", x.value},
                      {"unit", x.unit}});
    j["references"] = refs;
  }
  if (r.files) {
    json files = json::object();
    if (r.files->imu) files["imu"] = *r.files->imu;
    if (r.files->mag) files["mag"] = *r.files->mag;
    if (r.files->truth) files["truth"] = *r.files->truth;
    if (!r.files->estimates.empty()) files["estimates"] = r.files->estimates;
    j["files"] = files;
  }
  if (r.calibration) j["calibration"] = *r.calibration;
  if (r.timing) {
    json t = json::object();
    if (r.timing->execute_s) t["execute_s"] = *r.timing->execute_s;
    if (r.timing->estimate_and_score_s) t["estimate_and_score_s"] = *r.timing->estimate_and_score_s;
    if (r.timing->total_s) t["total_s"] = *r.timing->total_s;
    j["timing"] = t;
  }
  if (r.progress) j["progress"] = progress_json(*r.progress);
  return j;
}

std::string to_text(const RunRecord& record) { return to_json(record).dump(2) + "\n"; }

void write_run_record(const std::filesystem::path& record_json, const RunRecord& record) {
  io::write_file_atomically(record_json, to_text(record));
}

// ------------------------------------------------------------------------------------------------
// Reading

namespace {

std::map<std::string, double> numbers_by_name(const Field& f) {
  std::map<std::string, double> out;
  for (const auto& [k, v] : f.object().items()) out[k] = f.member(k, v).number();
  return out;
}

std::optional<std::string> opt_string(const Field& f, const char* key) {
  if (const auto x = f.find(key)) return x->string();
  return std::nullopt;
}

MetricRecord read_metric(const Field& f) {
  MetricRecord m;
  m.value = f.at("value").number_or_null();
  m.unit = f.at("unit").string();
  const Field v = f.at("verdict");
  const auto verdict = verdict_from_string(v.string());
  if (!verdict) v.fail("expected PASS, FAIL, NOT_JUDGED or MISSING, not " + v.j.dump());
  m.verdict = *verdict;
  if (const auto x = f.find("min")) m.min = x->number_or_null();
  if (const auto x = f.find("max")) m.max = x->number_or_null();
  return m;
}

std::array<double, 4> wxyz(const Field& f) {
  if (f.array().size() != 4) f.fail("expected 4 numbers (w, x, y, z)");
  return {f.index(0).number(), f.index(1).number(), f.index(2).number(), f.index(3).number()};
}

AlgorithmRecord read_algorithm(const Field& f) {
  AlgorithmRecord a;
  a.outcome = f.at("outcome").string();
  const Field metrics = f.at("metrics");
  for (const auto& [name, m] : metrics.object().items())
    a.metrics[name] = read_metric(metrics.member(name, m));
  if (const auto x = f.find("rejected_imu_samples")) a.rejected_imu_samples = x->unsigned_integer();
  if (const auto x = f.find("rejected_mag_samples")) a.rejected_mag_samples = x->unsigned_integer();
  if (const auto x = f.find("orientation_fit"))
    a.orientation_fit = OrientationFit{wxyz(x->at("left_wxyz")), wxyz(x->at("right_wxyz"))};
  return a;
}

RowCountsRecord read_counts(const Field& f) {
  RowCountsRecord c;
  c.read = f.at("read").unsigned_integer();
  c.dropped = f.at("dropped").unsigned_integer();
  c.dropped_first = f.at("dropped_first").unsigned_integer();
  c.dropped_repeated_time = f.at("dropped_repeated_time").unsigned_integer();
  c.dropped_backwards_time = f.at("dropped_backwards_time").unsigned_integer();
  c.dropped_non_finite = f.at("dropped_non_finite").unsigned_integer();
  c.dropped_unchanged = f.at("dropped_unchanged").unsigned_integer();
  c.dropped_truncated_last = f.at("dropped_truncated_last").unsigned_integer();
  return c;
}

ReplayRecord read_replay(const Field& f) {
  ReplayRecord r;
  const Field inputs = f.at("inputs");
  for (std::size_t i = 0; i < inputs.array().size(); ++i)
    r.inputs.push_back(inputs.index(i).string());
  const Field format = f.at("format");
  r.format_name = format.at("name").string();
  r.format_file = format.at("file").string();
  r.origin = f.at("origin").string();
  const Field rows = f.at("rows");
  r.imu_rows = read_counts(rows.at("imu"));
  r.mag_rows = read_counts(rows.at("mag"));
  const Field rest = f.at("rest_window");
  r.rest_window.source = rest.at("source").string();
  if (const auto x = rest.find("accel_std_threshold_mps2"))
    r.rest_window.accel_std_threshold_mps2 = x->number();
  if (const auto x = rest.find("gyro_std_threshold_radps"))
    r.rest_window.gyro_std_threshold_radps = x->number();
  r.rest_window.begin_s = rest.at("begin_s").number();
  r.rest_window.end_s = rest.at("end_s").number();
  r.rest_window.imu_samples = rest.at("imu_samples").unsigned_integer();
  if (const auto x = f.find("reference"))
    r.reference = std::pair{x->at("orientation_samples").unsigned_integer(),
                            x->at("orientation_rows_missing").unsigned_integer()};
  return r;
}

SiteRecord read_site(const Field& f) {
  SiteRecord s;
  s.name = f.at("name").string();
  s.latitude_deg = f.at("latitude_deg").number();
  s.longitude_deg = f.at("longitude_deg").number();
  s.height_m = f.at("height_m").number();
  s.decimal_year = f.at("decimal_year").number();
  s.gravity_mps2 = f.at("gravity_mps2").number();
  s.magnetic_model = f.at("magnetic_model").string();
  s.magnetic_model_valid = f.at("magnetic_model_valid").boolean();
  s.declination_deg = f.at("declination_deg").number();
  s.inclination_deg = f.at("inclination_deg").number();
  s.field_uT = f.at("field_uT").number();
  return s;
}

RunProgress read_progress(const Field& f) {
  RunProgress p;
  p.phase = f.at("phase").string();
  p.steps_total = f.at("steps_total").unsigned_integer();
  p.steps_done = f.at("steps_done").unsigned_integer();
  p.failed_step = f.at("failed_step").string();
  p.elapsed_s = f.at("elapsed_s").number();
  p.imu_samples = f.at("imu_samples").unsigned_integer();
  p.mag_samples = f.at("mag_samples").unsigned_integer();
  p.safe_stop_sent = f.at("safe_stop_sent").boolean();
  p.stopped_by_operator = f.at("stopped_by_operator").boolean();
  return p;
}
}  // namespace

RunRecord from_json(const json& j, const std::string& where) {
  const Field top{j, where, ""};
  detail::check_schema(top, kRunRecordSchema, kRunRecordSchemaVersion);
  RunRecord r;
  r.run_id = top.at("run_id").string();
  r.outcome = top.at("outcome").string();
  r.reason = top.at("reason").string();
  r.started_utc = top.at("started_utc").string();
  r.finished_utc = top.at("finished_utc").string();
  const Field software = top.at("software");
  r.software = {software.at("name").string(), software.at("version").string()};
  const Field sc = top.at("scenario");
  r.scenario = {sc.at("name").string(), sc.at("file").string(), sc.at("description").string(),
                sc.at("schema_version").int32()};
  r.repetition = top.at("repetition").int32();
  r.seed = top.at("seed").unsigned_integer();
  const Field rig = top.at("rig");
  r.rig.kind = rig.at("kind").string();
  if (const auto info = rig.find("info")) {
    std::map<std::string, std::string> m;
    for (const auto& [k, v] : info->object().items()) m[k] = info->member(k, v).string();
    r.rig.info = std::move(m);
  }
  if (const auto x = top.find("replay")) r.replay = read_replay(*x);
  if (const auto x = top.find("site")) r.site = read_site(*x);
  if (const auto x = top.find("steps")) {
    std::vector<StepRecord> steps;
    for (std::size_t i = 0; i < x->array().size(); ++i) {
      const Field s = x->index(i);
      StepRecord st;
      st.kind = s.at("kind").string();
      st.label = s.at("label").string();
      st.start_s = s.at("start_s").number();
      st.end_s = s.at("end_s").number();
      st.commanded = numbers_by_name(s.at("commanded"));
      st.executed = numbers_by_name(s.at("executed"));
      steps.push_back(std::move(st));
    }
    r.steps = std::move(steps);
  }
  if (const auto x = top.find("recording")) {
    RecordingRecord rec;
    rec.imu_samples = x->at("imu_samples").unsigned_integer();
    rec.mag_samples = x->at("mag_samples").unsigned_integer();
    const Field w = x->at("rest_window_s");
    if (w.array().size() != 2) w.fail("expected [begin, end]");
    rec.rest_begin_s = w.index(0).number();
    rec.rest_end_s = w.index(1).number();
    r.recording = rec;
  }
  if (const auto x = top.find("algorithms")) {
    std::map<std::string, AlgorithmRecord> algorithms;
    for (const auto& [name, a] : x->object().items())
      algorithms[name] = read_algorithm(x->member(name, a));
    r.algorithms = std::move(algorithms);
  }
  if (const auto x = top.find("references")) {
    std::vector<ReferenceRecord> refs;
    for (std::size_t i = 0; i < x->array().size(); ++i) {
      const Field e = x->index(i);
      refs.push_back({e.at("source").string(), e.at("algorithm").string(), e.at("metric").string(),
                      e.at("value").number(), e.at("unit").string()});
    }
    r.references = std::move(refs);
  }
  if (const auto x = top.find("files")) {
    FilesRecord f;
    f.imu = opt_string(*x, "imu");
    f.mag = opt_string(*x, "mag");
    f.truth = opt_string(*x, "truth");
    if (const auto e = x->find("estimates"))
      for (const auto& [alg, file] : e->object().items())
        f.estimates[alg] = e->member(alg, file).string();
    r.files = std::move(f);
  }
  if (const auto x = top.find("calibration")) r.calibration = x->string();
  if (const auto x = top.find("timing")) {
    TimingRecord t;
    if (const auto v = x->find("execute_s")) t.execute_s = v->number();
    if (const auto v = x->find("estimate_and_score_s")) t.estimate_and_score_s = v->number();
    if (const auto v = x->find("total_s")) t.total_s = v->number();
    r.timing = t;
  }
  if (const auto x = top.find("progress")) r.progress = read_progress(*x);
  return r;
}

RunRecord read_run_record(const std::filesystem::path& record_json) {
  return from_json(detail::read_json_file(record_json), record_json.string());
}

}  // namespace rig::record
