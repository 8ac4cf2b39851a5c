#include "rig/replay/log_reader.h"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "rig/record/run_record.h"

namespace rig::replay {

namespace fs = std::filesystem;

namespace {

io::CsvError error_at(const std::string& source, std::size_t line, std::size_t column,
                      std::string message) {
  return io::CsvError{io::ErrorKind::kInvalidInput, source, line, column, std::move(message)};
}

/// Opens a log for reading a row at a time: however long the log, one line is in memory.
io::CsvResult<io::CsvReader> open_table(const fs::path& file, const TableLayout& layout) {
  std::error_code ec;
  if (fs::exists(file, ec) && !fs::is_directory(file, ec) && !fs::is_regular_file(file, ec))
    return io::CsvError{io::ErrorKind::kSystemFailure, file.string(), 0, 0, "not a regular file"};
  io::CsvOptions opt;
  opt.delimiter = layout.delimiter;
  opt.skip_lines = static_cast<std::size_t>(layout.skip_lines);
  opt.header = layout.header == HeaderLine::kPresent  ? io::HeaderMode::kPresent
               : layout.header == HeaderLine::kAbsent ? io::HeaderMode::kAbsent
                                                      : io::HeaderMode::kAuto;
  return io::CsvReader::open(file, opt);
}

/// An axis the description leaves out: not read, 0.
constexpr std::size_t kNoColumn = std::numeric_limits<std::size_t>::max();

/// The columns a table needs, resolved once.
struct Columns {
  static constexpr std::size_t kMaxVectors = 3;  // gyroscope, accelerometer, magnetometer
  std::optional<std::size_t> time;
  std::array<std::array<std::size_t, 3>, kMaxVectors> vectors{};
  std::size_t count = 0;
  std::optional<std::array<std::size_t, 4>> quat;  // a reference orientation, w x y z
  void add(const std::array<std::size_t, 3>& v) { vectors.at(count++) = v; }
};

/// Resolves the columns a description names in one table, collecting every column the table
/// lacks (so that a file with a foreign header hears of all of them at once) and refusing a
/// column used for two readings.
class ColumnResolver {
 public:
  explicit ColumnResolver(const io::CsvReader& t) : t_(t) {}
  /// `what` names the reading in a message about a missing column, `used_as` in one about a
  /// column used twice (default: `what`).
  std::optional<std::size_t> one(const std::string& what, const std::string& name,
                                 const std::string& used_as = "") {
    auto c = t_.find_column(name);
    if (!c) {
      io::CsvError e = c.error();
      e.message = what + ": " + e.message;
      missing_.push_back(std::move(e));
      return std::nullopt;
    }
    used_.emplace_back(used_as.empty() ? what : used_as, c.value());
    return c.value();
  }
  /// A sensor's three columns; an axis without a name is kNoColumn (the description leaves it out).
  std::array<std::size_t, 3> vector(const std::string& what,
                                    const std::array<std::string, 3>& names) {
    std::array<std::size_t, 3> idx{kNoColumn, kNoColumn, kNoColumn};
    for (std::size_t a = 0; a < 3; ++a)
      if (!names[a].empty())
        idx[a] = one(what, names[a], what + " " + "xyz"[a]).value_or(kNoColumn);
    return idx;
  }
  /// The first problem, with every other missing column on a line of its own after it.
  std::optional<io::CsvError> error() const {
    if (!missing_.empty()) {
      io::CsvError e = missing_.front();
      for (std::size_t i = 1; i < missing_.size(); ++i) {
        e.message += '\n';
        e.message += missing_[i].to_string();
      }
      return e;
    }
    for (std::size_t i = 0; i < used_.size(); ++i) {
      for (std::size_t j = i + 1; j < used_.size(); ++j) {
        if (used_[i].second != used_[j].second) continue;
        std::string message = used_[i].first;
        message += " and ";
        message += used_[j].first;
        message += " are the same column (";
        message += t_.column_name(used_[i].second);
        message += ")";
        return io::CsvError{io::ErrorKind::kInvalidInput, t_.source(), t_.header_line(),
                            used_[i].second + 1, std::move(message)};
      }
    }
    return std::nullopt;
  }

