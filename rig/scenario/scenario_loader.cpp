#include "rig/scenario/scenario_loader.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <functional>
#include <initializer_list>
#include <limits>
#include <numbers>
#include <optional>
#include <sstream>
#include <stdexcept>

#include "hikz/pipelines.h"
#include "hikz/units.h"
#include "hikz/wmm.h"
#include "rig/calibration/calibration_file.h"
#include "rig/io/csv_table.h"
#include "rig/io/files.h"
#include "rig/kinematics/motion_profile.h"
#include "rig/scenario/yaml_reader.h"

namespace rig::scenario {

namespace fs = std::filesystem;
using kinematics::MotionProfile;
using kinematics::ProfileShape;

void read_site(yaml::Reader& r, const yaml::Node* n, env::Site& site, SiteField field) {
  using namespace yaml;  // NOLINT(google-build-using-namespace)
  if (n == nullptr) return;
  MapReader m(r, n, "site",
              {"name", "latitude_deg", "longitude_deg", "height_m", "date", "decimal_year"});
  m.text("name", site.name);
  m.number("latitude_deg", site.latitude_deg, closed(-90, 90));
  m.number("longitude_deg", site.longitude_deg, closed(-180, 180));
  m.number("height_m", site.height_m, closed(-1000, 10000));
  if (m.has("date") && m.has("decimal_year")) {
    r.error(m.mark_of("decimal_year"), "site: give either date or decimal_year, not both");
    return;
  }
  // Any date of the satellite era reads; a magnetic model is needed only where a magnetometer
  // is (the WMM's field, declination and intensity), and then the date must be inside one.
  const Range any_date = make_range(1900.0, 2100.0, false, true);
  const auto check_model = [&](const YAML::Mark& at, const std::string& what, double year) {
    if (field == SiteField::kNeeded && env::magnetic_model_at(year) == nullptr)
      r.error(at, "site: " + what + " is outside every built-in magnetic model (" +
                      env::magnetic_model_list() +
                      "); only a log without a magnetometer may have such a date");
  };
  if (m.has("date")) {
    std::string date;
    if (!m.text("date", date)) return;
    int y = 0, mo = 0, d = 0;
    char extra = 0;
    const bool shaped =
        date.size() == 10 && std::sscanf(date.c_str(), "%4d-%2d-%2d%c", &y, &mo, &d, &extra) == 3;
    double year = 0.0;
    try {
      if (!shaped) throw std::invalid_argument("shape");
      year = hikz::decimal_year_from_date(y, mo, d);
    } catch (const std::exception&) {
      r.error(m.mark_of("date"), "site: date '" + date + "' is not a calendar date YYYY-MM-DD");
      return;
    }
    if (!any_date.contains(year)) {
      r.error(m.mark_of("date"), "site: date " + date + " is outside 1900-2100");
      return;
    }
    check_model(m.mark_of("date"), "date " + date, year);
    site.decimal_year = year;
  } else if (m.has("decimal_year")) {
    if (m.number("decimal_year", site.decimal_year, any_date))
      check_model(m.mark_of("decimal_year"), "decimal_year " + fmt_num(site.decimal_year),
                  site.decimal_year);
  }
}

namespace {

using hikz::kRadPerDeg;
constexpr double kMm = 1e-3;
constexpr double kG = 9.80665;  ///< standard gravity: the unit "g" of the IMU and of records
constexpr double kMicroTesla = 1e-6;
using namespace yaml;  // NOLINT(google-build-using-namespace): the loader is written in its terms

// ---------------------------------------------------------------- playback records

/// Length of a ground-motion record in s, when its header or its time column tells it.
std::optional<double> record_length_s(const fs::path& file) {
  std::string ext = file.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (ext == ".at2") {
    // PEER NGA header (also in the QString copy of El Centro): "NPTS=  1560, DT= .02000 SEC".
    std::ifstream in(file);
    std::string head(8192, '\0');
    in.read(head.data(), static_cast<std::streamsize>(head.size()));
    head.resize(static_cast<std::size_t>(in.gcount()));
    const auto npts = head.find("NPTS=");
    const auto dt = head.find("DT=");
    if (npts == std::string::npos || dt == std::string::npos) return std::nullopt;
    try {
      const double n = std::stod(head.substr(npts + 5, 20));
      const double d = std::stod(head.substr(dt + 3, 20));
      if (n > 0.0 && d > 0.0) return n * d;
    } catch (const std::exception&) {
    }
    return std::nullopt;
  }
  const auto table = io::read_csv(file);
  if (!table) return std::nullopt;
  const auto t = table.value().numeric_column(0);
  if (!t || t.value().size() < 2) return std::nullopt;
  return t.value().back() - t.value().front();
}

// ---------------------------------------------------------------- the scenario

/// Which tables move the IMU for each mount.
bool mount_uses(MountOn on, std::string_view table) {
  switch (on) {
    case MountOn::kLinear:
      return table == "linear";
    case MountOn::kRotary:
      return table == "rotary";
    case MountOn::kRotaryOnLinear:
      return table == "linear" || table == "rotary";
    case MountOn::kShaker:
      return table == "shaker";
    case MountOn::kTilt:
      return table == "tilt";
  }
  return false;
}

const std::vector<std::pair<std::string, MountOn>> kMountNames = {
    {"linear", MountOn::kLinear},
    {"rotary", MountOn::kRotary},
    {"rotary_on_linear", MountOn::kRotaryOnLinear},
    {"shaker", MountOn::kShaker},
    {"tilt", MountOn::kTilt}};

std::string mount_name(MountOn on) {
  for (const auto& m : kMountNames) {
    if (m.second == on) return m.first;
  }
  return "?";
}

const std::vector<std::pair<std::string, ProfileShape>> kProfiles = {
    {"s_curve", ProfileShape::kSCurve}, {"trapezoidal", ProfileShape::kTrapezoidal}};

const std::vector<std::string> kStepTypes = {"rest", "move",     "turn", "move_turn",
                                             "sine", "playback", "tilt"};

/// The state of every table during the step simulation, and the scenario's duration so far.
struct TableState {
  double pos_m[3] = {0.0, 0.0, 0.0};
  double yaw_rad = 0.0;
  double roll_rad = 0.0, pitch_rad = 0.0;
};

class ScenarioReader {
 public:
  ScenarioReader(Diagnostics& d, fs::path base_dir, const LoadOptions& o)
      : r_(d), base_dir_(std::move(base_dir)), options_(o) {}

