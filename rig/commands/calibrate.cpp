#include "rig/commands/calibrate.h"

#include <fmt/core.h>

#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <numbers>
#include <sstream>

#include "hikz/earth.h"
#include "hikz/imu_calibration.h"
#include "hikz/magnetometer_calibration.h"
#include "hikz/units.h"
#include "hikz/wmm.h"
#include "rig/analysis/allan_report.h"
#include "rig/analysis/sensor_log.h"
#include "rig/calibration/calibration_file.h"
#include "rig/env/site.h"
#include "rig/replay/log_format.h"
#include "rig/run/run_writer.h"
#include "rig/version.h"

namespace rig::commands {
namespace {

using hikz::kRadPerDeg;
constexpr int kExitBadInput = 2;

/// A failure the user must fix in the input: printed as-is, exit code 2.
struct InputError {
  std::string message;
};

struct CommonArgs {
  std::vector<std::string> logs;
  std::string format;  ///< --format FORMAT.yaml: the log's description
  analysis::ColumnShorthand
      shorthand;  ///< --columns and the unit options: the same, on the command line
  std::string output = "calibration.yaml";
  std::string site;  ///< LAT,LON[,HEIGHT_M[,YYYY-MM-DD]]
  std::optional<double> gravity_mps2;
  // imu-bias
  std::string up = "-z";
  std::optional<double> heading_deg;
  // allan
  std::optional<double> rate_hz;
};

template <typename T>
T take(io::CsvResult<T> r) {
  if (!r) throw InputError{r.error().to_string()};
  return std::move(r).value();
}

/// The log's description: the format file, or the one the --columns shorthand builds (without
/// --columns: our own headers, in the units given).
replay::LogFormat describe(const CommonArgs& a, analysis::LogContent content) {
  if (a.format.empty()) return take(analysis::columns_format(a.shorthand, content));
  const auto f = replay::load_log_format_file(a.format);
  if (!f) throw InputError{scenario::to_string(f.errors())};
  return f.value();
}

/// The site: --site, else a run folder's record.json, else the format's site:, else the default
/// site.
env::Site site_of(const CommonArgs& a, const replay::ReplaySource& src, std::string* from) {
  env::Site site;
  *from = "default site";
  if (!a.site.empty()) {
    std::vector<std::string> parts;
    std::stringstream ss(a.site);
    for (std::string p; std::getline(ss, p, ',');) parts.push_back(p);
    if (parts.size() < 2 || parts.size() > 4)
      throw InputError{"--site must be LAT_DEG,LON_DEG[,HEIGHT_M[,YYYY-MM-DD]], got '" + a.site +
                       "'"};
    const auto num = [&](const std::string& s, const char* what, double lo, double hi) {
      const auto v = io::parse_number(s);
      if (!v || *v < lo || *v > hi)
        throw InputError{
            fmt::format("--site: {} '{}' is not a number in [{}, {}]", what, s, lo, hi)};
      return *v;
    };
    site.name = "--site";
    site.latitude_deg = num(parts[0], "latitude", -90, 90);
    site.longitude_deg = num(parts[1], "longitude", -180, 180);
    if (parts.size() > 2) site.height_m = num(parts[2], "height", -1000, 10000);
    if (parts.size() > 3) {
      int y = 0, m = 0, d = 0;
      char extra = 0;
      if (parts[3].size() != 10 ||
          std::sscanf(parts[3].c_str(), "%4d-%2d-%2d%c", &y, &m, &d, &extra) != 3)
        throw InputError{"--site: date '" + parts[3] + "' is not YYYY-MM-DD"};
      try {
        site.decimal_year = hikz::decimal_year_from_date(y, m, d);
      } catch (const std::exception& e) {
        throw InputError{"--site: date '" + parts[3] + "': " + e.what()};
      }
      if (env::magnetic_model_at(site.decimal_year) == nullptr)
        throw InputError{"--site: date " + parts[3] +
                         " is outside every built-in magnetic model (" +
                         env::magnetic_model_list() + ")"};
    }
    *from = "--site";
    return site;
  }
  if (src.site) {
    *from = (src.input.parent_path() / "record.json").string();
    return *src.site;
  }
  if (src.format.site) {
    *from = src.format.file + " (site:)";
    return *src.format.site;
  }
  return site;
}

/// A log read for a calibration, and the site it was recorded at.
struct Input {
  analysis::SensorLog log;
  env::Environment env;
  std::string site_from;
};

/// Reads `files` (a log, or a log and its magnetometer file) as the command line describes them.
Input read_input(const CommonArgs& a, const std::vector<std::string>& files,
                 analysis::LogContent content) {
  const replay::LogFormat description = describe(a, content);
  const std::vector<std::filesystem::path> paths(files.begin(), files.end());
  const replay::ReplaySource src = take(analysis::sensor_source(paths, content, description));
  Input in;
  in.env = env::make_environment(site_of(a, src, &in.site_from));
  auto log = analysis::read_sensor_log(src, content, in.env.field.total_T);
  if (!log) {
    std::string message = log.error().to_string();
    std::error_code ec;
    const bool own_headers = a.format.empty() && a.shorthand.columns.empty() &&
                             !std::filesystem::is_directory(paths[0], ec);
    if (own_headers && message.find("no column named") != std::string::npos)
      message += content == analysis::LogContent::kImu
                     ? " (our imu.csv header is t,fx,fy,fz,wx,wy,wz; describe other files with "
                       "--format FORMAT.yaml "
                       "or map them with --columns)"
                     : " (our mag.csv header is t,mx,my,mz; describe other files with --format "
                       "FORMAT.yaml or map "
                       "them with --columns)";
    throw InputError{message};
  }
  in.log = std::move(log).value();
  return in;
}

/// The files of a subcommand that takes one log: the log, and with --format its magnetometer file.
const std::vector<std::string>& one_log(const CommonArgs& a, const char* what) {
  if (a.logs.size() == 1 || (a.logs.size() == 2 && !a.format.empty())) return a.logs;
  throw InputError{std::string(what) +
                   (a.logs.size() == 2
                        ? " (a second file only as the magnetometer file of a --format "
                          "whose magnetometer is in a second file)"
                        : "")};
}

YAML::Node site_node(const env::Environment& env, const std::string& from) {
  YAML::Node n;
  n["from"] = from;
  n["latitude_deg"] = env.site.latitude_deg;
  n["longitude_deg"] = env.site.longitude_deg;
  n["height_m"] = env.site.height_m;
  n["decimal_year"] = env.site.decimal_year;
  n["gravity_mps2"] = env.gravity_mps2;
  n["field_T"] = env.field.total_T;
  n["declination_deg"] = env.field.declination_rad / kRadPerDeg;
  n["inclination_deg"] = env.field.inclination_rad / kRadPerDeg;
  return n;
}

YAML::Node source_node(const std::string& file, std::size_t samples, double start_s, double end_s) {
  YAML::Node n;
  n["file"] = file;
  n["samples"] = samples;
  n["start_s"] = start_s;
  n["end_s"] = end_s;
  return n;
}

void write_section(const CommonArgs& a, const std::string& section, const YAML::Node& body) {
  YAML::Node b = body;
  b["software"] = std::string("rig ") + software_version();
  take(calibration::write_calibration_section(a.output, section, b));
  fmt::print("wrote section {} of {}\n", section, a.output);
}

hikz::Vec3 parse_up(const std::string& up, const analysis::SensorLog& log) {
  if (up == "auto") {
    const auto st = hikz::static_statistics(log.imu);
    Eigen::Index i = 0;
    st.mean_specific_force_b.cwiseAbs().maxCoeff(&i);
    hikz::Vec3 u = hikz::Vec3::Zero();
    u(i) = st.mean_specific_force_b(i) > 0 ? 1.0 : -1.0;
    return u;
  }
  if (up.size() == 2 && (up[0] == '+' || up[0] == '-') && up[1] >= 'x' && up[1] <= 'z') {
    hikz::Vec3 u = hikz::Vec3::Zero();
    u(up[1] - 'x') = up[0] == '+' ? 1.0 : -1.0;
    return u;
  }
  throw InputError{"--up must be +x, -x, +y, -y, +z, -z or auto, got '" + up + "'"};
}

std::string axis_name(const hikz::Vec3& u) {
  Eigen::Index i = 0;
  u.cwiseAbs().maxCoeff(&i);
  return std::string(u(i) > 0 ? "+" : "-") + "xyz"[i];
}

// ------------------------------------------------------------------------------- imu-bias

void imu_bias(const CommonArgs& a) {
  const Input in =
      read_input(a, one_log(a, "imu-bias takes one static log"), analysis::LogContent::kImu);
  const auto& log = in.log;
  const env::Environment& env = in.env;
  const std::string& site_from = in.site_from;
  const double g = a.gravity_mps2.value_or(env.gravity_mps2);
  const hikz::Vec3 up = parse_up(a.up, log);
  hikz::Vec3 earth_b = hikz::Vec3::Zero();
  if (a.heading_deg) {
    // Level (up = -z) with the body's x at the heading: C_nb = Rz(heading).
    if (up != hikz::Vec3(0, 0, -1)) throw InputError{"--heading-deg needs a level log (--up -z)"};
    const hikz::Mat3 C_nb =
        Eigen::AngleAxisd(*a.heading_deg * kRadPerDeg, hikz::Vec3::UnitZ()).toRotationMatrix();
    earth_b = C_nb.transpose() * hikz::earth_rate_n(env.site.latitude_deg * kRadPerDeg);
  }
  const auto e = hikz::estimate_static_bias(log.imu, up, g, earth_b);
  const auto& st = e.statistics;
  YAML::Node n;
  n["source"] = source_node(log.source, st.samples, st.start_s, st.end_s);
  n["site"] = site_node(env, site_from);
  n["gravity_mps2"] = g;
  n["up_axis"] = axis_name(up);
  n["earth_rate_removed"] = a.heading_deg.has_value();
  if (a.heading_deg) n["heading_deg"] = *a.heading_deg;
  n["gyro_bias_radps"] = calibration::yaml_vector(e.gyro_bias_radps);
  n["gyro_bias_white_error_radps"] = calibration::yaml_vector(e.gyro_bias_white_error_radps);
  n["accel_bias_mps2"] = calibration::yaml_vector(e.accel_bias_mps2);
  n["accel_bias_white_error_mps2"] = calibration::yaml_vector(e.accel_bias_white_error_mps2);
  n["gyro_noise_std_radps"] = calibration::yaml_vector(st.std_omega_b);
  n["accel_noise_std_mps2"] = calibration::yaml_vector(st.std_specific_force_b);
  const double rate = static_cast<double>(st.samples - 1) / (st.end_s - st.start_s);
  n["rate_hz"] = rate;
  fmt::print("{}: {} samples, {:.1f} s at {:.4g} Hz, up {}, g {:.5f} m/s^2\n", log.source,
             st.samples, st.end_s - st.start_s, rate, axis_name(up), g);
  fmt::print("gyro bias   [{:.6g}, {:.6g}, {:.6g}] rad/s = [{:.4f}, {:.4f}, {:.4f}] deg/s{}\n",
             e.gyro_bias_radps.x(), e.gyro_bias_radps.y(), e.gyro_bias_radps.z(),
             e.gyro_bias_radps.x() / kRadPerDeg, e.gyro_bias_radps.y() / kRadPerDeg,
             e.gyro_bias_radps.z() / kRadPerDeg, a.heading_deg ? "" : " (Earth rate included)");
  fmt::print("accel bias  [{:.6g}, {:.6g}, {:.6g}] m/s^2\n", e.accel_bias_mps2.x(),
             e.accel_bias_mps2.y(), e.accel_bias_mps2.z());
  fmt::print(
      "noise std   gyro [{:.3g}, {:.3g}, {:.3g}] rad/s, accel [{:.3g}, {:.3g}, {:.3g}] m/s^2\n",
      st.std_omega_b.x(), st.std_omega_b.y(), st.std_omega_b.z(), st.std_specific_force_b.x(),
      st.std_specific_force_b.y(), st.std_specific_force_b.z());
  write_section(a, "imu_bias", n);
}

// ------------------------------------------------------------------------------- six-position

void six_position(const CommonArgs& a) {
  if (a.logs.empty())
    throw InputError{"six-position takes one log with six rests or six static logs"};
  std::vector<hikz::StaticStatistics> rests;
  std::vector<std::string> rest_files;
  std::optional<Input> first;
  for (const std::string& path : a.logs) {
    Input in = read_input(a, {path}, analysis::LogContent::kImu);
    const analysis::SensorLog& log = in.log;
    std::vector<hikz::StaticStatistics> found;
    try {
      found = hikz::find_rests(log.imu);
    } catch (const std::invalid_argument& e) {
      throw InputError{log.source + ": " + e.what()};
    }
    // A log that is one rest from end to end is a static log of one position.
    if (found.empty() && a.logs.size() > 1) found.push_back(hikz::static_statistics(log.imu));
    for (const auto& r : found) {
      rests.push_back(r);
      rest_files.push_back(log.source);
    }
    if (!first) first = std::move(in);
  }
  const env::Environment& env = first->env;
  const std::string& site_from = first->site_from;
  const double g = a.gravity_mps2.value_or(env.gravity_mps2);
  hikz::SixPositionResult r;
  try {
    r = hikz::six_position_calibration(rests, g);
  } catch (const std::invalid_argument& e) {
    std::string found;
    for (std::size_t k = 0; k < rests.size(); ++k)
      found +=
          fmt::format("\n  {} {:.1f}-{:.1f} s: mean f [{:.3f}, {:.3f}, {:.3f}] m/s^2 -> {}",
                      rest_files[k], rests[k].start_s, rests[k].end_s,
                      rests[k].mean_specific_force_b.x(), rests[k].mean_specific_force_b.y(),
                      rests[k].mean_specific_force_b.z(), hikz::classify_rest(rests[k]).name());
    throw InputError{std::string(e.what()) + found};
  }
  YAML::Node n;
  n["site"] = site_node(env, site_from);
  n["gravity_mps2"] = g;
  n["accel_bias_mps2"] = calibration::yaml_vector(r.accel_bias_mps2);
  n["accel_scale"] = calibration::yaml_vector(r.accel_scale);
  n["accel_gain"] = calibration::yaml_matrix(r.accel_gain);
  n["gyro_bias_radps"] = calibration::yaml_vector(r.gyro_bias_radps);
  YAML::Node used(YAML::NodeType::Sequence);
  const char* names[6] = {"+x", "-x", "+y", "-y", "+z", "-z"};
  for (std::size_t slot = 0; slot < 6; ++slot) {
    const auto& rest = rests[r.rest_used[slot]];
    YAML::Node u =
        source_node(rest_files[r.rest_used[slot]], rest.samples, rest.start_s, rest.end_s);
    u["up"] = names[slot];
    u["mean_specific_force_mps2"] = calibration::yaml_vector(rest.mean_specific_force_b);
    used.push_back(u);
  }
  n["rests"] = used;
  fmt::print("{} rest(s) found, six used; g {:.5f} m/s^2\n", rests.size(), g);
  fmt::print("accel bias  [{:.6g}, {:.6g}, {:.6g}] m/s^2\n", r.accel_bias_mps2.x(),
             r.accel_bias_mps2.y(), r.accel_bias_mps2.z());
  fmt::print("accel scale [{:.6f}, {:.6f}, {:.6f}]\n", r.accel_scale.x(), r.accel_scale.y(),
             r.accel_scale.z());
  write_section(a, "six_position", n);
}

// ------------------------------------------------------------------------------- mag

YAML::Node quality_node(const hikz::CalibrationQuality& q) {
  YAML::Node n;
  n["coverage"] = q.coverage;
  n["bins_covered"] = q.bins_covered;
  n["bins_total"] = q.bins_total;
  n["magnitude_mean_T"] = q.magnitude_mean_T;
  n["magnitude_std_T"] = q.magnitude_std_T;
  n["magnitude_rms_error_T"] = q.magnitude_rms_error_T;
  n["magnitude_max_abs_error_T"] = q.magnitude_max_abs_error_T;
  n["magnitude_rms_error_ratio"] = q.magnitude_rms_error_ratio;
  n["acceptable"] = q.acceptable;
  return n;
}

const char* status_name(hikz::EllipsoidFitStatus s) {
  switch (s) {
    case hikz::EllipsoidFitStatus::kOk:
      return "ok";
    case hikz::EllipsoidFitStatus::kTooFewSamples:
      return "too_few_samples";
    case hikz::EllipsoidFitStatus::kDegenerate:
      return "degenerate";
    case hikz::EllipsoidFitStatus::kNotAnEllipsoid:
      return "not_an_ellipsoid";
    case hikz::EllipsoidFitStatus::kImplausible:
      return "implausible";
  }
  return "unknown";
}

void mag(const CommonArgs& a) {
  const Input in =
      read_input(a, one_log(a, "mag takes one tumble log"), analysis::LogContent::kMag);
  const auto& log = in.log;
  const env::Environment& env = in.env;
  const std::string& site_from = in.site_from;
  const double F = env.field.total_T;
  std::vector<hikz::Vec3> m;
  for (const auto& s : log.mag) m.push_back(s.m_b);
  if (m.size() < 9)
    throw InputError{log.source + ": " + std::to_string(m.size()) +
                     " readings; a tumble needs many"};
  // A tumble spans the field on every axis: half-ranges near F (soft iron stays within ~30 %).
  // Half of F means the sensor did not turn through both extremes of that axis, and both
  // methods would then scale noise up to the field strength.
  {
    hikz::Vec3 lo = m.front(), hi = m.front();
    for (const auto& v : m) {
      lo = lo.cwiseMin(v);
      hi = hi.cwiseMax(v);
    }
    const hikz::Vec3 half = (hi - lo) / 2.0;
    for (int i = 0; i < 3; ++i)
      if (half(i) < 0.5 * F)
        throw InputError{fmt::format(
            "{}: the {} readings span +-{:.2f} uT on axis {} against a field of {:.2f} uT: "
            "not a tumble (turn the sensor through every direction); no calibration written",
            log.source, m.size(), half(i) * 1e6, "xyz"[i], F * 1e6)};
  }
  hikz::MinMaxCalibrationSettings mm_settings;
  mm_settings.reference_field_T = F;
  hikz::MagnetometerCalibration min_max;
  try {
    min_max = hikz::calibrate_min_max(m, mm_settings);
  } catch (const std::invalid_argument& e) {
    throw InputError{log.source + ": " + e.what()};
  }
  hikz::EllipsoidFitSettings fit_settings;
  fit_settings.reference_field_T = F;
  const hikz::EllipsoidFitResult fit = hikz::fit_ellipsoid(m, fit_settings);
  const auto q_mm = hikz::assess_calibration(m, min_max, F);
  YAML::Node n;
  n["source"] = source_node(log.source, log.mag.size(), log.mag.front().t_s, log.mag.back().t_s);
  n["site"] = site_node(env, site_from);
  n["reference_field_T"] = F;
  YAML::Node nm;
  nm["offset_T"] = calibration::yaml_vector(min_max.offset_T);
  nm["soft_iron"] = calibration::yaml_matrix(min_max.soft_iron);
  nm["quality"] = quality_node(q_mm);
  n["min_max"] = nm;
  YAML::Node ne;
  ne["status"] = status_name(fit.status);
  ne["spread_ratio"] = fit.spread_ratio;
  std::string recommended = "min_max";
  fmt::print("{}: {} readings; WMM field at the site {:.2f} uT ({})\n", log.source, m.size(),
             F * 1e6, site_from);
  fmt::print(
      "min/max:   offset [{:.3f}, {:.3f}, {:.3f}] uT, coverage {:.2f}, |m| rms error {:.2f} %\n",
      min_max.offset_T.x() * 1e6, min_max.offset_T.y() * 1e6, min_max.offset_T.z() * 1e6,
      q_mm.coverage, 100 * q_mm.magnitude_rms_error_ratio);
  if (fit.status == hikz::EllipsoidFitStatus::kOk) {
    const auto q_e = hikz::assess_calibration(m, fit.calibration, F);
    ne["offset_T"] = calibration::yaml_vector(fit.calibration.offset_T);
    ne["soft_iron"] = calibration::yaml_matrix(fit.calibration.soft_iron);
    ne["semi_axes_T"] = calibration::yaml_vector(fit.semi_axes_T);
    ne["quality"] = quality_node(q_e);
    if (q_e.magnitude_rms_error_ratio <= q_mm.magnitude_rms_error_ratio) recommended = "ellipsoid";
    fmt::print(
        "ellipsoid: offset [{:.3f}, {:.3f}, {:.3f}] uT, coverage {:.2f}, |m| rms error {:.2f} %\n",
        fit.calibration.offset_T.x() * 1e6, fit.calibration.offset_T.y() * 1e6,
        fit.calibration.offset_T.z() * 1e6, q_e.coverage, 100 * q_e.magnitude_rms_error_ratio);
  } else {
    fmt::print("ellipsoid: {} (spread ratio {:.3f})\n", status_name(fit.status), fit.spread_ratio);
  }
  n["ellipsoid"] = ne;
  n["recommended"] = recommended;
  fmt::print("recommended: {}\n", recommended);
  write_section(a, "mag", n);
}

// ------------------------------------------------------------------------------- allan

YAML::Node fit_node(const analysis::AllanChannel& ch, bool gyro) {
  // Keys: the IEEE 952 coefficients (two-sided form, read off the curve) and the one-sided
  // densities of the project's convention (hikz/imu_noise.h, what the sim's settings take).
  const std::string u = gyro ? "radps" : "mps2";
  YAML::Node n;
  const auto put = [&](const std::string& key, const std::optional<double>& v) {
    if (v)
      n[key] = *v;
    else
      n[key] = YAML::Node(YAML::NodeType::Null);
  };
  put(std::string(gyro ? "angle" : "velocity") + "_random_walk_ieee_" + u + "_rthz",
      ch.fit.white_ieee);
  put("noise_density_one_sided_" + u + "_rthz", ch.fit.white_density);
  if (gyro && ch.fit.white_ieee)
    n["angle_random_walk_deg_rth"] = *ch.fit.white_ieee / kRadPerDeg * 60.0;
  if (!gyro && ch.fit.white_ieee) n["velocity_random_walk_mps_rth"] = *ch.fit.white_ieee * 60.0;
  put("bias_instability_" + u, ch.fit.bias_instability);
  put("bias_instability_tau_s", ch.fit.bias_instability_tau_s);
  put("rate_random_walk_ieee_" + u + "_per_s_rthz", ch.fit.rate_random_walk_ieee);
  put("rate_random_walk_one_sided_" + u + "_per_s_rthz", ch.fit.rate_random_walk_density);
  return n;
}

void allan(const CommonArgs& a) {
  const Input in =
      read_input(a, one_log(a, "allan takes one static log"), analysis::LogContent::kImu);
  const auto& log = in.log;
  // The samples are taken as uniformly spaced: a sensor samples on its own clock, and host
  // arrival times (bursty over USB or serial) only say how many samples there are per second.
  const double span = log.imu.back().t_s - log.imu.front().t_s;
  const double rate = a.rate_hz.value_or(static_cast<double>(log.imu.size() - 1) / span);
  if (!(rate > 0.0) || !std::isfinite(rate)) throw InputError{"--rate-hz must be positive"};
  if (log.imu.size() < 100)
    throw InputError{log.source + ": " + std::to_string(log.imu.size()) +
                     " samples; an Allan deviation needs a long static log"};
  const auto an = analysis::analyse_allan(log.imu, rate);
  const std::filesystem::path out_dir = std::filesystem::path(a.output).parent_path();
  const auto csv = out_dir / "allan.csv", svg = out_dir / "allan.svg";
  io::write_file_atomically(csv, analysis::allan_csv(an));
  io::write_file_atomically(svg, analysis::allan_svg(an, "Allan deviation of " + log.source));
  YAML::Node n;
  n["source"] = source_node(log.source, log.imu.size(), log.imu.front().t_s, log.imu.back().t_s);
  n["rate_hz"] = rate;
  n["duration_s"] = an.duration_s;
  n["csv"] = csv.filename().string();
  n["plot"] = svg.filename().string();
  YAML::Node gyro, accel;
  const char* axes[3] = {"x", "y", "z"};
  fmt::print("{}: {} samples at {:.4g} Hz ({:.0f} s)\n", log.source, an.samples, rate,
             an.duration_s);
  for (int c = 0; c < 6; ++c) {
    const auto& ch = an.channels[static_cast<std::size_t>(c)];
    (c < 3 ? gyro : accel)[axes[c % 3]] = fit_node(ch, c < 3);
    const auto show = [](const std::optional<double>& v) {
      return v ? fmt::format("{:.3g}", *v) : std::string("-");
    };
    fmt::print("{:<8} N {:>9} {}*s^0.5  B {:>9} {} (tau {:>5})  K {:>9} {}/s^0.5\n", ch.name,
               show(ch.fit.white_ieee), ch.unit, show(ch.fit.bias_instability), ch.unit,
               show(ch.fit.bias_instability_tau_s), show(ch.fit.rate_random_walk_ieee), ch.unit);
  }
  n["gyro"] = gyro;
  n["accel"] = accel;
  fmt::print("wrote {} and {}\n", csv.string(), svg.string());
  write_section(a, "allan", n);
}

void add_common(CLI::App* cmd, const std::shared_ptr<CommonArgs>& a, bool many) {
  auto* logs = cmd->add_option(
      "log", a->logs,
      many ? "logs: one with six rests, or one static log per position"
           : "run folder, imu.csv/mag.csv, a log described by --format (and its magnetometer "
             "file when the format has it in a second file), or a CSV mapped with --columns");
  logs->required();
  if (!many) logs->expected(1, 2);
  auto* format =
      cmd->add_option("--format", a->format,
                      "format file describing a foreign log, as for rig replay (docs/replay.md)");
  auto& sh = a->shorthand;
  const auto unit_help = [](replay::Quantity q) { return replay::unit_list(q); };
  CLI::Option* shorthand[] = {
      cmd->add_option("--columns", sh.columns,
                      "foreign CSV: KEY=COLUMN,... with keys t, fx fy fz (ax..), wx wy wz (gx..), "
                      "mx my mz; COLUMN a "
                      "header name or 1-based index, '-' in front flips the sign"),
      cmd->add_option("--time-unit", sh.time_unit, unit_help(replay::Quantity::kTime))
          ->capture_default_str(),
      cmd->add_option("--accel-unit", sh.accel_unit, unit_help(replay::Quantity::kSpecificForce))
          ->capture_default_str(),
      cmd->add_option("--gyro-unit", sh.gyro_unit, unit_help(replay::Quantity::kAngularRate))
          ->capture_default_str(),
      cmd->add_option("--mag-unit", sh.mag_unit, unit_help(replay::Quantity::kMagneticField))
          ->capture_default_str(),
      cmd->add_option("--delimiter", sh.delimiter, "cell separator: one character, tab or space")
          ->capture_default_str()};
  // A format file is the whole description: the shorthand would be a second one.
  for (CLI::Option* o : shorthand) format->excludes(o);
  cmd->add_option("-o,--output", a->output,
                  "calibration YAML (its section is replaced, the others kept)")
      ->capture_default_str();
  cmd->add_option("--site", a->site,
                  "LAT_DEG,LON_DEG[,HEIGHT_M[,YYYY-MM-DD]] (default: the run folder's record.json, "
                  "else the format's "
                  "site:, else Mexicali)");
}

void run_checked(void (*fn)(const CommonArgs&), const CommonArgs& a) {
  try {
    fn(a);
  } catch (const InputError& e) {
    std::cerr << "rig calibrate: error: " << e.message << "\n";
    throw CLI::RuntimeError(kExitBadInput);
  } catch (const std::invalid_argument& e) {
    std::cerr << "rig calibrate: error: " << e.what() << "\n";
    throw CLI::RuntimeError(kExitBadInput);
  }
}

}  // namespace

void add_calibrate_command(CLI::App& app) {
  auto* cal = app.add_subcommand(
      "calibrate", "IMU calibration: biases, six-position test, magnetometer, Allan deviation");
  cal->require_subcommand(1);

  auto bias = std::make_shared<CommonArgs>();
  auto* b = cal->add_subcommand("imu-bias", "gyro and accel biases and noise of a static log");
  add_common(b, bias, false);
  b->add_option("--up", bias->up,
                "body axis pointing up during the log: +x..-z or auto (default -z: level FRD)");
  b->add_option("--heading-deg", bias->heading_deg,
                "heading of body x (level log): removes the Earth rate");
  b->add_option("--gravity-mps2", bias->gravity_mps2,
                "gravity (default: normal gravity at the site)");
  b->callback([bias] { run_checked(imu_bias, *bias); });

  auto six = std::make_shared<CommonArgs>();
  auto* s = cal->add_subcommand(
      "six-position", "accel bias and scale per axis from six rests (each axis up and down)");
  add_common(s, six, true);
  s->add_option("--gravity-mps2", six->gravity_mps2,
                "gravity (default: normal gravity at the site)");
  s->callback([six] { run_checked(six_position, *six); });

  auto mg = std::make_shared<CommonArgs>();
  auto* m = cal->add_subcommand(
      "mag", "hard/soft iron from a tumble: min/max and ellipsoid fit, scored against the WMM");
  add_common(m, mg, false);
  m->callback([mg] { run_checked(mag, *mg); });

  auto al = std::make_shared<CommonArgs>();
  auto* l = cal->add_subcommand(
      "allan", "Allan deviation of a static log: N, B, K per axis, allan.csv and allan.svg");
  add_common(l, al, false);
  l->add_option("--rate-hz", al->rate_hz,
                "sample rate (default: samples per second of the time column)");
  l->callback([al] { run_checked(allan, *al); });
}

}  // namespace rig::commands
