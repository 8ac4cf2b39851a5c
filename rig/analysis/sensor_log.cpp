#include "rig/analysis/sensor_log.h"

#include <array>
#include <map>
#include <sstream>
#include <stdexcept>
#include <utility>

namespace rig::analysis {
namespace {

namespace fs = std::filesystem;
using replay::Quantity;

io::CsvError input_error(std::string source, std::string message, std::size_t line = 0,
                         std::size_t column = 0) {
  return io::CsvError{io::ErrorKind::kInvalidInput, std::move(source), line, column,
                      std::move(message)};
}

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t");
  if (b == std::string::npos) return "";
  return s.substr(b, s.find_last_not_of(" \t") - b + 1);
}

/// Aliases of the column keys: ax -> fx, gx -> wx.
std::string canonical_key(const std::string& key) {
  if (key.size() == 2 && key[0] == 'a' && key[1] >= 'x' && key[1] <= 'z')
    return std::string("f") + key[1];
  if (key.size() == 2 && key[0] == 'g' && key[1] >= 'x' && key[1] <= 'z')
    return std::string("w") + key[1];
  return key;
}

const std::array<const char*, 10> kKeys = {"t",  "fx", "fy", "fz", "wx",
                                           "wy", "wz", "mx", "my", "mz"};

/// One mapped column: a header name or 1-based index, and the sign it is read with.
struct ColumnRef {
  std::string column;
  double sign = 1.0;
};

/// "t=time_s,fx=-2,..." as key -> column. Errors name the item.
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
      return input_error("--columns",
                         "unknown key '" + trim(item.substr(0, eq)) +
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
    for (const char* axis : {"x", "y", "z"})
      n += static_cast<int>(out.count(std::string(triad) + axis));
    if (n != 0 && n != 3)
      return input_error("--columns", std::string("give all three of ") + triad + "x, " + triad +
                                          "y, " + triad + "z or none");
  }
  return out;
}

/// A unit option through the one unit table.
io::CsvResult<double> unit_option(const char* what, Quantity q, const std::string& unit) {
  if (const auto s = replay::unit_to_si(q, unit)) return *s;
  return input_error(std::string("--") + what + "-unit",
                     "unknown unit '" + unit + "' (known: " + replay::unit_list(q) + ")");
}

/// The triad `prefix` (f, w, m) of the mapping into a sensor: its columns and each axis' sign.
void set_triad(const std::map<std::string, ColumnRef>& columns, char prefix, double scale,
               replay::SensorSpec& s) {
  s.scale_to_si = scale;
  s.C_sensor_raw = hikz::Mat3::Identity();
  for (int a = 0; a < 3; ++a) {
    const auto it = columns.find(std::string(1, prefix) + "xyz"[a]);
    if (it == columns.end()) {
      s.columns = {"", "", ""};
      return;
    }
    s.columns[static_cast<std::size_t>(a)] = it->second.column;
    s.C_sensor_raw(a, a) = it->second.sign;
  }
}

}  // namespace

io::CsvResult<replay::LogFormat> columns_format(const ColumnShorthand& sh, LogContent content) {
  std::map<std::string, ColumnRef> columns;
  if (!sh.columns.empty()) {
    auto parsed = parse_column_mapping(sh.columns);
    if (!parsed) return parsed.error();
    columns = std::move(parsed).value();
  } else {
    // Our own headers: imu.csv t,fx,fy,fz,wx,wy,wz or mag.csv t,mx,my,mz.
    const std::string triads = content == LogContent::kImu ? "fw" : "m";
    for (const char* k : kKeys)
      if (std::string(k) == "t" || triads.find(k[0]) != std::string::npos) columns[k] = {k, 1.0};
  }
  const auto time = unit_option("time", Quantity::kTime, sh.time_unit);
  if (!time) return time.error();
  const auto accel = unit_option("accel", Quantity::kSpecificForce, sh.accel_unit);
  if (!accel) return accel.error();
  const auto gyro = unit_option("gyro", Quantity::kAngularRate, sh.gyro_unit);
  if (!gyro) return gyro.error();
  const auto mag = unit_option("mag", Quantity::kMagneticField, sh.mag_unit);
  if (!mag) return mag.error();
  const auto delimiter = replay::delimiter_named(sh.delimiter);
  if (!delimiter)
    return input_error("--delimiter", "must be " + std::string(replay::kDelimiterNames) +
                                          ", got '" + sh.delimiter + "'");

  replay::LogFormat f;
  f.name = sh.columns.empty() ? (content == LogContent::kImu ? "rig-imu-csv" : "rig-mag-csv")
                              : "--columns";
  f.description =
      sh.columns.empty()
          ? "our own " + std::string(content == LogContent::kImu ? "imu.csv" : "mag.csv")
          : "--columns " + sh.columns;
  f.layout.delimiter = *delimiter;
  if (columns.at("t").sign < 0.0)
    return input_error("--columns", "the time column 't' cannot be negated");
  f.time.column = columns.at("t").column;
  f.time.scale_to_s = time.value();
  set_triad(columns, 'f', accel.value(), f.accel);
  set_triad(columns, 'w', gyro.value(), f.gyro);
  set_triad(columns, 'm', mag.value(), f.mag.sensor);
  if (f.mag.sensor.present()) f.mag.source = replay::MagSource::kSameFile;
  return f;
}