  void read(const Node& root, Scenario& s) {
    MapReader top(
        r_, &root, "the scenario",
        {"schema_version", "name", "description", "site", "tables", "mount", "imu", "steps",
         "algorithms", "metrics", "references", "repetitions", "seed", "calibration", "faults"});
    if (!top.valid()) return;
    if (top.integer("schema_version", s.schema_version, closed(1, 1000)) && s.schema_version != 1) {
      r_.error(top.mark_of("schema_version"), "schema_version " + std::to_string(s.schema_version) +
                                                  " is not supported (allowed: 1)");
    }
    if (top.text("name", s.name) && !io::is_safe_path_component(s.name)) {
      // The name becomes part of the run's folder (results/<time>-<name>-r<k>-s<seed>): a name
      // that could leave the results folder ("../x", "/tmp/x") is refused before anything runs.
      r_.error(top.mark_of("name"),
               "name '" + s.name +
                   "' cannot name a results folder (allowed: letters, digits, '_', '-', '.', "
                   "at most 128 characters, not '.' or '..')");
    }
    top.text("description", s.description, false, false);
    read_site(top.child("site", Node::Kind::kMap), s.site);
    const Node* tables = top.child("tables", Node::Kind::kMap, true);
    read_tables(tables, s.tables);
    read_mount(top.child("mount", Node::Kind::kMap), s);
    read_imu(top.child("imu", Node::Kind::kMap), s.imu);
    read_algorithms(top.child("algorithms", Node::Kind::kSequence), s);
    read_metrics(top.child("metrics", Node::Kind::kSequence), s);
    read_references(top.child("references", Node::Kind::kSequence), s);
    top.integer("repetitions", s.repetitions, closed(1, 100000));
    top.unsigned64("seed", s.seed);
    s.imu.errors.seed = s.seed;  // one seed for the scenario; the runner adds the repetition index
    read_steps(top.child("steps", Node::Kind::kSequence, true), s);
    read_calibration(top, s);
    read_faults(top.child("faults", Node::Kind::kSequence), s);
  }

 private:
  // ------------------------------------------------------------ calibration
  /// `calibration: FILE`: a `rig calibrate` file whose corrections the estimators' input gets.
  void read_calibration(MapReader& top, Scenario& s) {
    if (!top.has("calibration")) return;
    std::string file;
    if (!top.text("calibration", file, false)) return;
    fs::path p(file);
    if (p.is_relative()) p = base_dir_ / p;
    s.calibration_file = p.lexically_normal().string();
    if (!options_.check_files) return;
    const auto loaded = calibration::load_imu_correction(p);
    if (!loaded)
      r_.diag.add(top.mark_of("calibration"),
                  "calibration: " + loaded.error().to_string() +
                      " (relative paths resolve against the scenario file's folder)",
                  loaded.error().kind == io::ErrorKind::kSystemFailure ? ErrorKind::kSystemFailure
                                                                       : ErrorKind::kInvalidInput);
  }

  // ------------------------------------------------------------ faults
  /// `faults:` a list of fault specs, each the text of a `rig run --fault` option.
  void read_faults(const Node* n, Scenario& s) {
    if (n == nullptr) return;
    for (const Node& c : n->children) {
      if (c.kind != Node::Kind::kScalar) {
        r_.error(c.mark,
                 std::string("faults: each item is a fault spec text such as "
                             "'silence,device=table,dir=to-device,at=step+0.5,for=2', not ") +
                     kind_name(c));
        continue;
      }
      auto f = parse_fault(c.value);
      if (auto* msg = std::get_if<std::string>(&f))
        r_.error(c.mark, "faults: " + *msg);
      else
        s.faults.push_back(std::get<FaultSpec>(f));
    }
  }

  // ------------------------------------------------------------ site
  void read_site(const Node* n, env::Site& site) { scenario::read_site(r_, n, site); }

  // ------------------------------------------------------------ tables
  void read_linear_axis(const Node* n, const std::string& what, LinearAxisLimits& a) {
    if (n == nullptr) return;
    MapReader m(r_, n, what, {"min_m", "max_m", "max_speed_mps", "max_accel_mps2"});
    m.number("min_m", a.min_m, closed(-10, 0));
    m.number("max_m", a.max_m, closed(0, 10));
    m.number("max_speed_mps", a.max_speed_mps, positive(10));
    m.number("max_accel_mps2", a.max_accel_mps2, positive(100));
    if (a.min_m >= a.max_m) r_.error(m.mark(), what + ": min_m must be less than max_m");
  }

  void read_tables(const Node* n, Tables& t) {
    if (n == nullptr) return;
    MapReader m(r_, n, "tables", {"linear", "rotary", "tilt", "shaker"});
    // A table is present when its key is; its settings default to the struct's.
    if (const Node* lin = m.find("linear")) {
      t.linear.present = true;
      if (lin->kind != Node::Kind::kNull) {
        MapReader l(r_, lin, "tables.linear", {"has_y", "has_z", "x", "y", "z"});
        l.boolean("has_y", t.linear.has_y);
        l.boolean("has_z", t.linear.has_z);
        read_linear_axis(l.child("x", Node::Kind::kMap), "tables.linear.x", t.linear.x);
        read_linear_axis(l.child("y", Node::Kind::kMap), "tables.linear.y", t.linear.y);
        read_linear_axis(l.child("z", Node::Kind::kMap), "tables.linear.z", t.linear.z);
        if (l.has("y") && !t.linear.has_y)
          r_.error(l.mark_of("y"), "tables.linear: y limits given but has_y is false");
        if (l.has("z") && !t.linear.has_z)
          r_.error(l.mark_of("z"),
                   "tables.linear: z limits given but has_z is false (set has_z: true for the "
                   "3-axis table)");
      }
    }
    if (const Node* rot = m.find("rotary")) {
      t.rotary.present = true;
      if (rot->kind != Node::Kind::kNull) {
        MapReader r(r_, rot, "tables.rotary",
                    {"max_rate_dps", "max_accel_dps2", "min_angle_deg", "max_angle_deg"});
        r.number("max_rate_dps", t.rotary.max_rate_radps, positive(3600), kRadPerDeg);
        r.number("max_accel_dps2", t.rotary.max_accel_radps2, positive(36000), kRadPerDeg);
        r.number("min_angle_deg", t.rotary.min_angle_rad, closed(-36000, 0), kRadPerDeg);
        r.number("max_angle_deg", t.rotary.max_angle_rad, closed(0, 36000), kRadPerDeg);
        if (t.rotary.min_angle_rad >= t.rotary.max_angle_rad) {
          r_.error(r.mark(), "tables.rotary: min_angle_deg must be less than max_angle_deg");
        }
      }
    }
    if (const Node* tilt = m.find("tilt")) {
      t.tilt.present = true;
      if (tilt->kind != Node::Kind::kNull) {
        MapReader r(r_, tilt, "tables.tilt", {"max_tilt_deg", "max_rate_dps", "max_accel_dps2"});
        r.number("max_tilt_deg", t.tilt.max_tilt_rad, positive(180), kRadPerDeg);
        r.number("max_rate_dps", t.tilt.max_rate_radps, positive(360), kRadPerDeg);
        r.number("max_accel_dps2", t.tilt.max_accel_radps2, positive(3600), kRadPerDeg);
      }
    }
    if (const Node* sh = m.find("shaker")) {
      t.shaker.present = true;
      if (sh->kind != Node::Kind::kNull) read_shaker(sh, t.shaker);
    }
  }

