#include "rig/serial/rig_config.h"

#include <fmt/core.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <numbers>

namespace rig::serial {

namespace {
[[noreturn]] void fail(const std::string& file, const YAML::Node& n, const std::string& msg) {
  const auto m = n.Mark();
  throw RigError(fmt::format("{}:{}:{}: error: {}", file, m.line + 1, m.column + 1, msg));
}

double number(const std::string& file, const YAML::Node& n, const std::string& key) {
  try {
    return n.as<double>();
  } catch (const YAML::Exception&) {
    fail(file, n, "'" + key + "' must be a number");
  }
}

bool boolean(const std::string& file, const YAML::Node& n, const std::string& key) {
  try {
    return n.as<bool>();
  } catch (const YAML::Exception&) {
    fail(file, n, "'" + key + "' must be true or false");
  }
}

AxisMechanics parse_axis(const std::string& file, const YAML::Node& n, bool rotary) {
  if (!n.IsMap()) fail(file, n, "an axis is a map of its mechanics");
  AxisMechanics a;
  const double deg = std::numbers::pi / 180.0;
  bool have_scale = false;
  for (const auto& kv : n) {
    const std::string k = kv.first.as<std::string>();
    const YAML::Node& v = kv.second;
    if (k == "axis") {
      a.device_axis = static_cast<int>(number(file, v, k));
      if (a.device_axis != 0 && a.device_axis != 1)
        fail(file, v, "'axis' is 0 or 1 (the controller's two axes)");
    } else if (!rotary && k == "steps_per_m")
      a.steps_per_unit = number(file, v, k), have_scale = true;
    else if (!rotary && k == "min_m")
      a.min = number(file, v, k);
    else if (!rotary && k == "max_m")
      a.max = number(file, v, k);
    else if (!rotary && k == "max_speed_mps")
      a.max_rate = number(file, v, k);
    else if (!rotary && k == "max_accel_mps2")
      a.max_accel = number(file, v, k);
    else if (!rotary && k == "home_speed_mps")
      a.home_rate = number(file, v, k);
    else if (rotary && k == "steps_per_rev")
      a.steps_per_unit = number(file, v, k) / (2.0 * std::numbers::pi), have_scale = true;
    else if (rotary && k == "min_deg")
      a.min = number(file, v, k) * deg;
    else if (rotary && k == "max_deg")
      a.max = number(file, v, k) * deg;
    else if (rotary && k == "max_rate_dps")
      a.max_rate = number(file, v, k) * deg;
    else if (rotary && k == "max_accel_dps2")
      a.max_accel = number(file, v, k) * deg;
    else if (rotary && k == "home_rate_dps")
      a.home_rate = number(file, v, k) * deg;
    else if (k == "invert_dir")
      a.invert_dir = boolean(file, v, k);
    else if (k == "home_switch")
      a.has_home = boolean(file, v, k);
    else if (k == "limit_switches")
      a.has_limits = boolean(file, v, k);
    else
      fail(
          file, kv.first,
          fmt::format(
              "unknown key '{}' (a {} axis has: axis, {}, invert_dir, home_switch, limit_switches)",
              k, rotary ? "rotary" : "linear",
              rotary
                  ? "steps_per_rev, min_deg, max_deg, max_rate_dps, max_accel_dps2, home_rate_dps"
                  : "steps_per_m, min_m, max_m, max_speed_mps, max_accel_mps2, home_speed_mps"));
  }
  if (!have_scale) fail(file, n, rotary ? "missing 'steps_per_rev'" : "missing 'steps_per_m'");
  if (!(a.steps_per_unit > 0) || !(a.max_rate > 0) || !(a.max_accel > 0) || !(a.min < a.max))
    fail(file, n, "the step scale, rate and acceleration must be positive and min below max");
  if (!(a.home_rate >= 0.0) || a.home_rate > a.max_rate)
    fail(
        file, n,
        rotary
            ? "'home_rate_dps' must lie between 0 (a quarter of max_rate_dps) and max_rate_dps"
            : "'home_speed_mps' must lie between 0 (a quarter of max_speed_mps) and max_speed_mps");
  if (a.has_home && !(a.min <= 0.0 && a.max >= 0.0))
    fail(file, n, "an axis with a home switch starts its runs at 0: min must be <= 0 <= max");
  return a;
}

AxisMechanics linear_from(const scenario::LinearAxisLimits& l, int axis) {
  AxisMechanics a;
  a.device_axis = axis;
  a.steps_per_unit = 80000.0;  // 200 full steps x 16 microsteps per 40 mm of GT2 belt
  a.min = l.min_m, a.max = l.max_m, a.max_rate = l.max_speed_mps, a.max_accel = l.max_accel_mps2;
  return a;
}
}  // namespace

RigConfig load_rig_config(const std::string& path) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throw RigError(fmt::format("{}: error: cannot read the rig config", path));
  } catch (const YAML::ParserException& e) {
    throw RigError(
        fmt::format("{}:{}:{}: error: {}", path, e.mark.line + 1, e.mark.column + 1, e.msg));
  }
  if (!root.IsMap())
    throw RigError(
        fmt::format("{}:1:1: error: a rig config is a map (table_port, imu_port, axes)", path));
  RigConfig c;
  c.file = path;
  for (const auto& kv : root) {
    const std::string k = kv.first.as<std::string>();
    if (k == "table_port")
      c.table_port = kv.second.as<std::string>();
    else if (k == "imu_port")
      c.imu_port = kv.second.as<std::string>();
    else if (k == "axes") {
      if (!kv.second.IsMap())
        fail(path, kv.second, "'axes' maps linear_x, linear_y, rotary, shaker to their mechanics");
      for (const auto& ax : kv.second) {
        const std::string name = ax.first.as<std::string>();
        if (name == "linear_x")
          c.linear_x = parse_axis(path, ax.second, false);
        else if (name == "linear_y")
          c.linear_y = parse_axis(path, ax.second, false);
        else if (name == "shaker")
          c.shaker = parse_axis(path, ax.second, false);
        else if (name == "rotary")
          c.rotary = parse_axis(path, ax.second, true);
        else
          fail(path, ax.first, "unknown axis '" + name + "' (linear_x, linear_y, rotary, shaker)");
      }
    } else {
      fail(path, kv.first, "unknown key '" + k + "' (table_port, imu_port, axes)");
    }
  }
  return c;
}

