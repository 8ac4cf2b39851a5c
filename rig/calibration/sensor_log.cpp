#include "rig/calibration/sensor_log.h"

#include <array>
#include <cmath>
#include <initializer_list>
#include <utility>
#include <numbers>
#include <sstream>
#include "hikz/units.h"

namespace rig::calibration {
namespace {

constexpr double kStandardGravity = 9.80665;  // m/s^2 per g
using hikz::kRadPerDeg;

io::CsvError input_error(std::string source, std::string message, std::size_t line = 0, std::size_t column = 0) {
  return io::CsvError{io::ErrorKind::kInvalidInput, std::move(source), line, column, std::move(message)};
}

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t");
  if (b == std::string::npos) return "";
  return s.substr(b, s.find_last_not_of(" \t") - b + 1);
}

/// Aliases of the column keys: ax -> fx, gx -> wx.
std::string canonical_key(const std::string& key) {
  if (key.size() == 2 && key[0] == 'a' && key[1] >= 'x' && key[1] <= 'z') return std::string("f") + key[1];
  if (key.size() == 2 && key[0] == 'g' && key[1] >= 'x' && key[1] <= 'z') return std::string("w") + key[1];
  return key;
}

const std::array<const char*, 10> kKeys = {"t", "fx", "fy", "fz", "wx", "wy", "wz", "mx", "my", "mz"};

io::CsvResult<double> unit_scale(const std::string& what, const std::string& unit,
                                 std::initializer_list<std::pair<const char*, double>> table) {
  std::string names;
  for (const auto& [name, scale] : table) {
    if (unit == name) return scale;
    names += (names.empty() ? "" : ", ") + std::string(name);
  }
  return input_error("--" + what + "-unit", "unknown unit '" + unit + "' (known: " + names + ")");
}

}  // namespace

io::CsvResult<std::map<std::string, ColumnRef>> parse_column_mapping(const std::string& text) {
  std::map<std::string, ColumnRef> out;
  std::stringstream ss(text);
  for (std::string item; std::getline(ss, item, ',');) {
    item = trim(item);
    const auto eq = item.find('=');
    if (eq == std::string::npos)
      return input_error("--columns", "'" + item + "' is not KEY=COLUMN (e.g. t=time_s or fx=-2)");
    const std::string key = canonical_key(trim(item.substr(0, eq)));
    std::string column = trim(item.substr(eq + 1));
    bool known = false;
    for (const char* k : kKeys) known |= key == k;
    if (!known)
      return input_error("--columns", "unknown key '" + trim(item.substr(0, eq)) +
                                          "' (keys: t, fx fy fz or ax ay az, wx wy wz or gx gy gz, mx my mz)");
    if (out.count(key)) return input_error("--columns", "key '" + key + "' given twice");
    ColumnRef ref;
    if (!column.empty() && column.front() == '-') {
      ref.sign = -1.0;
      column = trim(column.substr(1));
    }
    if (column.empty()) return input_error("--columns", "key '" + key + "' has no column");
    ref.column = column;
    out[key] = ref;
  }
  if (out.empty()) return input_error("--columns", "no columns given");
  if (!out.count("t")) return input_error("--columns", "no time column: give t=NAME or t=INDEX");
  for (const char* triad : {"f", "w", "m"}) {
    int n = 0;
    for (const char* axis : {"x", "y", "z"}) n += static_cast<int>(out.count(std::string(triad) + axis));
    if (n != 0 && n != 3)
      return input_error("--columns", std::string("give all three of ") + triad + "x, " + triad + "y, " + triad +
                                          "z or none");
  }
  return out;
}

io::CsvResult<double> time_unit_scale(const std::string& u) {
  return unit_scale("time", u, {{"s", 1.0}, {"ms", 1e-3}, {"us", 1e-6}, {"ns", 1e-9}});
}
io::CsvResult<double> accel_unit_scale(const std::string& u) {
  return unit_scale("accel", u, {{"m/s^2", 1.0}, {"mps2", 1.0}, {"g", kStandardGravity}, {"mg", 1e-3 * kStandardGravity}});
}
io::CsvResult<double> gyro_unit_scale(const std::string& u) {
  return unit_scale("gyro", u, {{"rad/s", 1.0}, {"radps", 1.0}, {"deg/s", kRadPerDeg}, {"dps", kRadPerDeg}});
}
io::CsvResult<double> mag_unit_scale(const std::string& u) {
  return unit_scale("mag", u,
                    {{"T", 1.0}, {"mT", 1e-3}, {"uT", 1e-6}, {"nT", 1e-9}, {"G", 1e-4}, {"gauss", 1e-4}, {"mG", 1e-7}});
}