  void read_shaker(const Node* n, ShakingTable& sh) {
    MapReader m(r_, n, "tables.shaker",
                {"stroke_limit_mm", "platform_mass_kg", "friction_N", "stepper", "structure"});
    m.number("stroke_limit_mm", sh.stroke_limit_m, positive(1000), kMm);
    m.number("platform_mass_kg", sh.platform_mass_kg, positive(100));
    m.number("friction_N", sh.friction_N, non_negative(1000));
    if (const Node* st = m.child("stepper", Node::Kind::kMap)) {
      MapReader s(r_, st, "tables.shaker.stepper",
                  {"steps_per_rev", "microstepping", "mm_per_rev", "holding_torque_Nm",
                   "rotor_inertia_kgm2", "corner_full_steps_hz", "max_step_rate_hz"});
      s.number("steps_per_rev", sh.stepper.steps_per_rev, positive(100000));
      if (s.integer("microstepping", sh.stepper.microstepping, closed(1, 256))) {
        const int u = sh.stepper.microstepping;
        if ((u & (u - 1)) != 0) {
          r_.error(s.mark_of("microstepping"),
                   "tables.shaker.stepper: microstepping " + std::to_string(u) +
                       " is not a power of two (allowed: 1, 2, 4, ..., 256)");
        }
      }
      s.number("mm_per_rev", sh.stepper.mm_per_rev, positive(1000));
      s.number("holding_torque_Nm", sh.stepper.holding_torque_Nm, positive(100));
      s.number("rotor_inertia_kgm2", sh.stepper.rotor_inertia_kgm2, positive(1));
      s.number("corner_full_steps_hz", sh.stepper.corner_full_steps_hz, positive(1e6));
      s.number("max_step_rate_hz", sh.stepper.max_step_rate_hz, positive(1e7));
    }
    if (const Node* st = m.child("structure", Node::Kind::kMap)) {
      MapReader s(r_, st, "tables.shaker.structure",
                  {"m1_kg", "m2_kg", "k1_Npm", "k2_Npm", "zeta"});
      s.number("m1_kg", sh.structure.m1_kg, positive(100));
      s.number("m2_kg", sh.structure.m2_kg, positive(100));
      s.number("k1_Npm", sh.structure.k1_Npm, positive(1e8));
      s.number("k2_Npm", sh.structure.k2_Npm, positive(1e8));
      s.number("zeta", sh.structure.zeta, make_range(0.0, 1.0, false, true));
    }
  }

  // ------------------------------------------------------------ mount
  void read_mount(const Node* n, Scenario& s) {
    YAML::Mark where = n != nullptr ? n->mark : YAML::Mark::null_mark();
    if (n != nullptr) {
      MapReader m(r_, n, "mount", {"on", "roll_deg", "pitch_deg", "yaw_deg", "table_heading_deg"});
      m.choice("on", s.mount.on, kMountNames);
      where = m.mark_of("on");
      m.number("roll_deg", s.mount.rpy_rad.x(), closed(-180, 180), kRadPerDeg);
      m.number("pitch_deg", s.mount.rpy_rad.y(), closed(-90, 90), kRadPerDeg);
      m.number("yaw_deg", s.mount.rpy_rad.z(), closed(-180, 180), kRadPerDeg);
      m.number("table_heading_deg", s.mount.table_heading_rad, closed(-360, 360), kRadPerDeg);
    }
    const Tables& t = s.tables;
    for (const auto& [name, present] : {std::pair<std::string, bool>{"linear", t.linear.present},
                                        {"rotary", t.rotary.present},
                                        {"shaker", t.shaker.present},
                                        {"tilt", t.tilt.present}}) {
      if (mount_uses(s.mount.on, name) && !present) {
        r_.error(where, "mount.on is " + mount_name(s.mount.on) +
                            (n == nullptr || !has_key(n, "on") ? " (the default)" : "") +
                            " but tables has no " + name + " table; add tables." + name +
                            " or set mount.on (allowed: " + mount_choices() + ")");
      }
    }
  }
  static bool has_key(const Node* n, std::string_view key) {
    return std::any_of(n->children.begin(), n->children.end(),
                       [&](const Node& c) { return c.key == key; });
  }
  static std::string mount_choices() {
    std::vector<std::string> v;
    for (const auto& m : kMountNames) v.push_back(m.first);
    return join(v);
  }

  // ------------------------------------------------------------ IMU
  void read_triad(const Node* n, const std::string& what, InertialSensorErrors& e, bool gyro) {
    if (n == nullptr) return;
    // Gyro keys in deg/s, accel keys in mg: the datasheet's units.
    const std::string u = gyro ? "dps" : "mg";
    const double scale = gyro ? kRadPerDeg : 1e-3 * kG;
    MapReader m(r_, n, what,
                {"noise_density_" + u + "_rthz", "turn_on_bias_" + u, "bias_instability_" + u,
                 "bias_correlation_s", "bias_random_walk_" + u + "_per_s_rthz",
                 "scale_factor_percent", "misalignment_deg"});
    m.number("noise_density_" + u + "_rthz", e.noise_density, non_negative(gyro ? 10 : 100), scale);
    m.number("turn_on_bias_" + u, e.turn_on_bias_sigma, non_negative(gyro ? 100 : 1000), scale);
    m.number("bias_instability_" + u, e.bias_instability_sigma, non_negative(gyro ? 10 : 100),
             scale);
    m.number("bias_correlation_s", e.bias_correlation_s, positive(1e6));
    m.number("bias_random_walk_" + u + "_per_s_rthz", e.bias_random_walk,
             non_negative(gyro ? 10 : 100), scale);
    m.number("scale_factor_percent", e.scale_factor_sigma, non_negative(10), 0.01);
    m.number("misalignment_deg", e.misalignment_sigma_rad, non_negative(10), kRadPerDeg);
  }

  void read_vec3(const Node* n, const std::string& what, Vec3& out, Range range, double scale) {
    if (n == nullptr) return;
    if (n->kind != Node::Kind::kSequence || n->children.size() != 3) {
      r_.error(n->mark, what + " must be a list of 3 numbers");
      return;
    }
    for (int i = 0; i < 3; ++i) {
      const Node& c = n->children[static_cast<std::size_t>(i)];
      double x = 0.0;
      if (c.kind != Node::Kind::kScalar || !c.plain ||
          parse_double(c.value, x) != NumberError::kNone || !range.contains(x)) {
        r_.error(c.mark,
                 what + " must hold finite numbers (allowed: " + range.describe("value") + ")");
        return;
      }
      out[i] = x * scale;
    }
  }