void complete_from_scenario(RigConfig& c, const scenario::Scenario& s) {
  const RigConfig d = default_rig_config(s);
  if (!c.linear_x) c.linear_x = d.linear_x;
  if (!c.linear_y) c.linear_y = d.linear_y;
  if (!c.rotary) c.rotary = d.rotary;
  if (!c.shaker) c.shaker = d.shaker;
}

RigConfig default_rig_config(const scenario::Scenario& s) {
  RigConfig c;
  const auto& t = s.tables;
  if (t.shaker.present) {
    const auto& st = t.shaker.stepper;
    AxisMechanics a;
    a.device_axis = 0;
    a.steps_per_unit = st.steps_per_rev * st.microstepping / (st.mm_per_rev * 1e-3);
    a.min = -t.shaker.stroke_limit_m / 2.0;
    a.max = t.shaker.stroke_limit_m / 2.0;
    a.max_rate = st.max_step_rate_hz / a.steps_per_unit;
    a.max_accel = 100.0;  // 12 mm at 8.92 Hz needs 18.8 m/s^2 of the platform
    c.shaker = a;
  }
  if (t.linear.present || !t.shaker.present) c.linear_x = linear_from(t.linear.x, 0);
  if (t.rotary.present) {
    AxisMechanics a;
    a.device_axis = 1;
    a.steps_per_unit = 3200.0 / (2.0 * std::numbers::pi);
    a.min = t.rotary.min_angle_rad, a.max = t.rotary.max_angle_rad;
    a.max_rate = t.rotary.max_rate_radps, a.max_accel = t.rotary.max_accel_radps2;
    c.rotary = a;
  } else if (t.linear.present && t.linear.has_y) {
    c.linear_y = linear_from(t.linear.y, 1);
  }
  return c;
}

}  // namespace rig::serial
