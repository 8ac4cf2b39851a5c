#include "rig/analysis/shm_command.h"

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <vector>

#include "hikz/shm_analysis.h"
#include "rig/io/csv_table.h"
#include "rig/replay/log_format.h"
#include "rig/replay/log_reader.h"

namespace rig {
namespace {

// A failure the user must fix in the input: printed as-is, exit code kExitBadInput.
struct InputError {
  std::string message;
};

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

hikz::ShmSettings settings_from(const ShmCommandOptions& o) {
  hikz::ShmSettings s;
  if (o.highpass_hz) s.highpass_cutoff_hz = *o.highpass_hz;
  if (o.highpass_order) s.highpass_order = *o.highpass_order;
  if (o.min_hz) s.spectrum.min_hz = *o.min_hz;
  if (o.max_hz) s.spectrum.max_hz = *o.max_hz;
  if (o.calibration) {
    std::vector<double> c;
    std::stringstream ss(*o.calibration);
    for (std::string item; std::getline(ss, item, ',');) {
      const std::optional<double> v = io::parse_number(item);
      if (!v) throw InputError{"--calibration: '" + item + "' is not a number"};
      c.push_back(*v);
    }
    if (c.size() != 4) throw InputError{"--calibration needs 4 numbers c1,c2,c3,c4 (eq. 3.7)"};
    s.c1 = c[0];
    s.c2 = c[1];
    s.c3 = c[2];
    s.c4 = c[3];
  }
  return s;
}

struct Record {
  std::vector<double> accel_mps2;
  double sample_rate_hz = 0.0;
  double t0_s = 0.0;
};

std::string error_text(const io::CsvError& e) { return e.to_string(); }

/// The body axis along the shaking direction.
std::size_t axis_index(const std::string& axis) {
  const std::string a = lower(axis);
  if (a == "x" || a == "y" || a == "z") return static_cast<std::size_t>(a[0] - 'x');
  throw InputError{"--axis must be x, y or z, got '" + axis + "'"};
}

/// The description the column options stand for: one file, time in s (a column, or
/// --sample-rate), and one acceleration column on the body axis `axis` (the others not in the log).
replay::LogFormat options_format(const ShmCommandOptions& o, std::size_t axis) {
  replay::LogFormat f;
  f.name = "analyze-shm-options";
  f.description = "rig analyze shm --time-column/--accel-column";
  const auto delimiter = replay::delimiter_named(o.delimiter);
  if (!delimiter)
    throw InputError{"--delimiter must be " + std::string(replay::kDelimiterNames) + ", got '" +
                     o.delimiter + "'"};
  f.layout.delimiter = *delimiter;
  const auto unit = replay::unit_to_si(replay::Quantity::kSpecificForce, o.unit);
  if (!unit)
    throw InputError{"--unit: unknown unit '" + o.unit +
                     "' (known: " + replay::unit_list(replay::Quantity::kSpecificForce) + ")"};
  f.accel.scale_to_si = *unit;
  f.gyro.columns = {"", "", ""};
  // The defaults depend on the file: time is column 1 when there are two or more columns, the
  // acceleration the first column that is not time.
  io::CsvOptions peek_options;
  peek_options.delimiter = f.layout.delimiter;
  auto peek = io::CsvReader::open(o.input, peek_options);
  if (!peek) throw InputError{error_text(peek.error())};
  const io::CsvReader& table = peek.value();
  const std::size_t width = std::max(table.header().size(), table.first_row_width());
  std::optional<std::size_t> time_col;
  if (o.time_column.empty()) {
    if (width >= 2) time_col = 0;
  } else if (lower(o.time_column) != "none") {
    const auto c = table.find_column(o.time_column);
    if (!c) throw InputError{error_text(c.error())};
    time_col = c.value();
  }
  if (time_col) {
    f.time.column = std::to_string(*time_col + 1);
  } else {
    if (!o.sample_rate_hz)
      throw InputError{table.source() +
                       ": no time column; give --sample-rate HZ (or --time-column NAME|INDEX)"};
    if (!(*o.sample_rate_hz > 0.0) || !std::isfinite(*o.sample_rate_hz))
      throw InputError{"--sample-rate must be positive"};
    f.time.rate_hz = *o.sample_rate_hz;
  }
  std::string accel = o.accel_column;
  if (accel.empty()) {
    const std::size_t c = (time_col && *time_col == 0) ? 1 : 0;
    if (c >= width)
      throw InputError{table.source() + ": no acceleration column (the file has 1 column)"};
    accel = std::to_string(c + 1);
  }
  f.accel.columns = {"", "", ""};
  f.accel.columns[axis] = accel;
  return f;
}

replay::LogFormat describe(const ShmCommandOptions& o, std::size_t axis) {
  if (o.format_file.empty()) return options_format(o, axis);
  const auto f = replay::load_log_format_file(o.format_file);
  if (!f) throw InputError{scenario::to_string(f.errors())};
  return f.value();
}

// Time must be uniform enough for a spectrum: a step outside [0.5, 1.5] x the mean step is a
// dropped or duplicated sample, which the analysis (uniform sampling) cannot represent. (The
// reader has already refused time that does not increase, at its line and column.)
double sample_rate_from_time(const replay::ReplayLog& log, const std::string& source) {
  const auto& s = log.imu;
  const double dt = (s.back().t_s - s.front().t_s) / static_cast<double>(s.size() - 1);
  for (std::size_t i = 1; i < s.size(); ++i) {
    const double step = s[i].t_s - s[i - 1].t_s;
    if (step < 0.5 * dt || step > 1.5 * dt)
      throw InputError{error_text(
          io::CsvError{io::ErrorKind::kInvalidInput, source, log.imu_line[i], log.imu_time_column,
                       "time step " + std::to_string(step) + " s differs from the mean step " +
                           std::to_string(dt) + " s by more than 50 % (gap or duplicate sample)"})};
  }
  return 1.0 / dt;
}

Record load(const ShmCommandOptions& o) {
  const std::size_t axis = axis_index(o.axis);
  const replay::LogFormat f = describe(o, axis);
  replay::LogParts parts;  // the analysis needs the acceleration only
  parts.gyroscope = parts.magnetometer = parts.reference = false;
  const auto read = replay::read_log(f, o.input, std::nullopt, 0.0, parts);
  if (!read) throw InputError{error_text(read.error())};
  const replay::ReplayLog& log = read.value();
  if (log.imu.size() < hikz::kShmMinimumSamples)
    throw InputError{o.input + ": only " + std::to_string(log.imu.size()) +
                     " data row(s); at least " + std::to_string(hikz::kShmMinimumSamples) +
                     " are needed"};
  Record rec;
  rec.accel_mps2.reserve(log.imu.size());
  for (const auto& s : log.imu)
    rec.accel_mps2.push_back(s.specific_force_b(static_cast<Eigen::Index>(axis)));
  if (f.time.rate_hz > 0.0) {
    rec.sample_rate_hz = f.time.rate_hz;
    rec.t0_s = 0.0;
    if (o.sample_rate_hz &&
        std::abs(*o.sample_rate_hz - rec.sample_rate_hz) > 0.01 * rec.sample_rate_hz)
      throw InputError{o.input + ": --sample-rate " + std::to_string(*o.sample_rate_hz) +
                       " Hz disagrees with the format's rate_hz (" +
                       std::to_string(rec.sample_rate_hz) + " Hz)"};
  } else {
    rec.t0_s = log.imu.front().t_s;
    rec.sample_rate_hz = sample_rate_from_time(log, o.input);
    if (o.sample_rate_hz &&
        std::abs(*o.sample_rate_hz - rec.sample_rate_hz) > 0.01 * rec.sample_rate_hz)
      throw InputError{o.input + ": --sample-rate " + std::to_string(*o.sample_rate_hz) +
                       " Hz disagrees with the time column (" + std::to_string(rec.sample_rate_hz) +
                       " Hz)"};
  }
  return rec;
}

const char* status_name(hikz::ShmStatus s) {
  switch (s) {
    case hikz::ShmStatus::kOk:
      return "ok";
    case hikz::ShmStatus::kNoDominantFrequency:
      return "no_dominant_frequency";
    case hikz::ShmStatus::kNoFullCycle:
      return "no_full_cycle";
  }
  return "unknown";
}

nlohmann::ordered_json to_json(const ShmCommandOptions& o, const Record& rec,
                               const hikz::ShmResult& r) {
  const double dt = 1.0 / rec.sample_rate_hz;
  nlohmann::ordered_json cycles = nlohmann::ordered_json::array();
  for (const hikz::ShmCycle& c : r.cycles)
    cycles.push_back({{"t_begin_s", rec.t0_s + c.t_begin_s},
                      {"t_end_s", rec.t0_s + c.t_end_s},
                      {"peak_to_peak_m", c.peak_to_peak_m}});
  return {
      {"input", o.input},
      {"status", status_name(r.status)},
      {"samples", rec.accel_mps2.size()},
      {"sample_rate_hz", rec.sample_rate_hz},
      {"dominant_frequency_hz", r.dominant_frequency_hz},
      {"measured_frequency_hz", r.measured_frequency_hz},
      {"peak_to_peak_m", r.peak_to_peak_m},
      {"displacement_rms_m", r.displacement_rms_m},
      {"acceleration_rms_mps2", r.acceleration_rms_mps2},
      {"chain_gain", r.chain_gain},
      {"oscillation_begin_s", rec.t0_s + static_cast<double>(r.active_begin) * dt},
      {"oscillation_end_s", rec.t0_s + static_cast<double>(r.active_end) * dt},
      {"cycles", cycles},
  };
}

void print_text(std::ostream& out, const ShmCommandOptions& o, const Record& rec,
                const hikz::ShmResult& r) {
  const double dt = 1.0 / rec.sample_rate_hz;
  out << std::fixed;
  out << "input:              " << o.input << " (" << rec.accel_mps2.size() << " samples at "
      << std::setprecision(3) << rec.sample_rate_hz << " Hz)\n";
  out << "status:             " << status_name(r.status) << "\n";
  out << "dominant frequency: " << std::setprecision(5) << r.dominant_frequency_hz
      << " Hz (measured " << r.measured_frequency_hz << " Hz)\n";
  out << "peak-to-peak:       " << std::setprecision(3) << r.peak_to_peak_m * 1e3
      << " mm (median of " << r.cycles.size() << " full cycles)\n";
  out << "displacement RMS:   " << r.displacement_rms_m * 1e3 << " mm\n";
  out << "acceleration RMS:   " << r.acceleration_rms_mps2 << " m/s^2\n";
  out << "oscillation:        " << rec.t0_s + static_cast<double>(r.active_begin) * dt << " s .. "
      << rec.t0_s + static_cast<double>(r.active_end) * dt << " s\n";
  out << "chain gain:         " << std::setprecision(5) << r.chain_gain << "\n";
}

}  // namespace

int run_analyze_shm(const ShmCommandOptions& o, std::ostream& out, std::ostream& err) {
  try {
    const hikz::ShmSettings settings = settings_from(o);
    const Record rec = load(o);
    const hikz::ShmResult r = hikz::analyze_shm(rec.accel_mps2, rec.sample_rate_hz, settings);
    if (o.format == ShmCommandOptions::Format::kJson)
      out << to_json(o, rec, r).dump(2) << "\n";
    else
      print_text(out, o, rec, r);
    if (r.status != hikz::ShmStatus::kOk) {
      err << "rig analyze shm: " << o.input << ": " << status_name(r.status) << "\n";
      return kExitAnalysisFailed;
    }
    return 0;
  } catch (const InputError& e) {
    err << "rig analyze shm: " << e.message << "\n";
  } catch (const hikz::ShmError& e) {
    err << "rig analyze shm: " << o.input << ": " << e.what() << "\n";
  }
  return kExitBadInput;
}

void add_analyze_commands(CLI::App& app) {
  CLI::App* analyze = app.add_subcommand("analyze", "analyse recorded data");
  analyze->require_subcommand(1);
  auto options = std::make_shared<ShmCommandOptions>();
  CLI::App* shm = analyze->add_subcommand("shm",
                                          "structural monitoring (thesis 3.4): dominant frequency "
                                          "and peak-to-peak stroke from acceleration");
  shm->add_option("--input,-i", options->input,
                  "the log: a CSV of time and acceleration along the shaking axis, or a log "
                  "described by --format")
      ->required();
  auto* format = shm->add_option(
      "--format", options->format_file,
      "format file describing the log, as for rig replay and rig calibrate (docs/replay.md); the "
      "acceleration is then the body axis --axis");
  shm->add_option("--axis", options->axis, "body axis along the shaking direction: x, y or z")
      ->capture_default_str();
  CLI::Option* columns[] = {
      shm->add_option("--time-column", options->time_column,
                      "time column (s): header name, 1-based index, or 'none' (default: column 1 "
                      "when there are "
                      "two or more columns)"),
      shm->add_option(
          "--accel-column", options->accel_column,
          "acceleration column: header name or 1-based index (default: the first non-time column)"),
      shm->add_option("--unit", options->unit,
                      "acceleration unit: " + replay::unit_list(replay::Quantity::kSpecificForce))
          ->capture_default_str(),
      shm->add_option("--delimiter", options->delimiter,
                      "cell separator: one character, 'tab' or 'space'")
          ->capture_default_str()};
  // A format file is the whole description of the log: the column options would be a second one.
  for (CLI::Option* c : columns) format->excludes(c);
  shm->add_option("--sample-rate", options->sample_rate_hz,
                  "sample rate, Hz (required without a time column; checked against one)");
  shm->add_flag_callback(
      "--json", [options] { options->format = ShmCommandOptions::Format::kJson; },
      "print the result as JSON");
  shm->add_option("--highpass-hz", options->highpass_hz,
                  "Chebyshev high-pass cutoff, Hz (default 2)");
  shm->add_option("--highpass-order", options->highpass_order,
                  "Chebyshev high-pass order (default 4)");
  shm->add_option("--min-hz", options->min_hz, "lowest frequency searched, Hz (default 1)");
  shm->add_option("--max-hz", options->max_hz, "highest frequency searched, Hz (default 50)");
  shm->add_option("--calibration", options->calibration,
                  "eq. 3.7 coefficients c1,c2,c3,c4 (default 0,0,1,0)");
  shm->callback([options] {
    const int code = run_analyze_shm(*options, std::cout, std::cerr);
    if (code != 0) throw CLI::RuntimeError(code);
  });
}

}  // namespace rig