  void read_imu(const Node* n, ImuSettings& imu) {
    if (n == nullptr) return;
    MapReader m(r_, n, "imu",
                {"accel_range_g", "gyro_range_dps", "dlpf_config", "rate_hz", "mag_rate_hz",
                 "temperature_C", "temperature_drift_C_per_s", "errors"});
    // MPU-9250 register map: ACCEL_FS_SEL, GYRO_FS_SEL, DLPF_CFG, SMPLRT_DIV; AK8963 CNTL1 modes.
    if (m.number("accel_range_g", imu.accel_range_g, closed(2, 16)) &&
        !one_of(imu.accel_range_g, {2, 4, 8, 16})) {
      r_.error(m.mark_of("accel_range_g"), "imu: the MPU-9250 has no accel range of " +
                                               fmt_num(imu.accel_range_g) +
                                               " g (allowed: 2, 4, 8, 16)");
    }
    if (m.number("gyro_range_dps", imu.gyro_range_dps, closed(250, 2000)) &&
        !one_of(imu.gyro_range_dps, {250, 500, 1000, 2000})) {
      r_.error(m.mark_of("gyro_range_dps"), "imu: the MPU-9250 has no gyro range of " +
                                                fmt_num(imu.gyro_range_dps) +
                                                " dps (allowed: 250, 500, 1000, 2000)");
    }
    const bool dlpf_ok =
        m.integer("dlpf_config", imu.dlpf_config, closed(0, 7)) || !m.has("dlpf_config");
    if (m.number("rate_hz", imu.rate_hz, positive(8000)) && dlpf_ok) {
      check_sample_rate(m, imu);
    } else if (dlpf_ok && m.has("dlpf_config")) {
      check_sample_rate(m, imu);
    }
    if (m.number("mag_rate_hz", imu.mag_rate_hz, positive(100)) &&
        !one_of(imu.mag_rate_hz, {8, 100})) {
      r_.error(m.mark_of("mag_rate_hz"), "imu: the AK8963 has no continuous rate of " +
                                             fmt_num(imu.mag_rate_hz) +
                                             " Hz (allowed: 8 (mode 1), 100 (mode 2))");
    }
    m.number("temperature_C", imu.temperature_C, closed(-40, 85));  // operating range
    m.number("temperature_drift_C_per_s", imu.temperature_drift_C_per_s, closed(-1, 1));
    if (const Node* e = m.child("errors", Node::Kind::kMap)) {
      MapReader er(r_, e, "imu.errors",
                   {"gyro", "accel", "mag_noise_uT", "mag_hard_iron_uT", "mag_soft_iron",
                    "mag_residual_hard_iron_uT", "mag_residual_soft_iron_percent"});
      read_triad(er.child("gyro", Node::Kind::kMap), "imu.errors.gyro", imu.errors.gyro, true);
      read_triad(er.child("accel", Node::Kind::kMap), "imu.errors.accel", imu.errors.accel, false);
      er.number("mag_noise_uT", imu.errors.mag_noise_sigma_T, non_negative(100), kMicroTesla);
      er.number("mag_residual_hard_iron_uT", imu.errors.mag_residual_hard_iron_sigma_T,
                non_negative(100), kMicroTesla);
      er.number("mag_residual_soft_iron_percent", imu.errors.mag_residual_soft_iron_sigma,
                closed(0, 20), 0.01);
      read_vec3(er.find("mag_hard_iron_uT"), "imu.errors.mag_hard_iron_uT",
                imu.errors.mag_hard_iron_T, closed(-1000, 1000), kMicroTesla);
      if (const Node* si = er.child("mag_soft_iron", Node::Kind::kSequence)) {
        if (si->children.size() != 3) {
          r_.error(si->mark,
                   "imu.errors.mag_soft_iron must be a 3x3 matrix: a list of 3 rows of 3 numbers");
        } else {
          Vec3 rows[3];
          const std::size_t before = r_.diag.size();
          for (std::size_t i = 0; i < 3; ++i) {
            read_vec3(&si->children[i], "imu.errors.mag_soft_iron row " + std::to_string(i + 1),
                      rows[i], closed(-10, 10), 1.0);
          }
          if (r_.diag.size() == before) {
            hikz::Mat3 M;
            for (int i = 0; i < 3; ++i) M.row(i) = rows[i].transpose();
            if (std::abs(M.determinant()) < 1e-6) {
              r_.error(si->mark,
                       "imu.errors.mag_soft_iron must be invertible (its determinant is " +
                           fmt_num(M.determinant()) + ")");
            } else {
              imu.errors.mag_soft_iron = M;
            }
          }
        }
      }
    }
  }

  static bool one_of(double x, std::initializer_list<double> allowed) {
    return std::any_of(allowed.begin(), allowed.end(), [x](double a) { return x == a; });
  }

  void check_sample_rate(MapReader& m, const ImuSettings& imu) {
    const YAML::Mark& where = m.has("rate_hz") ? m.mark_of("rate_hz") : m.mark_of("dlpf_config");
    if (imu.dlpf_config == 0 || imu.dlpf_config == 7) {
      // The sample-rate divider only acts when 0 < DLPF_CFG < 7; otherwise the gyro runs at 8 kHz.
      if (imu.rate_hz != 8000.0) {
        r_.error(where, "imu: with dlpf_config " + std::to_string(imu.dlpf_config) +
                            " the MPU-9250 outputs 8000 Hz and ignores its rate divider (rate_hz " +
                            fmt_num(imu.rate_hz) +
                            "; use dlpf_config 1..6 for 1000 / (1 + SMPLRT_DIV) Hz)");
      }
      return;
    }
    // ODR = 1 kHz / (1 + SMPLRT_DIV), SMPLRT_DIV = 0..255.
    const double div = 1000.0 / imu.rate_hz;
    const double n = std::round(div);
    if (n < 1.0 || n > 256.0 || std::abs(div - n) > 1e-9 * n) {
      r_.error(where,
               "imu: the MPU-9250 cannot output rate_hz " + fmt_num(imu.rate_hz) +
                   " (allowed: 1000 / n Hz for n = 1..256, e.g. 1000, 500, 250, 200, 125, 100)");
    }
  }

  // ------------------------------------------------------------ algorithms and judging
  void read_algorithms(const Node* n, Scenario& s) {
    if (n == nullptr) return;
    const auto& known = algorithm_names();
    std::vector<std::string> out;
    for (const Node& c : n->children) {
      if (c.kind != Node::Kind::kScalar) {
        r_.error(c.mark, std::string("algorithms: each entry must be a pipeline name, found ") +
                             kind_name(c));
        continue;
      }
      if (std::find(known.begin(), known.end(), c.value) == known.end()) {
        r_.error(c.mark, "algorithms: unknown algorithm '" + c.value + "'" +
                             did_you_mean(c.value, known) + " (allowed: " + join(known) + ")");
        continue;
      }
      if (std::find(out.begin(), out.end(), c.value) != out.end()) {
        r_.error(c.mark, "algorithms: '" + c.value + "' is listed twice");
        continue;
      }
      out.push_back(c.value);
    }
    if (n->children.empty())
      r_.error(n->mark, "algorithms: the list is empty (allowed: " + join(known) + ")");
    s.algorithms = out;
  }

  bool check_algorithm(const Node* n, const std::string& what, const std::string& name,
                       const Scenario& s, bool allow_star) {
    const auto& known = algorithm_names();
    if (allow_star && name == "*") return true;
    if (std::find(known.begin(), known.end(), name) == known.end()) {
      r_.error(n->mark, what + ": unknown algorithm '" + name + "'" + did_you_mean(name, known) +
                            " (allowed: " + (allow_star ? "*, " : "") + join(known) + ")");
      return false;
    }
    if (allow_star &&
        std::find(s.algorithms.begin(), s.algorithms.end(), name) == s.algorithms.end()) {
      r_.error(n->mark, what + ": algorithm '" + name +
                            "' is not run by this scenario (algorithms: " + join(s.algorithms) +
                            ")");
      return false;
    }
    return true;
  }

