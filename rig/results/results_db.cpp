#include "rig/results/results_db.h"

#include <sqlite3.h>

#include <cmath>
#include <limits>

namespace rig::results {

namespace {

constexpr const char* kSchema = R"sql(
CREATE TABLE IF NOT EXISTS meta (
  key TEXT PRIMARY KEY,
  value TEXT NOT NULL
);
CREATE TABLE IF NOT EXISTS runs (
  run_id TEXT PRIMARY KEY,
  scenario TEXT NOT NULL,
  scenario_file TEXT,
  repetition INTEGER,
  seed INTEGER,
  rig TEXT,
  software_version TEXT,
  firmware_version TEXT,
  outcome TEXT,
  reason TEXT,
  started_utc TEXT,
  finished_utc TEXT,
  dir TEXT
);
CREATE TABLE IF NOT EXISTS metrics (
  run_id TEXT NOT NULL REFERENCES runs(run_id) ON DELETE CASCADE,
  algorithm TEXT NOT NULL,
  metric TEXT NOT NULL,
  value REAL,
  unit TEXT,
  min REAL,
  max REAL,
  verdict TEXT,
  PRIMARY KEY (run_id, algorithm, metric)
) WITHOUT ROWID;
CREATE TABLE IF NOT EXISTS campaigns (
  campaign_id TEXT PRIMARY KEY,
  dir TEXT,
  state TEXT,
  rig TEXT,
  repetitions INTEGER,
  shard_index INTEGER,
  shard_count INTEGER,
  started_utc TEXT,
  finished_utc TEXT
);
CREATE TABLE IF NOT EXISTS campaign_runs (
  campaign_id TEXT NOT NULL REFERENCES campaigns(campaign_id) ON DELETE CASCADE,
  run_id TEXT NOT NULL,
  PRIMARY KEY (campaign_id, run_id)
) WITHOUT ROWID;
CREATE INDEX IF NOT EXISTS metrics_by_name ON metrics (algorithm, metric);
CREATE INDEX IF NOT EXISTS runs_by_scenario ON runs (scenario, started_utc, run_id);
)sql";

/// A prepared statement that finalizes itself.
class Statement {
 public:
  Statement(sqlite3* db, const char* sql) : db_(db) {
    if (sqlite3_prepare_v2(db, sql, -1, &st_, nullptr) != SQLITE_OK)
      throw ResultsDbError(std::string("results database: ") + sqlite3_errmsg(db));
  }
  ~Statement() { sqlite3_finalize(st_); }
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;

  void bind(int i, const std::string& s) {
    check(sqlite3_bind_text(st_, i, s.c_str(), -1, SQLITE_TRANSIENT));
  }
  void bind(int i, std::int64_t v) { check(sqlite3_bind_int64(st_, i, v)); }
  void bind_null(int i) { check(sqlite3_bind_null(st_, i)); }
  void bind_number_or_null(int i, const std::optional<double>& v) {
    if (v && std::isfinite(*v))
      check(sqlite3_bind_double(st_, i, *v));
    else
      bind_null(i);
  }
  void bind_text_or_null(int i, const std::string& s) {
    if (s.empty())
      bind_null(i);
    else
      bind(i, s);
  }
  /// Steps once; true while rows come back.
  bool step() {
    const int rc = sqlite3_step(st_);
    if (rc == SQLITE_ROW) return true;
    if (rc == SQLITE_DONE) return false;
    throw ResultsDbError(std::string("results database: ") + sqlite3_errmsg(db_));
  }
  void reset() {
    sqlite3_reset(st_);
    sqlite3_clear_bindings(st_);
  }
  std::string text(int col) const {
    const auto* p = sqlite3_column_text(st_, col);
    return p ? reinterpret_cast<const char*>(p) : std::string();
  }
  std::optional<double> real(int col) const {
    if (sqlite3_column_type(st_, col) == SQLITE_NULL) return std::nullopt;
    return sqlite3_column_double(st_, col);
  }
  std::int64_t integer(int col) const { return sqlite3_column_int64(st_, col); }

