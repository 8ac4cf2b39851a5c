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

namespace rig {
namespace {

constexpr double kStandardGravity = 9.80665;  // m/s^2 per g (CGPM 1901), the MPU-9250's g

// A failure the user must fix in the input: printed as-is, exit code kExitBadInput.
struct InputError {
  std::string message;
};

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

char parse_delimiter(const std::string& d) {
  const std::string l = lower(d);
  if (l == "tab" || l == "\\t") return '\t';
  if (l == "space" || l == "whitespace" || l == " ") return ' ';
  if (d.size() == 1) return d[0];
  throw InputError{"--delimiter must be one character, 'tab' or 'space', got '" + d + "'"};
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

// Time must increase strictly and be uniform enough for a spectrum: a step outside
// [0.5, 1.5] x the mean step is a dropped or duplicated sample, which the analysis (uniform
// sampling) cannot represent.
double sample_rate_from_time(const io::CsvTable& table, std::size_t col,
                             const std::vector<double>& t) {
  const auto line_of = [&](std::size_t i) { return table.line(i); };
  for (std::size_t i = 1; i < t.size(); ++i)
    if (!(t[i] > t[i - 1]))
      throw InputError{io::CsvError{
          io::ErrorKind::kInvalidInput, table.source(), line_of(i), col + 1,
          "time " + std::string(table.cell(i, col)) + " does not increase (previous " +
              std::string(table.cell(i - 1, col)) + " on line " + std::to_string(line_of(i - 1)) + ")"}
                           .to_string()};
  const double dt = (t.back() - t.front()) / static_cast<double>(t.size() - 1);
  for (std::size_t i = 1; i < t.size(); ++i) {
    const double step = t[i] - t[i - 1];
    if (step < 0.5 * dt || step > 1.5 * dt)
      throw InputError{
          io::CsvError{io::ErrorKind::kInvalidInput, table.source(), line_of(i), col + 1,
                       "time step " + std::to_string(step) + " s differs from the mean step " +
                           std::to_string(dt) + " s by more than 50 % (gap or duplicate sample)"}
              .to_string()};
  }
  return 1.0 / dt;
}

Record load(const ShmCommandOptions& o) {
  const auto table_or =
      io::read_csv(o.input, {parse_delimiter(o.delimiter), io::HeaderMode::kAuto});
  if (!table_or) throw InputError{table_or.error().to_string()};
  const io::CsvTable& table = table_or.value();
  if (table.row_count() < hikz::kShmMinimumSamples)
    throw InputError{table.source() + ": only " + std::to_string(table.row_count()) +
                     " data row(s); at least " + std::to_string(hikz::kShmMinimumSamples) +
                     " are needed"};
  const auto resolve = [&](const std::string& spec) {
    const auto c = table.find_column(spec);
    if (!c) throw InputError{c.error().to_string()};
    return c.value();
  };
  std::size_t width = table.header().size();
  for (std::size_t r = 0; r < table.row_count(); ++r) width = std::max(width, table.width(r));

  std::optional<std::size_t> time_col;
  if (o.time_column.empty()) {
    if (width >= 2) time_col = 0;
  } else if (lower(o.time_column) != "none") {
    time_col = resolve(o.time_column);
  }
  std::size_t accel_col = 0;
  if (!o.accel_column.empty()) {
    accel_col = resolve(o.accel_column);
  } else {
    accel_col = (time_col && *time_col == 0) ? 1 : 0;
    if (accel_col >= width)
      throw InputError{table.source() + ": no acceleration column (the file has 1 column)"};
  }
  if (time_col && *time_col == accel_col)
    throw InputError{"time and acceleration are the same column (" + table.column_name(accel_col) +
                     ")"};

  const auto numeric = [&](std::size_t col) {
    auto v = table.numeric_column(col);
    if (!v) throw InputError{v.error().to_string()};
    return std::move(v).value();
  };
  Record rec;
  rec.accel_mps2 = numeric(accel_col);
  if (o.unit == "g")
    for (double& a : rec.accel_mps2) a *= kStandardGravity;

  if (time_col) {
    const std::vector<double> t = numeric(*time_col);
    rec.t0_s = t.front();
    rec.sample_rate_hz = sample_rate_from_time(table, *time_col, t);
    if (o.sample_rate_hz &&
        std::abs(*o.sample_rate_hz - rec.sample_rate_hz) > 0.01 * rec.sample_rate_hz)
      throw InputError{table.source() + ": --sample-rate " + std::to_string(*o.sample_rate_hz) +
                       " Hz disagrees with the time column (" + std::to_string(rec.sample_rate_hz) +
                       " Hz)"};
  } else {
    if (!o.sample_rate_hz)
      throw InputError{table.source() +
                       ": no time column; give --sample-rate HZ (or --time-column NAME|INDEX)"};
    if (!(*o.sample_rate_hz > 0.0) || !std::isfinite(*o.sample_rate_hz))
      throw InputError{"--sample-rate must be positive"};
    rec.sample_rate_hz = *o.sample_rate_hz;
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
                  "CSV of time and acceleration along the shaking axis")
      ->required();
  shm->add_option(
      "--time-column", options->time_column,
      "time column (s): header name, 1-based index, or 'none' (default: column 1 when there are "
      "two or more columns)");
  shm->add_option(
      "--accel-column", options->accel_column,
      "acceleration column: header name or 1-based index (default: the first non-time column)");
  shm->add_option("--unit", options->unit, "acceleration unit")
      ->check(CLI::IsMember({"g", "m/s^2"}))
      ->capture_default_str();
  shm->add_option("--sample-rate", options->sample_rate_hz,
                  "sample rate, Hz (required without a time column)");
  shm->add_option("--delimiter", options->delimiter,
                  "cell separator: one character, 'tab' or 'space'")
      ->capture_default_str();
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