  void read_metrics(const Node* n, Scenario& s) {
    if (n == nullptr) return;
    std::size_t i = 0;
    for (const Node& c : n->children) {
      ++i;
      const std::string what = "metrics[" + std::to_string(i) + "]";
      MapReader m(r_, &c, what, {"name", "algorithm", "min", "max"});
      if (!m.valid()) continue;
      MetricLimit lim;
      lim.where = mark_of(c.mark);
      lim.algorithm = std::string(
          1, '*');  // every algorithm (assigning "*" trips a GCC 12 -Wrestrict false positive)
      m.text("name", lim.metric, true);
      if (m.text("algorithm", lim.algorithm))
        check_algorithm(m.find("algorithm"), what, lim.algorithm, s, true);
      double v = 0.0;
      if (m.number("min", v, Range{})) lim.min = v;
      if (m.number("max", v, Range{})) lim.max = v;
      if (!m.has("min") && !m.has("max"))
        r_.error(c.mark, what + " needs a limit: min, max or both");
      if (lim.min && lim.max && *lim.min > *lim.max) {
        r_.error(m.mark_of("min"), what + ": min " + fmt_num(*lim.min) + " is greater than max " +
                                       fmt_num(*lim.max) + " (allowed: min <= max)");
      }
      s.limits.push_back(std::move(lim));
    }
  }

  void read_references(const Node* n, Scenario& s) {
    if (n == nullptr) return;
    std::size_t i = 0;
    for (const Node& c : n->children) {
      ++i;
      const std::string what = "references[" + std::to_string(i) + "]";
      MapReader m(r_, &c, what, {"source", "algorithm", "metric", "value", "unit"});
      if (!m.valid()) continue;
      ReferenceValue ref;
      m.text("source", ref.source, true);
      if (m.text("algorithm", ref.algorithm, true))
        check_algorithm(m.find("algorithm"), what, ref.algorithm, s, false);
      m.text("metric", ref.metric, true);
      m.number("value", ref.value, Range{}, 1.0, true);
      m.text("unit", ref.unit, false, false);
      s.references.push_back(std::move(ref));
    }
  }

  // ------------------------------------------------------------ steps
  SourceMark mark_of(const YAML::Mark& m) const {
    SourceMark sm;
    sm.file = r_.diag.file();
    if (!m.is_null()) {
      sm.line = m.line + 1;
      sm.column = m.column + 1;
    }
    return sm;
  }

  bool need_table(const Scenario& s, const Node& at, const std::string& step,
                  const std::string& table, bool present) {
    if (!present) {
      r_.error(at.key_mark, "a " + step + " step needs the " + table +
                                " table, which is not present in tables: (add tables." + table +
                                ")");
      return false;
    }
    if (!mount_uses(s.mount.on, table)) {
      r_.error(at.key_mark, "a " + step + " step moves the " + table +
                                " table but the IMU is mounted on " + mount_name(s.mount.on) +
                                " (mount.on), so it would not move the IMU");
      return false;
    }
    return true;
  }

  std::string step_name(std::size_t i, const Step& st) const {
    return "step " + std::to_string(i) + (st.label.empty() ? "" : " ('" + st.label + "')");
  }

  /// Reads a move and checks it against the axis limits and travel; returns its duration.
  double read_move(const Node& body, const std::string& what, const Scenario& s, MoveStep& mv,
                   TableState& state, const std::string& step) {
    MapReader m(r_, &body, what, {"axis", "distance_m", "speed_mps", "accel_mps2", "profile"});
    if (!m.valid()) return 0.0;
    m.choice<LinearAxis>("axis", mv.axis,
                         {{"x", LinearAxis::kX}, {"y", LinearAxis::kY}, {"z", LinearAxis::kZ}});
    const int ax = static_cast<int>(mv.axis);
    const char* axis_name = ax == 0 ? "x" : ax == 1 ? "y" : "z";
    const LinearTable& lt = s.tables.linear;
    if ((mv.axis == LinearAxis::kY && !lt.has_y) || (mv.axis == LinearAxis::kZ && !lt.has_z)) {
      r_.error(m.mark_of("axis"), what + ": the linear table has no " + axis_name +
                                      " axis (tables.linear.has_" + axis_name + " is false)");
      return 0.0;
    }
    const LinearAxisLimits& lim = ax == 0 ? lt.x : ax == 1 ? lt.y : lt.z;
    const std::string lim_name = std::string("tables.linear.") + axis_name;
    const bool d_ok = m.number("distance_m", mv.distance_m, closed(-10, 10), 1.0, true);
    if (d_ok && mv.distance_m == 0.0) {
      r_.error(m.mark_of("distance_m"),
               what + ": distance_m must not be 0 (use a rest step to wait)");
    }
    m.number("speed_mps", mv.speed_mps,
             positive(lim.max_speed_mps).from(lim_name + ".max_speed_mps"));
    m.number("accel_mps2", mv.accel_mps2,
             positive(lim.max_accel_mps2).from(lim_name + ".max_accel_mps2"));
    // Defaults must also respect the table's limits.
    if (!m.has("speed_mps") && mv.speed_mps > lim.max_speed_mps) {
      r_.error(m.mark(), what + ": the default speed_mps " + fmt_num(mv.speed_mps) + " exceeds " +
                             lim_name + ".max_speed_mps " + fmt_num(lim.max_speed_mps) +
                             "; give speed_mps");
    }
    if (!m.has("accel_mps2") && mv.accel_mps2 > lim.max_accel_mps2) {
      r_.error(m.mark(), what + ": the default accel_mps2 " + fmt_num(mv.accel_mps2) + " exceeds " +
                             lim_name + ".max_accel_mps2 " + fmt_num(lim.max_accel_mps2) +
                             "; give accel_mps2");
    }
    m.choice("profile", mv.profile, kProfiles);
    if (!d_ok || mv.distance_m == 0.0) return 0.0;
    const double before = state.pos_m[ax];
    const double after = before + mv.distance_m;
    state.pos_m[ax] = after;
    if (after < lim.min_m - 1e-12 || after > lim.max_m + 1e-12) {
      r_.error(m.mark_of("distance_m"),
               step + " moves the linear table's " + axis_name + " axis from " + fmt_num(before) +
                   " m to " + fmt_num(after) + " m, beyond its travel [" + fmt_num(lim.min_m) +
                   ", " + fmt_num(lim.max_m) + "] m (" + lim_name + ".min_m/max_m)");
    }
    return MotionProfile(mv.distance_m, mv.speed_mps, mv.accel_mps2, mv.profile).duration();
  }