 private:
  void check(int rc) const {
    if (rc != SQLITE_OK)
      throw ResultsDbError(std::string("results database: ") + sqlite3_errmsg(db_));
  }
  sqlite3* db_;
  sqlite3_stmt* st_ = nullptr;
};

/// Seeds are unsigned 64-bit; SQLite integers are signed. Seeds above 2^63 - 1 keep their bits.
std::int64_t seed_as_int64(std::uint64_t seed) { return static_cast<std::int64_t>(seed); }

/// The firmwares a rig reports in its info (the serial and firmware-sim rigs write what each
/// device's HELLO said, `table.firmware` and `imu.firmware`: "table_controller 1.2.0"), as one
/// version string: "table_controller 1.2.0 + imu_streamer 1.0.0"; empty for the sim rig.
std::string firmware_version(const record::RunRecord& rec) {
  if (!rec.rig.info) return {};
  std::string out;
  for (const char* key : {"table.firmware", "imu.firmware"}) {
    const auto it = rec.rig.info->find(key);
    if (it != rec.rig.info->end() && !it->second.empty())
      out += (out.empty() ? "" : " + ") + it->second;
  }
  return out;
}
}  // namespace

ResultsDb::ResultsDb(const std::filesystem::path& path, int busy_timeout_ms) : path_(path) {
  if (path.has_parent_path()) std::filesystem::create_directories(path.parent_path());
  if (sqlite3_open_v2(path.c_str(), &db_,
                      SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_FULLMUTEX,
                      nullptr) != SQLITE_OK) {
    const std::string msg = db_ ? sqlite3_errmsg(db_) : "out of memory";
    sqlite3_close(db_);
    db_ = nullptr;
    throw ResultsDbError("cannot open results database " + path.string() + ": " + msg);
  }
  sqlite3_busy_timeout(db_, busy_timeout_ms);
  try {
    // WAL: readers (rig history) do not block a running campaign, and a commit needs no fsync of
    // the main file (synchronous=NORMAL keeps the database consistent after a crash; at worst the
    // last runs are missing, and they are in their folders).
    exec("PRAGMA journal_mode=WAL;");
    exec("PRAGMA synchronous=NORMAL;");
    exec("PRAGMA foreign_keys=ON;");
    exec(kSchema);
    Statement meta(db_, "INSERT OR IGNORE INTO meta(key, value) VALUES ('schema_version', ?1)");
    meta.bind(1, std::to_string(kResultsDbSchemaVersion));
    meta.step();
    Statement version(db_, "SELECT value FROM meta WHERE key = 'schema_version'");
    if (version.step() && version.text(0) != std::to_string(kResultsDbSchemaVersion))
      throw ResultsDbError(path.string() + ": results database schema version " + version.text(0) +
                           ", this rig writes version " + std::to_string(kResultsDbSchemaVersion));
  } catch (...) {
    sqlite3_close(db_);
    db_ = nullptr;
    throw;
  }
}

ResultsDb::~ResultsDb() { sqlite3_close(db_); }

void ResultsDb::exec(const char* sql) const {
  char* err = nullptr;
  if (sqlite3_exec(db_, sql, nullptr, nullptr, &err) != SQLITE_OK) {
    const std::string msg = err ? err : "unknown error";
    sqlite3_free(err);
    throw ResultsDbError("results database " + path_.string() + ": " + msg);
  }
}

void ResultsDb::insert_run(const record::RunRecord& rec, const std::filesystem::path& dir) {
  const std::string& run_id = rec.run_id;
  if (run_id.empty()) throw ResultsDbError("a run record without a run id cannot be stored");
  exec("BEGIN IMMEDIATE");
  try {
    {
      Statement del(db_, "DELETE FROM metrics WHERE run_id = ?1");
      del.bind(1, run_id);
      del.step();
    }
    Statement run(
        db_,
        "INSERT OR REPLACE INTO runs(run_id, scenario, scenario_file, repetition, seed, rig, "
        "software_version, firmware_version, outcome, reason, started_utc, finished_utc, dir) "
        "VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13)");
    run.bind(1, run_id);
    run.bind(2, rec.scenario.name);
    run.bind(3, rec.scenario.file);
    run.bind(4, static_cast<std::int64_t>(rec.repetition));
    run.bind(5, seed_as_int64(rec.seed));
    run.bind(6, rec.rig.kind);
    run.bind(7, rec.software.version);
    run.bind_text_or_null(8, firmware_version(rec));
    run.bind(9, rec.outcome);
    run.bind(10, rec.reason);
    run.bind(11, rec.started_utc);
    run.bind(12, rec.finished_utc);
    run.bind(13, dir.string());
    run.step();
    Statement metric(
        db_,
        "INSERT INTO metrics(run_id, algorithm, metric, value, unit, min, max, verdict) "
        "VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8)");
    if (rec.algorithms) {
      for (const auto& [alg, a] : *rec.algorithms) {
        for (const auto& [name, m] : a.metrics) {
          metric.reset();
          metric.bind(1, run_id);
          metric.bind(2, alg);
          metric.bind(3, name);
          metric.bind_number_or_null(4, m.value);
          metric.bind(5, m.unit);
          metric.bind_number_or_null(6, m.min);
          metric.bind_number_or_null(7, m.max);
          metric.bind(8, std::string(scoring::to_string(m.verdict)));
          metric.step();
        }
      }
    }
    exec("COMMIT");
  } catch (...) {
    sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);
    throw;
  }
}

