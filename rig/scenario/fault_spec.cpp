#include "rig/scenario/fault_spec.h"

#include <fmt/core.h>

#include <charconv>
#include <cmath>
#include <map>

namespace rig::scenario {

namespace {
struct KindName {
  FaultKind kind;
  const char* name;
};
constexpr KindName kKinds[] = {{FaultKind::kCorrupt, "corrupt"},
                               {FaultKind::kDrop, "drop"},
                               {FaultKind::kDuplicate, "duplicate"},
                               {FaultKind::kSilence, "silence"},
                               {FaultKind::kUnplug, "unplug"},
                               {FaultKind::kReset, "reset"},
                               {FaultKind::kStall, "stall"},
                               {FaultKind::kLimit, "limit"},
                               {FaultKind::kImuStop, "imu-stop"},
                               {FaultKind::kClock, "clock"},
                               {FaultKind::kDisk, "disk"}};
constexpr const char* kKindList =
    "corrupt, drop, duplicate, silence, unplug, reset, stall, limit, imu-stop, clock, disk";

std::optional<double> number(std::string_view s) {
  double v = 0.0;
  const auto* end = s.data() + s.size();
  const auto r = std::from_chars(s.data(), end, v);
  if (r.ec != std::errc() || r.ptr != end || !std::isfinite(v)) return std::nullopt;
  return v;
}

std::string device_name(FaultDevice d) {
  return d == FaultDevice::kTable ? "table" : d == FaultDevice::kImu ? "imu" : "both";
}
std::string direction_name(FaultDirection d) {
  return d == FaultDirection::kToHost     ? "to-host"
         : d == FaultDirection::kToDevice ? "to-device"
                                          : "both";
}
}  // namespace

const char* fault_kind_name(FaultKind k) {
  for (const auto& n : kKinds)
    if (n.kind == k) return n.name;
  return "?";
}

std::string FaultSpec::text() const {
  std::string s = fault_kind_name(kind);
  auto add = [&](const std::string& k, const std::string& v) { s += "," + k + "=" + v; };
  auto num = [](double v) { return fmt::format("{}", v); };
  switch (kind) {
    case FaultKind::kCorrupt:
    case FaultKind::kDrop:
    case FaultKind::kDuplicate:
      add("device", device_name(device));
      add("dir", direction_name(direction));
      add("rate", num(rate));
      add("seed", std::to_string(seed));
      break;
    case FaultKind::kSilence:
      add("device", device_name(device));
      add("dir", direction_name(direction));
      break;
    case FaultKind::kUnplug:
    case FaultKind::kReset:
    case FaultKind::kClock:
      add("device", device_name(device));
      break;
    case FaultKind::kStall:
    case FaultKind::kLimit:
      add("axis", std::to_string(axis));
      break;
    case FaultKind::kImuStop:
      add("mode", imu_nack ? "nack" : "no-drdy");
      break;
    case FaultKind::kDisk:
      add("delay_ms", num(delay_ms));
      break;
  }
  if (kind == FaultKind::kLimit) {
    add("side", max_side ? "max" : "min");
    add("position", num(position));
  } else if (kind == FaultKind::kClock) {
    add("ppm", num(ppm));
    add("jitter_ppm", num(jitter_ppm));
    add("seed", std::to_string(seed));  // of the random walk: the emulator must draw the same one
  } else {
    add("at", (after_first_step ? "step+" : "") + num(at_s));
    if (std::isfinite(duration_s)) add("for", num(duration_s));
  }
  if (repetition) add("repetition", std::to_string(*repetition));
  return s;
}

std::variant<FaultSpec, std::string> parse_fault(std::string_view text) {
  FaultSpec f;
  std::vector<std::string_view> parts;
  for (std::size_t start = 0;;) {
    const std::size_t comma = text.find(',', start);
    parts.push_back(text.substr(
        start, comma == std::string_view::npos ? std::string_view::npos : comma - start));
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  const std::string_view kind = parts.front();
  bool found = false;
  for (const auto& n : kKinds)
    if (kind == n.name) f.kind = n.kind, found = true;
  if (!found)
    return fmt::format("fault '{}': unknown kind '{}' (allowed: {})", text, kind, kKindList);
  std::map<std::string, std::string, std::less<>> kv;
  for (std::size_t i = 1; i < parts.size(); ++i) {
    const std::size_t eq = parts[i].find('=');
    if (eq == std::string_view::npos || eq == 0)
      return fmt::format("fault '{}': '{}' is not key=value", text, parts[i]);
    kv[std::string(parts[i].substr(0, eq))] = std::string(parts[i].substr(eq + 1));
  }
  auto need_number = [&](const std::string& key, double lo, double hi,
                         double& out) -> std::optional<std::string> {
    const auto it = kv.find(key);
    if (it == kv.end()) return std::nullopt;
    const auto v = number(it->second);
    if (!v || *v < lo || *v > hi)
      return fmt::format("fault '{}': {}={} is not a number in [{}, {}]", text, key, it->second, lo,
                         hi);
    out = *v;
    kv.erase(it);
    return std::nullopt;
  };
  std::optional<std::string> err;
  if (auto it = kv.find("device"); it != kv.end()) {
    if (it->second == "table")
      f.device = FaultDevice::kTable;
    else if (it->second == "imu")
      f.device = FaultDevice::kImu;
    else if (it->second == "both")
      f.device = FaultDevice::kBoth;
    else
      return fmt::format("fault '{}': device={} (allowed: table, imu, both)", text, it->second);
    kv.erase(it);
  }
  if (auto it = kv.find("dir"); it != kv.end()) {
    if (it->second == "to-host")
      f.direction = FaultDirection::kToHost;
    else if (it->second == "to-device")
      f.direction = FaultDirection::kToDevice;
    else if (it->second == "both")
      f.direction = FaultDirection::kBoth;
    else
      return fmt::format("fault '{}': dir={} (allowed: to-host, to-device, both)", text,
                         it->second);
    kv.erase(it);
  }
  if (auto it = kv.find("at"); it != kv.end()) {
    std::string_view v = it->second;
    if (v.substr(0, 5) == "step+") f.after_first_step = true, v.remove_prefix(5);
    const auto t = number(v);
    if (!t || *t < 0 || *t > 1e6)
      return fmt::format("fault '{}': at={} (seconds, or step+seconds after the first STEP pulse)",
                         text, it->second);
    f.at_s = *t;
    kv.erase(it);
  }
  if (auto it = kv.find("side"); it != kv.end()) {
    if (it->second == "max")
      f.max_side = true;
    else if (it->second == "min")
      f.max_side = false;
    else
      return fmt::format("fault '{}': side={} (allowed: min, max)", text, it->second);
    kv.erase(it);
  }
  if (auto it = kv.find("mode"); it != kv.end()) {
    if (it->second == "nack")
      f.imu_nack = true;
    else if (it->second == "no-drdy")
      f.imu_nack = false;
    else
      return fmt::format("fault '{}': mode={} (allowed: nack, no-drdy)", text, it->second);
    kv.erase(it);
  }
  double axis = 0.0, seed = 1.0, rep = -1.0, position = std::nan("");
  if ((err = need_number("rate", 0.0, 1.0, f.rate))) return *err;
  if ((err = need_number("for", 0.0, 1e6, f.duration_s))) return *err;
  if ((err = need_number("axis", 0, 1, axis))) return *err;
  if ((err = need_number("position", -1e3, 1e3, position))) return *err;
  if ((err = need_number("ppm", -1e5, 1e5, f.ppm))) return *err;
  if ((err = need_number("jitter_ppm", 0, 1e5, f.jitter_ppm))) return *err;
  if ((err = need_number("delay_ms", 0, 3.6e6, f.delay_ms))) return *err;
  if ((err = need_number("seed", 0, 4294967295.0, seed))) return *err;
  if ((err = need_number("repetition", 0, 1e6, rep))) return *err;
  if (!kv.empty()) {
    return fmt::format(
        "fault '{}': unknown key '{}' (keys: device, dir, rate, at, for, axis, side, position, "
        "mode, ppm, "
        "jitter_ppm, delay_ms, seed, repetition)",
        text, kv.begin()->first);
  }
  f.axis = static_cast<int>(axis);
  f.seed = static_cast<std::uint64_t>(seed);
  if (rep >= 0) f.repetition = static_cast<int>(rep);
  const bool byte_fault = f.kind == FaultKind::kCorrupt || f.kind == FaultKind::kDrop ||
                          f.kind == FaultKind::kDuplicate;
  if (byte_fault && !(f.rate > 0.0))
    return fmt::format("fault '{}': {} needs rate=R (per byte, 0 < R <= 1)", text, kind);
  if ((f.kind == FaultKind::kReset || f.kind == FaultKind::kUnplug ||
       f.kind == FaultKind::kClock) &&
      f.device == FaultDevice::kBoth)
    return fmt::format("fault '{}': {} needs device=table or device=imu", text, kind);
  if (f.kind == FaultKind::kLimit) {
    if (std::isnan(position))
      return fmt::format("fault '{}': limit needs position=P (m or rad from the start)", text);
    f.position = position;
  }
  if (f.kind == FaultKind::kDisk) {
    if (!(f.delay_ms > 0.0))
      return fmt::format(
          "fault '{}': disk needs delay_ms=D (how long each write of the raw capture takes)", text);
    if (f.after_first_step)
      return fmt::format(
          "fault '{}': a disk fault's at= counts from the opening of the raw capture (the host "
          "does not see step pulses)",
          text);
  }
  if (f.kind == FaultKind::kUnplug && !std::isfinite(f.duration_s))
    f.duration_s = 1e6;  // never plugged back
  return f;
}

}  // namespace rig::scenario