  double read_turn(const Node& body, const std::string& what, const Scenario& s, TurnStep& tu,
                   TableState& state, const std::string& step) {
    MapReader m(r_, &body, what, {"angle_deg", "rate_dps", "accel_dps2", "profile"});
    if (!m.valid()) return 0.0;
    const RotaryTable& rt = s.tables.rotary;
    const bool a_ok = m.number("angle_deg", tu.angle_rad, closed(-36000, 36000), kRadPerDeg, true);
    if (a_ok && tu.angle_rad == 0.0)
      r_.error(m.mark_of("angle_deg"),
               what + ": angle_deg must not be 0 (use a rest step to wait)");
    m.number("rate_dps", tu.rate_radps,
             positive(rt.max_rate_radps / kRadPerDeg).from("tables.rotary.max_rate_dps"),
             kRadPerDeg);
    m.number("accel_dps2", tu.accel_radps2,
             positive(rt.max_accel_radps2 / kRadPerDeg).from("tables.rotary.max_accel_dps2"),
             kRadPerDeg);
    if (!m.has("rate_dps") && tu.rate_radps > rt.max_rate_radps) {
      r_.error(m.mark(), what + ": the default rate_dps " + fmt_num(tu.rate_radps / kRadPerDeg) +
                             " exceeds tables.rotary.max_rate_dps; give rate_dps");
    }
    if (!m.has("accel_dps2") && tu.accel_radps2 > rt.max_accel_radps2) {
      r_.error(m.mark(), what + ": the default accel_dps2 " +
                             fmt_num(tu.accel_radps2 / kRadPerDeg) +
                             " exceeds tables.rotary.max_accel_dps2; give accel_dps2");
    }
    m.choice("profile", tu.profile, kProfiles);
    if (!a_ok || tu.angle_rad == 0.0) return 0.0;
    const double before = state.yaw_rad;
    state.yaw_rad += tu.angle_rad;
    if (state.yaw_rad < rt.min_angle_rad - 1e-9 || state.yaw_rad > rt.max_angle_rad + 1e-9) {
      r_.error(m.mark_of("angle_deg"),
               step + " turns the rotary table from " + fmt_num(before / kRadPerDeg) + " deg to " +
                   fmt_num(state.yaw_rad / kRadPerDeg) + " deg, beyond its travel [" +
                   fmt_num(rt.min_angle_rad / kRadPerDeg) + ", " +
                   fmt_num(rt.max_angle_rad / kRadPerDeg) +
                   "] deg (tables.rotary.min_angle_deg/max_angle_deg)");
    }
    return MotionProfile(tu.angle_rad, tu.rate_radps, tu.accel_radps2, tu.profile).duration();
  }

  /// Microsteps per second the shaker needs for a platform speed.
  static double step_rate_hz(const ShakingTable& sh, double speed_mps) {
    return speed_mps / (sh.stepper.mm_per_rev * kMm) * sh.stepper.steps_per_rev *
           sh.stepper.microstepping;
  }

  double read_sine(const Node& body, const std::string& what, const Scenario& s, SineStep& si) {
    MapReader m(r_, &body, what, {"frequency_hz", "stroke_mm", "cycles", "ramp_s"});
    if (!m.valid()) return 0.0;
    const ShakingTable& sh = s.tables.shaker;
    const bool f_ok = m.number("frequency_hz", si.frequency_hz, positive(100), 1.0, true);
    const bool s_ok = m.number(
        "stroke_mm", si.stroke_m,
        positive(sh.stroke_limit_m / kMm).from("tables.shaker.stroke_limit_mm"), kMm, true);
    const bool c_ok = m.number("cycles", si.cycles, positive(1e6), 1.0, true);
    const bool r_ok = m.number("ramp_s", si.ramp_s, non_negative(3600)) || !m.has("ramp_s");
    if (!(f_ok && s_ok && c_ok && r_ok)) return 0.0;
    const double duration = si.cycles / si.frequency_hz;
    if (2.0 * si.ramp_s > duration) {
      r_.error(m.mark_of(m.has("ramp_s") ? "ramp_s" : "cycles"),
               what + ": the ramps (2 x ramp_s = " + fmt_num(2.0 * si.ramp_s) +
                   " s) are longer than the sine (" + fmt_num(duration) +
                   " s = cycles / frequency_hz); allowed: ramp_s <= " + fmt_num(duration / 2.0));
    }
    // Peak platform speed of x = stroke/2 sin(2 pi f t) is pi f stroke.
    const double rate = step_rate_hz(sh, std::numbers::pi * si.frequency_hz * si.stroke_m);
    if (rate > sh.stepper.max_step_rate_hz) {
      r_.error(
          m.mark_of("frequency_hz"),
          what + ": " + fmt_num(si.frequency_hz) + " Hz at " + fmt_num(si.stroke_m / kMm) +
              " mm needs " + fmt_num(std::round(rate)) +
              " microsteps/s, above tables.shaker.stepper.max_step_rate_hz " +
              fmt_num(sh.stepper.max_step_rate_hz) + " (allowed: frequency_hz x stroke_mm <= " +
              fmt_num(sh.stepper.max_step_rate_hz * sh.stepper.mm_per_rev /
                      (std::numbers::pi * sh.stepper.steps_per_rev * sh.stepper.microstepping)) +
              " Hz mm)");
    }
    return duration;
  }

  double read_playback(const Node& body, const std::string& what, const Scenario& s,
                       PlaybackStep& pb) {
    MapReader m(r_, &body, what,
                {"file", "column", "unit", "scale_to_stroke_mm", "highpass_hz", "duration_s"});
    if (!m.valid()) return 0.0;
    const ShakingTable& sh = s.tables.shaker;
    m.text("column", pb.column);
    m.choice<std::string>("unit", pb.unit, {{"g", "g"}, {"m/s^2", "m/s^2"}});
    m.number("scale_to_stroke_mm", pb.scale_to_stroke_m,
             positive(sh.stroke_limit_m / kMm).from("tables.shaker.stroke_limit_mm"), kMm);
    if (!m.has("scale_to_stroke_mm") && pb.scale_to_stroke_m > sh.stroke_limit_m) {
      r_.error(m.mark(),
               what + ": the default scale_to_stroke_mm " + fmt_num(pb.scale_to_stroke_m / kMm) +
                   " exceeds tables.shaker.stroke_limit_mm " + fmt_num(sh.stroke_limit_m / kMm));
    }
    m.number("highpass_hz", pb.highpass_hz, non_negative(10));
    m.number("duration_s", pb.duration_s, non_negative(1e5));
    std::string file;
    if (!m.text("file", file, true)) return pb.duration_s;
    std::string ext = fs::path(file).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    if (ext != ".csv" && ext != ".at2") {
      r_.error(m.mark_of("file"), what + ": file '" + file +
                                      "' must be a CSV table (.csv) or a PEER NGA record (.AT2)");
      return pb.duration_s;
    }
    if (ext == ".at2" && m.has("column")) {
      r_.error(m.mark_of("column"),
               what + ": column applies to CSV files only (an .AT2 record has one series)");
    }
    fs::path p(file);
    if (p.is_relative()) p = base_dir_ / p;
    std::error_code abs_ec;
    const fs::path absolute = fs::absolute(p, abs_ec);
    pb.file = (abs_ec ? p : absolute).lexically_normal().string();
    if (!options_.check_files) return pb.duration_s;
    std::error_code ec;
    if (!fs::is_regular_file(p, ec) || !std::ifstream(p).good()) {
      r_.diag.add(m.mark_of("file"),
                  what + ": cannot read the record '" + file + "' (resolved to " + pb.file +
                      "; relative paths resolve against the scenario file's folder)",
                  ErrorKind::kSystemFailure);
      return pb.duration_s;
    }
    const auto length = record_length_s(p);
    if (length && pb.duration_s > *length + 1e-9) {
      r_.error(m.mark_of("duration_s"),
               what + ": duration_s " + fmt_num(pb.duration_s) + " is longer than the record (" +
                   fmt_num(*length) + " s); allowed: 0 (the whole record) to " + fmt_num(*length));
    }
    return pb.duration_s > 0.0 ? pb.duration_s : length.value_or(0.0);
  }