 private:
  const io::CsvReader& t_;
  std::vector<io::CsvError> missing_;
  std::vector<std::pair<std::string, std::size_t>> used_;
};

/// A cell for a message: as written, or quoted and cut when it is long.
std::string cell_text(std::string_view cell) {
  return cell.size() <= 32 ? std::string(cell) : io::quote_cell(cell);
}

/// One row's readings, as read (before units and axes), and its reference quaternion when the
/// format has one (quat_ok: all four cells are numbers).
struct RowVectors : std::array<hikz::Vec3, Columns::kMaxVectors> {
  std::array<double, 4> quat{};
  bool quat_ok = false;
};

/// One row's cells as numbers; a missing or non-numeric cell is an error at its line and column.
struct RowReader {
  const io::CsvReader& table;
  const io::CsvRowView& row;
  io::CsvResult<double> cell(std::size_t col) const {
    if (col >= row.cells.size())
      return error_at(table.source(), row.line, col + 1,
                      "missing cell for " + table.column_name(col) + " (the row has " +
                          std::to_string(row.cells.size()) + " cell(s))");
    const auto v = io::parse_number(row.cells[col]);
    if (!v)
      return error_at(
          table.source(), row.line, col + 1,
          io::quote_cell(row.cells[col]) + " in " + table.column_name(col) + " is not a number");
    return *v;
  }
};

/// A bad cell on a last line with no line end is the logger's cut (the row is dropped and
/// counted: no error); anywhere else it is the error.
std::optional<io::CsvError> truncated_or(io::CsvError e, const io::CsvRowView& row,
                                         RowCounts& counts) {
  if (row.terminated) return e;
  ++counts.dropped_truncated_last;
  return std::nullopt;
}

/// Walks the rows of a table: drops the first N, reads time and the vectors, applies the time
/// rules, and hands each kept row to `keep(t, vectors, counts, line)`, which returns false when the
/// row's readings do not convert to finite SI values.
template <typename Keep>
std::optional<io::CsvError> walk(io::CsvReader& table, const TimeSpec& time, const Columns& cols,
                                 const DropRows& drop, RowCounts& counts, Keep keep) {
  double prev_t = std::nan("");
  std::size_t prev_line = 0;
  std::string prev_cell;  // the previous kept row's time, as written
  std::size_t index = 0;
  io::CsvRowView row;
  RowVectors vecs;
  while (table.next(row)) {
    ++counts.read;
    const std::size_t k = index++;
    if (k < static_cast<std::size_t>(drop.first)) {
      ++counts.dropped_first;
      continue;
    }
    // The last line of a log whose writer stopped mid-line: no line end and short of a whole
    // row's cells, or a cell cut inside a number. Dropped and counted; a short row anywhere
    // else, or a short last row that was written whole, is an error below.
    const bool cut_off = !row.terminated && row.cells.size() < table.first_row_width();
    if (cut_off) {
      ++counts.dropped_truncated_last;
      break;
    }
    RowReader rr{table, row};
    double t = 0.0;
    std::size_t time_col = 0;
    if (cols.time) {
      time_col = *cols.time;
      auto v = rr.cell(time_col);
      if (!v) return truncated_or(v.error(), row, counts);
      t = v.value() * time.scale_to_s;
    } else {
      t = static_cast<double>(k) / time.rate_hz;
    }
    bool finite = std::isfinite(t);
    std::size_t bad_col = time_col;
    for (std::size_t i = 0; i < cols.count; ++i) {
      for (int a = 0; a < 3; ++a) {
        const std::size_t c = cols.vectors[i][static_cast<std::size_t>(a)];
        if (c == kNoColumn) {
          vecs[i][a] = 0.0;
          continue;
        }
        auto v = rr.cell(c);
        if (!v) return truncated_or(v.error(), row, counts);
        vecs[i][a] = v.value();
        if (finite && !std::isfinite(v.value())) {
          finite = false;
          bad_col = c;
        }
      }
    }
    if (cols.quat) {
      // A reference cell that does not read is a dropout of the reference, not a bad IMU row.
      vecs.quat_ok = true;
      for (std::size_t a = 0; a < 4; ++a) {
        const std::size_t c = (*cols.quat)[a];
        const auto v = c < row.cells.size() ? io::parse_number(row.cells[c]) : std::nullopt;
        vecs.quat_ok = vecs.quat_ok && v && std::isfinite(*v);
        vecs.quat[a] = v ? *v : 0.0;
      }
    }
    if (!finite) {
      if (drop.non_finite) {
        ++counts.dropped_non_finite;
        continue;
      }
      return error_at(
          table.source(), row.line, bad_col + 1,
          io::quote_cell(row.cells[bad_col]) + " in " + table.column_name(bad_col) +
              " is not a finite number (set drop_rows.non_finite: true to drop such rows)");
    }
    if (!std::isnan(prev_t) && t <= prev_t) {
      const bool repeated = t == prev_t;
      if (repeated && drop.repeated_time) {
        ++counts.dropped_repeated_time;
        continue;
      }
      if (!repeated && drop.backwards_time) {
        ++counts.dropped_backwards_time;
        continue;
      }
      const std::string now = cols.time ? cell_text(row.cells[time_col]) : fmt::format("{} s", t);
      return error_at(
          table.source(), row.line, cols.time ? time_col + 1 : 0,
          fmt::format(
              "time {} does not increase (previous {} on line {}): it {} the previous row's; set "
              "drop_rows.{}: true in a format file to drop such rows",
              now, prev_cell, prev_line, repeated ? "repeats" : "is before",
              repeated ? "repeated_time" : "backwards_time"));
    }
    // A finite reading can still overflow when its unit is converted (1e308 g): refused, never
    // handed to the estimators as an infinity.
    if (!keep(t, vecs, counts, row.line))
      return error_at(
          table.source(), row.line, 0,
          "a reading of this row is too large to convert to SI units (overflows to infinity)");
    prev_t = t;
    prev_line = row.line;
    if (cols.time)
      prev_cell = cell_text(row.cells[time_col]);
    else
      prev_cell = fmt::format("{} s", t);
  }
  return table.error();
}

}  // namespace

io::CsvResult<ReplayLog> read_log(const LogFormat& f, const fs::path& imu_file,
                                  const std::optional<fs::path>& mag_file, double field_T,
                                  const LogParts& parts) {
  ReplayLog out;
  const bool want_gyro = parts.gyroscope && f.gyro.present();
  const bool want_accel = parts.accelerometer && f.accel.present();
  const bool want_imu = want_gyro || want_accel;
  const bool want_mag = parts.magnetometer && f.mag.source != MagSource::kNone;
  const bool mag_here = want_mag && f.mag.source == MagSource::kSameFile;
  if (!want_imu && !want_mag)
    return error_at(imu_file.string(), 0, 0,
                    "the log's description names none of the sensors to read");
  if (mag_file && f.mag.source != MagSource::kSecondFile)
    return error_at(mag_file->string(), 0, 0,
                    "a second input was given but the format has no magnetometer in a second file "
                    "(magnetometer.file: second)");
  if (want_mag && f.mag.source == MagSource::kSecondFile && !mag_file)
    return error_at(
        imu_file.string(), 0, 0,
        "the format's magnetometer is in a second file (magnetometer.file: second): give that file "
        "as the second input, after this one");
  if (want_mag && f.mag.normalised && !(field_T > 0.0))
    return error_at(imu_file.string(), 0, 0,
                    "a normalised magnetometer needs the site's field intensity (WMM)");

  const double mag_scale = f.mag.sensor.scale_to_si * (f.mag.normalised ? field_T : 1.0);
  const hikz::Mat3 C_gyro = f.C_bs * f.gyro.C_sensor_raw * f.gyro.scale_to_si;
  const hikz::Mat3 C_accel = f.C_bs * f.accel.C_sensor_raw * f.accel.scale_to_si;
  const hikz::Mat3 C_mag = f.C_bs * f.mag.sensor.C_sensor_raw * mag_scale;
  hikz::Vec3 last_mag_raw = hikz::Vec3::Constant(std::nan(""));
  auto keep_mag = [&](double time_s, const hikz::Vec3& raw, RowCounts& counts) {
    if (f.mag.only_changed_values && raw == last_mag_raw) {
      ++counts.dropped_unchanged;
      return true;
    }
    const hikz::Vec3 m_b = C_mag * raw;
    if (!m_b.allFinite()) return false;
    last_mag_raw = raw;
    out.mag.push_back({time_s, m_b});
    return true;
  };
  static const std::array<std::string, 3> kNone = {"", "", ""};

  if (want_imu || mag_here) {
    auto table = open_table(imu_file, f.layout);
    if (!table) return table.error();
    io::CsvReader& t = table.value();
    // Columns in the order gyroscope, accelerometer, magnetometer (a sensor not read: no columns).
    Columns cols;
    ColumnResolver resolve(t);
    if (!f.time.column.empty()) cols.time = resolve.one("time", f.time.column);
    cols.add(resolve.vector("gyroscope", want_gyro ? f.gyro.columns : kNone));
    cols.add(resolve.vector("accelerometer", want_accel ? f.accel.columns : kNone));
    cols.add(resolve.vector("magnetometer", mag_here ? f.mag.sensor.columns : kNone));
    if (want_imu && parts.reference && f.reference.orientation_columns) {
      std::array<std::size_t, 4> idx{};
      for (std::size_t a = 0; a < 4; ++a)
        idx[a] =
            resolve.one("reference.orientation", (*f.reference.orientation_columns)[a]).value_or(0);
      cols.quat = idx;
    }
    if (auto e = resolve.error()) return *e;
    out.imu_time_column = cols.time ? *cols.time + 1 : 0;
    if (auto e = walk(t, f.time, cols, f.drop, want_imu ? out.imu_rows : out.mag_rows,
                      [&](double time_s, const RowVectors& v, RowCounts& counts, std::size_t line) {
                        if (!want_imu) return keep_mag(time_s, v[2], counts);
                        const hikz::Vec3 f_b = C_accel * v[1], omega_b = C_gyro * v[0];
                        if (!f_b.allFinite() || !omega_b.allFinite()) return false;
                        if (mag_here && !keep_mag(time_s, v[2], out.mag_rows)) return false;
                        out.imu.push_back({time_s, f_b, omega_b});
                        out.imu_line.push_back(line);
                        if (cols.quat) {
                          const hikz::Quat q(v.quat[0], v.quat[1], v.quat[2], v.quat[3]);
                          const double n = q.norm();
                          if (v.quat_ok && n >= 0.5 && n <= 1.5) {
                            const hikz::Quat u = q.normalized();
                            out.reference.push_back(
                                {time_s, f.reference.orientation_inverse ? u.conjugate() : u});
                          } else {
                            ++out.reference_rows_missing;
                          }
                        }
                        return true;
                      }))
      return *e;
    if (want_imu && mag_here)
      out.mag_rows.read = out.imu.size();  // the kept IMU rows carry the readings
    if (want_imu && out.imu.empty())
      return error_at(
          imu_file.string(), 0, 0,
          "no IMU rows left to read (the file has no data rows, or every one was dropped)");
  }

  if (want_mag && f.mag.source == MagSource::kSecondFile) {
    auto mt = open_table(*mag_file, f.mag.layout);
    if (!mt) return mt.error();
    Columns mc;
    ColumnResolver resolve(mt.value());
    if (!f.mag.time.column.empty()) mc.time = resolve.one("magnetometer.time", f.mag.time.column);
    mc.add(resolve.vector("magnetometer", f.mag.sensor.columns));
    if (auto e = resolve.error()) return *e;
    if (auto e = walk(mt.value(), f.mag.time, mc, f.drop, out.mag_rows,
                      [&](double time_s, const RowVectors& v, RowCounts& counts, std::size_t) {
                        return keep_mag(time_s, v[0], counts);
                      }))
      return *e;
  }
  return out;
}

ReplaySource rig_run_source(const fs::path& given) {
  std::error_code ec;
  const fs::path folder = fs::is_directory(given, ec) ? given : given.parent_path();
  ReplaySource src;
  src.format = rig_run_format();
  src.input = fs::is_directory(given, ec) ? folder / "imu.csv" : given;
  if (!fs::is_regular_file(src.input, ec))
    throw std::runtime_error(src.input.string() +
                             ": no such file (a rig run folder holds imu.csv)");
  const fs::path mag = folder / "mag.csv";
  if (fs::is_regular_file(mag, ec))
    src.mag_input = mag;
  else
    src.format.mag.source = MagSource::kNone;
  const fs::path record_file = folder / "record.json";
  if (!fs::is_regular_file(record_file, ec)) return src;
  record::RunRecord rec;
  try {
    rec = record::read_run_record(record_file);
  } catch (const record::RecordError& e) {
    throw std::runtime_error(e.what());
  }
  if (rec.recording)
    src.rest = hikz::TimeInterval{rec.recording->rest_begin_s, rec.recording->rest_end_s};
  if (rec.site) {
    env::Site site;
    site.name = rec.site->name;
    site.latitude_deg = rec.site->latitude_deg;
    site.longitude_deg = rec.site->longitude_deg;
    site.height_m = rec.site->height_m;
    site.decimal_year = rec.site->decimal_year;
    src.site = site;
  }
  src.origin = "rig run record";
  return src;
}

}  // namespace rig::replay