io::CsvResult<SensorLog> read_sensor_log(const std::filesystem::path& path, LogContent content,
                                         const LogFormat& format) {
  SensorLog log;
  std::filesystem::path file = path;
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    file = path / (content == LogContent::kImu ? "imu.csv" : "mag.csv");
    if (!std::filesystem::exists(file, ec))
      return input_error(path.string(), "is a folder without " + file.filename().string() +
                                            " (a run folder holds imu.csv and mag.csv)");
    if (std::filesystem::exists(path / "record.json", ec)) log.run_record = path / "record.json";
  }
  auto table_or = io::read_csv(file, {format.delimiter, io::HeaderMode::kAuto});
  if (!table_or) return table_or.error();
  const io::CsvTable& table = table_or.value();
  log.source = table.source();

  // Which column each key is read from: the mapping, or our own header names.
  std::map<std::string, ColumnRef> columns = format.columns;
  const char* triad = content == LogContent::kImu ? "fw" : "m";
  if (columns.empty()) {
    columns["t"] = {"t", 1.0};
    for (const char* k : kKeys)
      if (std::string(k).size() == 2 && std::string(triad).find(k[0]) != std::string::npos) columns[k] = {k, 1.0};
  }
  for (const char* k : kKeys) {
    const std::string key = k;
    if (key != "t" && std::string(triad).find(key[0]) == std::string::npos) continue;
    if (!columns.count(key))
      return input_error(log.source, "--columns maps no '" + key + "' column, which the " +
                                         (content == LogContent::kImu ? "accelerometer/gyroscope" : "magnetometer") +
                                         " calibration needs");
  }
  std::map<std::string, std::vector<double>> values;
  for (const auto& [key, ref] : columns) {
    if (key != "t" && std::string(triad).find(key[0]) == std::string::npos) continue;
    const auto col = table.find_column(ref.column);
    if (!col) {
      io::CsvError e = col.error();
      if (format.columns.empty())
        e.message += content == LogContent::kImu ? " (our imu.csv header is t,fx,fy,fz,wx,wy,wz; map other files with --columns)"
                                                 : " (our mag.csv header is t,mx,my,mz; map other files with --columns)";
      return e;
    }
    auto v = table.numeric_column(col.value());
    if (!v) return v.error();
    const double unit = key == "t"       ? format.time_scale_s
                        : key[0] == 'f'  ? format.accel_scale_mps2
                        : key[0] == 'w'  ? format.gyro_scale_radps
                                         : format.mag_scale_T;
    for (std::size_t i = 0; i < v.value().size(); ++i) {
      double& x = v.value()[i];
      x *= ref.sign * unit;
      // A finite cell can overflow in its unit's conversion (1e308 g): an error, not an infinity.
      if (!std::isfinite(x))
        return input_error(log.source, io::quote_cell(table.cell(i, col.value())) + " in " + table.column_name(col.value()) +
                                           " is too large to convert to SI units",
                           table.line(i), col.value() + 1);
    }
    values[key] = std::move(v).value();
    if (key == "t") {
      const auto& t = values[key];
      for (std::size_t i = 1; i < t.size(); ++i)
        if (!(t[i] > t[i - 1]))
          return input_error(log.source,
                             "time " + std::string(table.cell(i, col.value())) + " does not increase (previous " +
                                 std::string(table.cell(i - 1, col.value())) + " on line " +
                                 std::to_string(table.line(i - 1)) + ")",
                             table.line(i), col.value() + 1);
    }
  }
  const std::vector<double>& t = values["t"];
  if (t.size() < 2) return input_error(log.source, "has " + std::to_string(t.size()) + " data row(s); a calibration needs a log");
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (content == LogContent::kImu) {
      log.imu.push_back({t[i], {values["fx"][i], values["fy"][i], values["fz"][i]},
                         {values["wx"][i], values["wy"][i], values["wz"][i]}});
    } else {
      log.mag.push_back({t[i], {values["mx"][i], values["my"][i], values["mz"][i]}});
    }
  }
  return log;
}

}  // namespace rig::calibration