  double read_tilt(const Node& body, const std::string& what, const Scenario& s, TiltStep& ti,
                   TableState& state, const std::string& step) {
    MapReader m(r_, &body, what, {"roll_deg", "pitch_deg", "rate_dps", "accel_dps2"});
    if (!m.valid()) return 0.0;
    const TiltStage& ts = s.tables.tilt;
    const double max_deg = ts.max_tilt_rad / kRadPerDeg;
    ti.roll_rad = state.roll_rad;  // an axis not given keeps its tilt
    ti.pitch_rad = state.pitch_rad;
    const Range tilt_range = closed(-max_deg, max_deg).from("tables.tilt.max_tilt_deg");
    const bool roll_ok =
        m.number("roll_deg", ti.roll_rad, tilt_range, kRadPerDeg) || !m.has("roll_deg");
    const bool pitch_ok =
        m.number("pitch_deg", ti.pitch_rad, tilt_range, kRadPerDeg) || !m.has("pitch_deg");
    const bool ok = roll_ok && pitch_ok;
    if (!m.has("roll_deg") && !m.has("pitch_deg"))
      r_.error(m.mark(), what + " needs roll_deg, pitch_deg or both");
    m.number("rate_dps", ti.rate_radps,
             positive(ts.max_rate_radps / kRadPerDeg).from("tables.tilt.max_rate_dps"), kRadPerDeg);
    m.number("accel_dps2", ti.accel_radps2,
             positive(ts.max_accel_radps2 / kRadPerDeg).from("tables.tilt.max_accel_dps2"),
             kRadPerDeg);
    if (!m.has("rate_dps") && ti.rate_radps > ts.max_rate_radps) {
      r_.error(m.mark(),
               what + ": the default rate_dps exceeds tables.tilt.max_rate_dps; give rate_dps");
    }
    if (!m.has("accel_dps2") && ti.accel_radps2 > ts.max_accel_radps2) {
      r_.error(
          m.mark(),
          what + ": the default accel_dps2 exceeds tables.tilt.max_accel_dps2; give accel_dps2");
    }
    if (!ok) return 0.0;
    // Angle between the tilted and the level vertical, for roll then pitch.
    const double total =
        std::acos(std::clamp(std::cos(ti.roll_rad) * std::cos(ti.pitch_rad), -1.0, 1.0));
    if (total > ts.max_tilt_rad + 1e-9) {
      r_.error(m.mark(), step + " tilts the stage by " + fmt_num(total / kRadPerDeg) +
                             " deg in all (roll " + fmt_num(ti.roll_rad / kRadPerDeg) + ", pitch " +
                             fmt_num(ti.pitch_rad / kRadPerDeg) +
                             "), beyond tables.tilt.max_tilt_deg " + fmt_num(max_deg));
    }
    const double change =
        std::max(std::abs(ti.roll_rad - state.roll_rad), std::abs(ti.pitch_rad - state.pitch_rad));
    state.roll_rad = ti.roll_rad;
    state.pitch_rad = ti.pitch_rad;
    return change > 0.0
               ? MotionProfile(change, ti.rate_radps, ti.accel_radps2, ProfileShape::kSCurve)
                     .duration()
               : 0.0;
  }

  void read_steps(const Node* n, Scenario& s) {
    if (n == nullptr) return;
    if (n->children.empty()) {
      r_.error(n->mark, "steps: the list is empty; a scenario starts with a rest of at least 1 s");
      return;
    }
    if (n->children.size() > options_.limits.max_steps) {
      r_.error(n->mark, "steps: " + std::to_string(n->children.size()) +
                            " steps are more than the limit of " +
                            std::to_string(options_.limits.max_steps));
      return;
    }
    TableState state;
    std::size_t i = 0;
    for (const Node& item : n->children) {
      ++i;
      const std::string where = "step " + std::to_string(i);
      if (item.kind != Node::Kind::kMap) {
        r_.error(item.mark, where + " must be a map with one step type (" + join(kStepTypes) +
                                "), found " + kind_name(item));
        continue;
      }
      Step st;
      st.where = mark_of(item.mark);
      const Node* body = nullptr;
      std::string type;
      for (const Node& c : item.children) {
        if (c.key == "label") {
          if (c.kind != Node::Kind::kScalar) {
            r_.error(c.mark, where + ": label must be a string");
          } else {
            st.label = c.value;
          }
          continue;
        }
        if (std::find(kStepTypes.begin(), kStepTypes.end(), c.key) == kStepTypes.end()) {
          std::vector<std::string> known = kStepTypes;
          known.push_back("label");
          r_.error(c.key_mark, "unknown step type '" + c.key + "' in " + where +
                                   did_you_mean(c.key, known) + " (allowed: " + join(kStepTypes) +
                                   ", and an optional label)");
          continue;
        }
        if (body != nullptr) {
          r_.error(c.key_mark, where + " has two step types ('" + type + "' and '" + c.key +
                                   "'); give one per list item");
          continue;
        }
        body = &c;
        type = c.key;
      }
      if (body == nullptr) {
        bool reported = false;
        for (const Node& c : item.children) reported = reported || c.key != "label";
        if (!reported)
          r_.error(item.mark, where + " has no step type (allowed: " + join(kStepTypes) + ")");
        continue;
      }
      const std::string name = step_name(i, st);
      const std::string what = type + " step";
      if (body->kind != Node::Kind::kMap) {
        r_.error(body->mark,
                 where + ": " + type + " must be a map of keys, found " + kind_name(*body));
        continue;
      }
      const Tables& t = s.tables;
      double duration = 0.0;
      if (type == "rest") {
        RestStep rest;
        MapReader m(r_, body, what, {"duration_s"});
        m.number("duration_s", rest.duration_s, positive(86400), 1.0, true);
        duration = rest.duration_s;
        st.action = rest;
      } else if (type == "move") {
        MoveStep mv;
        if (need_table(s, *body, type, "linear", t.linear.present))
          duration = read_move(*body, what, s, mv, state, name);
        st.action = mv;
      } else if (type == "turn") {
        TurnStep tu;
        if (need_table(s, *body, type, "rotary", t.rotary.present))
          duration = read_turn(*body, what, s, tu, state, name);
        st.action = tu;
      } else if (type == "move_turn") {
        MoveTurnStep mt;
        const bool lin = need_table(s, *body, type, "linear", t.linear.present);
        const bool rot = need_table(s, *body, type, "rotary", t.rotary.present);
        MapReader m(r_, body, what, {"move", "turn"});
        const Node* mv = m.child("move", Node::Kind::kMap, true);
        const Node* tu = m.child("turn", Node::Kind::kMap, true);
        if (lin && rot && mv != nullptr && tu != nullptr) {
          duration = std::max(read_move(*mv, "move_turn.move", s, mt.move, state, name),
                              read_turn(*tu, "move_turn.turn", s, mt.turn, state, name));
        }
        st.action = mt;
      } else if (type == "sine") {
        SineStep si;
        if (need_table(s, *body, type, "shaker", t.shaker.present))
          duration = read_sine(*body, what, s, si);
        st.action = si;
      } else if (type == "playback") {
        PlaybackStep pb;
        if (need_table(s, *body, type, "shaker", t.shaker.present))
          duration = read_playback(*body, what, s, pb);
        st.action = pb;
      } else if (type == "tilt") {
        TiltStep ti;
        if (need_table(s, *body, type, "tilt", t.tilt.present))
          duration = read_tilt(*body, what, s, ti, state, name);
        st.action = ti;
      }
      if (i == 1) {
        const auto* rest = std::get_if<RestStep>(&st.action);
        if (rest == nullptr) {
          r_.error(body->key_mark,
                   "the first step must be a rest of at least 1 s (found " + type +
                       "): the estimators take their initial attitude and thresholds from the "
                       "opening rest window");
        } else if (rest->duration_s > 0.0 && rest->duration_s < 1.0) {
          r_.error(find_key(*body, "duration_s"),
                   "the first step must be a rest of at least 1 s (duration_s " +
                       fmt_num(rest->duration_s) +
                       "): the estimators take their initial attitude and "
                       "thresholds from the opening rest window");
        }
      }
      (void)duration;
      s.steps.push_back(std::move(st));
    }
  }