void ResultsDb::upsert_campaign(const record::CampaignManifest& m,
                                const std::filesystem::path& dir) {
  const std::string& id = m.campaign_id;
  if (id.empty()) throw ResultsDbError("a campaign without an id cannot be stored");
  exec("BEGIN IMMEDIATE");
  try {
    Statement c(
        db_,
        "INSERT OR REPLACE INTO campaigns(campaign_id, dir, state, rig, repetitions, shard_index, "
        "shard_count, started_utc, finished_utc) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9)");
    c.bind(1, id);
    c.bind(2, dir.string());
    c.bind(3, m.state);
    c.bind(4, m.rig);
    c.bind(5, static_cast<std::int64_t>(m.repetitions));
    if (m.shard) {
      c.bind(6, static_cast<std::int64_t>(m.shard->index));
      c.bind(7, static_cast<std::int64_t>(m.shard->count));
    } else {
      c.bind_null(6);
      c.bind_null(7);
    }
    c.bind(8, m.started_utc);
    c.bind(9, m.finished_utc.value_or(std::string()));
    c.step();
    Statement link(db_, "INSERT OR IGNORE INTO campaign_runs(campaign_id, run_id) VALUES (?1, ?2)");
    for (const auto& r : m.runs) {
      link.reset();
      link.bind(1, id);
      link.bind(2, r.run_id);
      link.step();
    }
    exec("COMMIT");
  } catch (...) {
    sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);
    throw;
  }
}

std::vector<HistoryPoint> ResultsDb::history(const HistoryQuery& q) const {
  // The most recent `last` runs (run ids sort by start time), returned oldest first.
  Statement st(db_, R"sql(
    SELECT * FROM (
      SELECT r.run_id, r.started_utc, r.scenario, r.software_version, IFNULL(r.firmware_version, ''),
             r.rig, r.seed, m.value, m.unit, m.verdict,
             IFNULL((SELECT cr.campaign_id FROM campaign_runs cr JOIN campaigns c USING (campaign_id)
                     WHERE cr.run_id = r.run_id ORDER BY c.started_utc DESC, c.campaign_id DESC LIMIT 1), '')
      FROM runs r JOIN metrics m ON m.run_id = r.run_id
      WHERE r.scenario = ?1 AND m.algorithm = ?2 AND m.metric = ?3 AND (?4 = '' OR r.rig = ?4)
      ORDER BY r.started_utc DESC, r.run_id DESC
      LIMIT ?5)
    ORDER BY 2 ASC, 1 ASC)sql");
  st.bind(1, q.scenario);
  st.bind(2, q.algorithm);
  st.bind(3, q.metric);
  st.bind(4, q.rig);
  st.bind(5, q.last == 0 ? std::numeric_limits<std::int64_t>::max()
                         : static_cast<std::int64_t>(q.last));
  std::vector<HistoryPoint> out;
  while (st.step()) {
    HistoryPoint p;
    p.run_id = st.text(0);
    p.started_utc = st.text(1);
    p.scenario = st.text(2);
    p.software_version = st.text(3);
    p.firmware_version = st.text(4);
    p.rig = st.text(5);
    p.seed = static_cast<std::uint64_t>(st.integer(6));
    p.value = st.real(7);
    p.unit = st.text(8);
    p.verdict = st.text(9);
    p.campaign_id = st.text(10);
    out.push_back(std::move(p));
  }
  return out;
}

std::size_t ResultsDb::run_count() const {
  Statement st(db_, "SELECT COUNT(*) FROM runs");
  st.step();
  return static_cast<std::size_t>(st.integer(0));
}

}  // namespace rig::results