io::CsvResult<replay::ReplaySource> sensor_source(const std::vector<fs::path>& files,
                                                  LogContent content,
                                                  const replay::LogFormat& description) {
  if (files.empty()) return input_error("", "no log given");
  std::error_code ec;
  if (fs::is_directory(files[0], ec)) {
    const fs::path& folder = files[0];
    if (!description.file.empty())
      return input_error(description.file, "describes a foreign log, but " + folder.string() +
                                               " is a rig run folder (read it without --format)");
    if (files.size() > 1)
      return input_error(files[1].string(), "a rig run folder is the whole log: give it alone");
    const fs::path file = folder / (content == LogContent::kImu ? "imu.csv" : "mag.csv");
    if (!fs::exists(file, ec))
      return input_error(folder.string(), "is a folder without " + file.filename().string() +
                                              " (a run folder holds imu.csv and mag.csv)");
    try {
      return replay::rig_run_source(folder);
    } catch (const std::runtime_error& e) {
      return input_error("", e.what());
    }
  }
  if (files.size() > 2)
    return input_error(files[2].string(),
                       "a log is one file, or two (the log, then its magnetometer file)");
  replay::ReplaySource src;
  src.format = description;
  src.input = files[0];
  if (files.size() > 1) src.mag_input = files[1];
  return src;
}

io::CsvResult<SensorLog> read_sensor_log(const replay::ReplaySource& src, LogContent content,
                                         double field_T) {
  const replay::LogFormat& f = src.format;
  const std::string by = f.file.empty() ? "--columns" : f.file;
  if (content == LogContent::kImu) {
    if (!f.accel.present())
      return input_error(
          by, "maps no 'fx' column, which the accelerometer/gyroscope calibration needs");
    if (!f.gyro.present())
      return input_error(
          by, "maps no 'wx' column, which the accelerometer/gyroscope calibration needs");
  } else if (f.mag.source == replay::MagSource::kNone) {
    return input_error(
        by, f.file.empty() ? "maps no 'mx' column, which the magnetometer calibration needs"
                           : "describes no magnetometer, which the magnetometer calibration needs");
  }
  replay::LogParts parts;
  parts.gyroscope = parts.accelerometer = content == LogContent::kImu;
  parts.magnetometer = content == LogContent::kMag;
  parts.reference = false;
  auto read = replay::read_log(f, src.input, src.mag_input, field_T, parts);
  if (!read) return read.error();
  SensorLog log;
  const bool mag_apart =
      content == LogContent::kMag && f.mag.source == replay::MagSource::kSecondFile;
  log.source = mag_apart ? src.mag_input->string() : src.input.string();
  std::size_t n = 0;
  if (content == LogContent::kImu) {
    log.imu = std::move(read.value().imu);
    n = log.imu.size();
  } else {
    log.mag = std::move(read.value().mag);
    n = log.mag.size();
  }
  if (n < 2)
    return input_error(log.source,
                       "has " + std::to_string(n) + " data row(s); a calibration needs a log");
  return log;
}

}  // namespace rig::analysis
