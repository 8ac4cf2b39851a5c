#include "rig/replay/log_reader.h"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>

namespace rig::replay {

namespace fs = std::filesystem;

namespace {

io::CsvError error_at(const std::string& source, std::size_t line, std::size_t column, std::string message) {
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

/// The columns a table needs, resolved once.
struct Columns {
  static constexpr std::size_t kMaxVectors = 3;  // gyroscope, accelerometer, magnetometer
  std::optional<std::size_t> time;
  std::array<std::array<std::size_t, 3>, kMaxVectors> vectors{};
  std::size_t count = 0;
  std::optional<std::array<std::size_t, 4>> quat;  // a reference orientation, w x y z
  void add(const std::array<std::size_t, 3>& v) { vectors.at(count++) = v; }
};
/// One row's readings, as read (before units and axes), and its reference quaternion when the
/// format has one (quat_ok: all four cells are numbers).
struct RowVectors : std::array<hikz::Vec3, Columns::kMaxVectors> {
  std::array<double, 4> quat{};
  bool quat_ok = false;
};

io::CsvResult<std::size_t> resolve(const io::CsvReader& t, const std::string& what, const std::string& column) {
  auto c = t.find_column(column);
  if (!c) {
    io::CsvError e = c.error();
    e.message = what + ": " + e.message;
    return e;
  }
  return c.value();
}

/// One row's cells as numbers; a missing or non-numeric cell is an error at its line and column.
struct RowReader {
  const io::CsvReader& table;
  const io::CsvRowView& row;
  io::CsvResult<double> cell(std::size_t col) const {
    if (col >= row.cells.size())
      return error_at(table.source(), row.line, col + 1,
                      "missing cell for " + table.column_name(col) + " (the row has " + std::to_string(row.cells.size()) +
                          " cell(s))");
    const auto v = io::parse_number(row.cells[col]);
    if (!v)
      return error_at(table.source(), row.line, col + 1,
                      io::quote_cell(row.cells[col]) + " in " + table.column_name(col) + " is not a number");
    return *v;
  }
};

/// A bad cell on a last line with no line end is the logger's cut (the row is dropped and
/// counted: no error); anywhere else it is the error.
std::optional<io::CsvError> truncated_or(io::CsvError e, const io::CsvRowView& row, RowCounts& counts) {
  if (row.terminated) return e;
  ++counts.dropped_truncated_last;
  return std::nullopt;
}

/// Walks the rows of a table: drops the first N, reads time and the vectors, applies the time
/// rules, and hands each kept row to `keep(t, vectors, counts)`, which returns false when the row's
/// readings do not convert to finite SI values.
template <typename Keep>
std::optional<io::CsvError> walk(io::CsvReader& table, const TimeSpec& time, const Columns& cols,
                                 const DropRows& drop, RowCounts& counts, Keep keep) {
  double prev_t = std::nan("");
  std::size_t prev_line = 0;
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
      return error_at(table.source(), row.line, bad_col + 1,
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
      return error_at(table.source(), row.line, cols.time ? time_col + 1 : 0,
                      fmt::format("time {} s {} the previous row's ({} s, line {}); set drop_rows.{}: true to drop "
                                  "such rows",
                                  t, repeated ? "repeats" : "is before", prev_t, prev_line,
                                  repeated ? "repeated_time" : "backwards_time"));
    }
    // A finite reading can still overflow when its unit is converted (1e308 g): refused, never
    // handed to the estimators as an infinity.
    if (!keep(t, vecs, counts))
      return error_at(table.source(), row.line, 0,
                      "a reading of this row is too large to convert to SI units (overflows to infinity)");
    prev_t = t;
    prev_line = row.line;
  }
  return table.error();
}

}  // namespace

io::CsvResult<ReplayLog> read_log(const LogFormat& f, const fs::path& imu_file, const std::optional<fs::path>& mag_file,
                                  double field_T) {
  ReplayLog out;
  auto table = open_table(imu_file, f.layout);
  if (!table) return table.error();
  io::CsvReader& t = table.value();
  Columns cols;
  if (!f.time.column.empty()) {
    auto c = resolve(t, "time", f.time.column);
    if (!c) return c.error();
    cols.time = c.value();
  }
  auto add_vector = [&](const std::string& what, const std::array<std::string, 3>& names,
                        Columns& into, const io::CsvReader& tab) -> std::optional<io::CsvError> {
    std::array<std::size_t, 3> idx{};
    for (std::size_t a = 0; a < 3; ++a) {
      auto c = resolve(tab, what, names[a]);
      if (!c) return c.error();
      idx[a] = c.value();
    }
    into.add(idx);
    return std::nullopt;
  };
  if (auto e = add_vector("gyroscope", f.gyro.columns, cols, t)) return *e;
  if (auto e = add_vector("accelerometer", f.accel.columns, cols, t)) return *e;
  const bool mag_here = f.mag.source == MagSource::kSameFile;
  if (mag_here)
    if (auto e = add_vector("magnetometer", f.mag.sensor.columns, cols, t)) return *e;
  if (f.reference.orientation_columns) {
    std::array<std::size_t, 4> idx{};
    for (std::size_t a = 0; a < 4; ++a) {
      auto c = resolve(t, "reference.orientation", (*f.reference.orientation_columns)[a]);
      if (!c) return c.error();
      idx[a] = c.value();
    }
    cols.quat = idx;
  }

  const double mag_scale = f.mag.sensor.scale_to_si * (f.mag.normalised ? field_T : 1.0);
  if (f.mag.source != MagSource::kNone && f.mag.normalised && !(field_T > 0.0))
    return error_at(imu_file.string(), 0, 0, "a normalised magnetometer needs the site's field intensity (WMM)");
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
  if (auto e = walk(t, f.time, cols, f.drop, out.imu_rows,
                    [&](double time_s, const RowVectors& v, RowCounts&) {
                      const hikz::Vec3 f_b = C_accel * v[1], omega_b = C_gyro * v[0];
                      if (!f_b.allFinite() || !omega_b.allFinite()) return false;
                      if (mag_here && !keep_mag(time_s, v[2], out.mag_rows)) return false;
                      out.imu.push_back({time_s, f_b, omega_b});
                      if (cols.quat) {
                        const hikz::Quat q(v.quat[0], v.quat[1], v.quat[2], v.quat[3]);
                        const double n = q.norm();
                        if (v.quat_ok && n >= 0.5 && n <= 1.5) {
                          const hikz::Quat u = q.normalized();
                          out.reference.push_back({time_s, f.reference.orientation_inverse ? u.conjugate() : u});
                        } else {
                          ++out.reference_rows_missing;
                        }
                      }
                      return true;
                    }))
    return *e;
  if (mag_here) out.mag_rows.read = out.imu.size();  // the kept IMU rows carry the readings

  if (f.mag.source == MagSource::kSecondFile) {
    if (!mag_file)
      return error_at(imu_file.string(), 0, 0,
                      "the format's magnetometer is in a second file: give it as a second --input");
    auto mt = open_table(*mag_file, f.mag.layout);
    if (!mt) return mt.error();
    Columns mc;
    if (!f.mag.time.column.empty()) {
      auto c = resolve(mt.value(), "magnetometer.time", f.mag.time.column);
      if (!c) return c.error();
      mc.time = c.value();
    }
    if (auto e = add_vector("magnetometer", f.mag.sensor.columns, mc, mt.value())) return *e;
    if (auto e = walk(mt.value(), f.mag.time, mc, f.drop, out.mag_rows,
                      [&](double time_s, const RowVectors& v, RowCounts& counts) {
                        return keep_mag(time_s, v[0], counts);
                      }))
      return *e;
  } else if (mag_file) {
    return error_at(mag_file->string(), 0, 0,
                    "a second --input was given but the format has no magnetometer in a second file "
                    "(magnetometer.file: second)");
  }
  if (out.imu.empty()) return error_at(imu_file.string(), 0, 0, "no IMU rows left to replay");
  return out;
}

}  // namespace rig::replay
