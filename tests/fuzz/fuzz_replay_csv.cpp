// The replay log reader (rig/replay/log_reader.h) and the CSV table under it (rig/io/csv_table.h)
// on any file content, read with one of five formats picked by the first byte: the two shipped
// formats (scenarios/formats/), the built-in rig-run format, and two written here that exercise
// what those leave out (whitespace tables without a header or time column, skipped preamble lines,
// dropped rows; a semicolon table in milliseconds with a normalised magnetometer). For the
// two-file formats the bytes after the first NUL are the magnetometer file.
// Properties: a log that reads has IMU samples with finite SI values and strictly increasing
// times, and every row is either kept or counted as dropped; an error names the file and a line
// that exists in it; the table's rows keep increasing line numbers, and a column lookup or
// conversion never fails other than with an error naming its place.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "rig/io/csv_table.h"
#include "rig/replay/log_format.h"
#include "rig/replay/log_reader.h"
#include "tests/fuzz/fuzz_check.h"
#include "tests/fuzz/fuzz_temp_file.h"

namespace {

using rig::replay::LogFormat;

std::vector<LogFormat> g_formats;
std::filesystem::path g_imu, g_mag;

LogFormat load_shipped(const std::string& name) {
  const auto r =
      rig::replay::load_log_format_file(std::string(RIG_SOURCE_DIR) + "/scenarios/formats/" + name);
  RIG_FUZZ_CHECK(r.ok());
  return r.value();
}

LogFormat whitespace_format() {
  LogFormat f;
  f.name = "fuzz-whitespace";
  f.layout.delimiter = ' ';
  f.layout.skip_lines = 2;
  f.layout.header = rig::replay::HeaderLine::kAbsent;
  f.time.rate_hz = 100.0;
  f.gyro.columns = {"1", "2", "3"};
  f.gyro.scale_to_si = 3.14159265358979323846 / 180.0;
  f.accel.columns = {"4", "5", "6"};
  f.accel.scale_to_si = rig::replay::kStandardGravity;
  f.accel.C_sensor_raw = -hikz::Mat3::Identity();
  f.drop = {3, true, true, true};
  return f;
}

LogFormat semicolon_format() {
  LogFormat f;
  f.name = "fuzz-semicolon";
  f.layout.delimiter = ';';
  f.time.column = "t_ms";
  f.time.scale_to_s = 1e-3;
  f.gyro.columns = {"gx", "gy", "gz"};
  f.accel.columns = {"ax", "ay", "az"};
  f.mag.source = rig::replay::MagSource::kSameFile;
  f.mag.sensor.columns = {"8", "9", "10"};
  f.mag.normalised = true;
  f.mag.only_changed_values = true;
  f.drop.backwards_time = true;
  return f;
}

std::size_t line_count(std::string_view s) {
  return static_cast<std::size_t>(std::count(s.begin(), s.end(), '\n')) + 1;
}

void check_table(std::string_view text) {
  for (const char delimiter : {',', ' '}) {
    const auto t = rig::io::parse_csv(text, "fuzz.csv", {delimiter, rig::io::HeaderMode::kAuto});
    RIG_FUZZ_CHECK(t.ok());  // a table of text always parses; the cells are judged when read
    const auto& table = t.value();
    std::size_t prev = table.header_line();
    std::size_t width = table.header().size();
    for (std::size_t r = 0; r < table.row_count(); ++r) {
      RIG_FUZZ_CHECK(table.line(r) > prev && table.line(r) <= line_count(text));
      prev = table.line(r);
      width = std::max(width, table.width(r));
    }
    for (std::size_t c = 0; c < std::min<std::size_t>(width, 8); ++c) {
      const auto col = table.find_column(std::to_string(c + 1));
      RIG_FUZZ_CHECK(col.ok() && col.value() < width);
      const auto v = table.numeric_column(c);
      if (v) {
        RIG_FUZZ_CHECK(v.value().size() == table.row_count());
        for (double x : v.value()) RIG_FUZZ_CHECK(std::isfinite(x));
      } else {
        RIG_FUZZ_CHECK(v.error().line >= 1 && v.error().line <= line_count(text) &&
                       v.error().column == c + 1);
      }
    }
    for (const auto& h : table.header()) RIG_FUZZ_CHECK(table.find_column(h).ok());
    // The compact table holds exactly what the streaming reader hands out, cell for cell.
    auto reader =
        rig::io::CsvReader::over_text(text, "fuzz.csv", {delimiter, rig::io::HeaderMode::kAuto});
    RIG_FUZZ_CHECK(reader.header() == table.header() &&
                   reader.header_line() == table.header_line());
    rig::io::CsvRowView row;
    std::size_t r = 0;
    while (reader.next(row)) {
      RIG_FUZZ_CHECK(r < table.row_count() && row.line == table.line(r) &&
                     row.cells.size() == table.width(r));
      for (std::size_t c = 0; c < row.cells.size(); ++c)
        RIG_FUZZ_CHECK(row.cells[c] == table.cell(r, c));
      ++r;
    }
    RIG_FUZZ_CHECK(r == table.row_count() && !reader.error());
  }
}

}  // namespace