  static YAML::Mark find_key(const Node& map, std::string_view key) {
    for (const Node& c : map.children) {
      if (c.key == key) return c.mark;
    }
    return map.mark;
  }

  Reader r_;
  fs::path base_dir_;
  LoadOptions options_;
};

LoadResult fail(const std::string& file, ErrorKind kind, std::string message) {
  Diagnostic d;
  d.kind = kind;
  d.file = file;
  d.message = std::move(message);
  return std::vector<Diagnostic>{d};
}

}  // namespace

LoadResult load_scenario_text(std::string_view text, const std::string& file_name,
                              const LoadOptions& options) {
  try {
    if (text.size() > options.limits.max_bytes) {
      return fail(file_name, ErrorKind::kNotSupported,
                  "the document is " + std::to_string(text.size()) +
                      " bytes, more than the limit of " + std::to_string(options.limits.max_bytes) +
                      " bytes for a scenario");
    }
    Diagnostics diag(file_name, options.limits.max_diagnostics);
    const std::optional<Node> root = yaml::parse_tree(text, diag, options.limits.max_depth,
                                                      "the scenario schema needs at most 5");
    if (!root && !diag.empty()) return diag.take();
    if (!root || root->kind == Node::Kind::kNull) {
      if (diag.empty())
        diag.add(YAML::Mark::null_mark(),
                 "the file is empty; a scenario needs at least tables: and steps:");
      return diag.take();
    }
    if (!diag.empty()) return diag.take();  // anchors, aliases, duplicate keys
    fs::path base = fs::path(file_name).parent_path();
    Scenario s;
    s.file = file_name;
    s.name = fs::path(file_name).stem().string();
    ScenarioReader reader(diag, base, options);
    reader.read(*root, s);
    if (!diag.empty()) {
      return diag.take_sorted();  // in file order, as a compiler reports them
    }
    return s;
  } catch (const std::exception& e) {
    return fail(file_name, ErrorKind::kSystemFailure,
                std::string("internal error while loading: ") + e.what());
  }
}

LoadResult load_scenario_file(const fs::path& file, const LoadOptions& options) {
  const std::string name = file.string();
  try {
    std::error_code ec;
    if (!fs::is_regular_file(file, ec)) {
      return fail(name, ErrorKind::kSystemFailure,
                  fs::exists(file, ec) ? "not a regular file" : "no such file");
    }
    const auto size = fs::file_size(file, ec);
    if (!ec && size > options.limits.max_bytes) {
      return fail(name, ErrorKind::kNotSupported,
                  "the file is " + std::to_string(size) + " bytes, more than the limit of " +
                      std::to_string(options.limits.max_bytes) + " bytes for a scenario");
    }
    std::ifstream in(file, std::ios::binary);
    if (!in) return fail(name, ErrorKind::kSystemFailure, "cannot open the file for reading");
    std::string text(options.limits.max_bytes + 1, '\0');
    in.read(text.data(), static_cast<std::streamsize>(text.size()));
    text.resize(static_cast<std::size_t>(in.gcount()));
    return load_scenario_text(text, name, options);
  } catch (const std::exception& e) {
    return fail(name, ErrorKind::kSystemFailure, std::string("cannot read the file: ") + e.what());
  }
}

double nominal_duration_s(const Scenario& scenario) {
  double total = 0.0;
  TableState state;
  for (const Step& st : scenario.steps) {
    total += std::visit(
        [&](const auto& a) -> double {
          using A = std::decay_t<decltype(a)>;
          if constexpr (std::is_same_v<A, RestStep>) {
            return a.duration_s;
          } else if constexpr (std::is_same_v<A, MoveStep>) {
            return MotionProfile(a.distance_m, a.speed_mps, a.accel_mps2, a.profile).duration();
          } else if constexpr (std::is_same_v<A, TurnStep>) {
            return MotionProfile(a.angle_rad, a.rate_radps, a.accel_radps2, a.profile).duration();
          } else if constexpr (std::is_same_v<A, MoveTurnStep>) {
            return std::max(MotionProfile(a.move.distance_m, a.move.speed_mps, a.move.accel_mps2,
                                          a.move.profile)
                                .duration(),
                            MotionProfile(a.turn.angle_rad, a.turn.rate_radps, a.turn.accel_radps2,
                                          a.turn.profile)
                                .duration());
          } else if constexpr (std::is_same_v<A, SineStep>) {
            return a.frequency_hz > 0.0 ? a.cycles / a.frequency_hz : 0.0;
          } else if constexpr (std::is_same_v<A, PlaybackStep>) {
            return a.duration_s > 0.0 ? a.duration_s : record_length_s(a.file).value_or(0.0);
          } else {
            const double change = std::max(std::abs(a.roll_rad - state.roll_rad),
                                           std::abs(a.pitch_rad - state.pitch_rad));
            state.roll_rad = a.roll_rad;
            state.pitch_rad = a.pitch_rad;
            return change > 0.0
                       ? MotionProfile(change, a.rate_radps, a.accel_radps2, ProfileShape::kSCurve)
                             .duration()
                       : 0.0;
          }
        },
        st.action);
  }
  return total;
}

const std::vector<std::string>& algorithm_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n = hikz::pipeline_names();
    n.push_back("shm");
    return n;
  }();
  return names;
}

}  // namespace rig::scenario