RIG_FUZZ_INIT(replay_csv) {
  g_formats = {load_shipped("xio_fusion_sensor_data.yaml"),
               load_shipped("mpu6050_static_10min.yaml"), rig::replay::rig_run_format(),
               whitespace_format(), semicolon_format()};
  g_imu = rig_fuzz::temp_path("imu.csv");
  g_mag = rig_fuzz::temp_path("mag.csv");
  return 0;
}

RIG_FUZZ_TARGET(replay_csv) {
  if (size == 0) return 0;
  const LogFormat& f = g_formats[data[0] % g_formats.size()];
  const std::string_view rest(reinterpret_cast<const char*>(data) + 1, size - 1);
  const std::size_t nul = rest.find('\0');
  const std::string_view imu_text = rest.substr(0, nul);
  const std::string_view mag_text = nul == std::string_view::npos ? rest : rest.substr(nul + 1);
  rig_fuzz::write_file(g_imu, imu_text);
  const bool two_files = f.mag.source == rig::replay::MagSource::kSecondFile;
  if (two_files) rig_fuzz::write_file(g_mag, mag_text);
  const auto log =
      rig::replay::read_log(f, g_imu, two_files ? std::optional(g_mag) : std::nullopt, 50e-6);
  if (!log) {
    const auto& e = log.error();
    RIG_FUZZ_CHECK(!e.message.empty());
    RIG_FUZZ_CHECK(e.source == g_imu.string() || e.source == g_mag.string());
    RIG_FUZZ_CHECK(e.line <= line_count(e.source == g_imu.string() ? imu_text : mag_text));
  } else {
    const auto& l = log.value();
    RIG_FUZZ_CHECK(!l.imu.empty());
    RIG_FUZZ_CHECK(l.imu_rows.read == l.imu.size() + l.imu_rows.dropped());
    for (std::size_t i = 0; i < l.imu.size(); ++i) {
      const auto& s = l.imu[i];
      RIG_FUZZ_CHECK(std::isfinite(s.t_s) && s.specific_force_b.allFinite() &&
                     s.omega_b.allFinite());
      if (i > 0) RIG_FUZZ_CHECK(s.t_s > l.imu[i - 1].t_s);
    }
    for (std::size_t i = 0; i < l.mag.size(); ++i) {
      RIG_FUZZ_CHECK(std::isfinite(l.mag[i].t_s) && l.mag[i].m_b.allFinite());
      if (i > 0) RIG_FUZZ_CHECK(l.mag[i].t_s > l.mag[i - 1].t_s);
    }
  }
  check_table(imu_text);
  return 0;
}
