#include "rig/emulator/fault_injector.h"

#include <fmt/core.h>

#include <cmath>
#include <nlohmann/json.hpp>

namespace rig::emulator {

using scenario::FaultDevice;
using scenario::FaultDirection;
using scenario::FaultKind;
using scenario::FaultSpec;

namespace {
constexpr FaultDevice kDevices[2] = {FaultDevice::kTable, FaultDevice::kImu};
constexpr FaultDirection kDirections[2] = {FaultDirection::kToHost, FaultDirection::kToDevice};
const char* kDeviceNames[2] = {"table", "imu"};
const char* kDirectionNames[2] = {"to-host", "to-device"};
}  // namespace

FaultInjector::FaultInjector(FirmwareSim& sim, PtyBridge& table_port, PtyBridge& imu_port,
                             std::vector<FaultSpec> faults, const std::filesystem::path& log_file,
                             std::function<void(const std::string&)> announce)
    : sim_(sim), table_port_(table_port), imu_port_(imu_port), announce_(std::move(announce)) {
  std::uint64_t k = 0;
  for (auto& f : faults) {
    Active a;
    a.rng.seed(f.seed * 1000003u + k++);
    a.spec = std::move(f);
    faults_.push_back(std::move(a));
  }
  if (!log_file.empty()) {
    log_.open(log_file, std::ios::app);
    if (!log_) throw EmulatorError("cannot write the fault log " + log_file.string());
  }
  for (int d = 0; d < 2; ++d) {
    port(d).set_filters([this, d](std::vector<std::uint8_t>& b) { filter(d, 0, b); },
                        [this, d](std::vector<std::uint8_t>& b) { filter(d, 1, b); });
  }
  bool stall = false;
  for (const auto& a : faults_) stall |= a.spec.kind == FaultKind::kStall;
  if (stall) {
    sim_.set_step_filter([this](int axis, double t) {
      for (const auto& a : faults_)
        if (a.spec.kind == FaultKind::kStall && a.spec.axis == axis && active(a, t)) {
          ++missed_steps_;
          return false;
        }
      return true;
    });
  }
  for (const auto& a : faults_) log(&a, "armed");
}

FaultInjector::~FaultInjector() { finish(); }

double FaultInjector::start_of(const Active& a) const {
  if (!a.spec.after_first_step) return a.spec.at_s;
  const auto first = sim_.first_step_s();
  return first ? *first + a.spec.at_s : std::numeric_limits<double>::infinity();
}

bool FaultInjector::active(const Active& a, double t) const {
  const double s = start_of(a);
  return t >= s && t < s + a.spec.duration_s;
}

void FaultInjector::log(const Active* a, const std::string& event, const std::string& extra) {
  if (!log_.is_open()) return;
  const double t = sim_.time_s();
  const double table_us =
      sim_.table() ? static_cast<double>(sim_.table()->cycle()) / 16.0 : t * 1e6;
  nlohmann::json j = {{"t_s", t}, {"table_us", table_us}, {"wall_s", wall_s()}, {"event", event}};
  if (a) j["fault"] = a->spec.text();
  if (!extra.empty()) j.update(nlohmann::json::parse(extra));
  log_ << j.dump() << '\n';
  log_.flush();  // line by line: a test reads it while the emulator runs
}

void FaultInjector::filter(int device, int direction, std::vector<std::uint8_t>& bytes) {
  const double t = sim_.time_s();
  if (direction == 0) clean_[device].push(bytes);
  if (direction == 1 && !bytes.empty()) {
    last_from_host_s_[device] = t;
    last_from_host_wall_s_[device] = wall_s();
    last_from_host_table_us_[device] =
        sim_.table() ? static_cast<double>(sim_.table()->cycle()) / 16.0 : t * 1e6;
  }
  Counters& c = counters_[device][direction];
  c.bytes += bytes.size();
  std::vector<Active*> on;
  for (auto& a : faults_) {
    const auto k = a.spec.kind;
    if ((k == FaultKind::kCorrupt || k == FaultKind::kDrop || k == FaultKind::kDuplicate ||
         k == FaultKind::kSilence) &&
        a.spec.applies_to(kDevices[device]) && a.spec.applies_to(kDirections[direction]) &&
        active(a, t))
      on.push_back(&a);
  }
  if (on.empty()) return;
  std::vector<std::uint8_t> out;
  out.reserve(bytes.size() + 8);
  for (std::uint8_t b : bytes) {
    bool keep = true, twice = false, silent = false;
    for (Active* a : on) {
      switch (a->spec.kind) {
        case FaultKind::kSilence:
          silent = true;
          break;
        case FaultKind::kCorrupt:
          if (std::uniform_real_distribution<double>(0, 1)(a->rng) < a->spec.rate) {
            b = static_cast<std::uint8_t>(b ^ (1u << (a->rng() % 8)));
            ++c.corrupted;
          }
          break;
        case FaultKind::kDrop:
          if (std::uniform_real_distribution<double>(0, 1)(a->rng) < a->spec.rate)
            keep = false, ++c.dropped;
          break;
        case FaultKind::kDuplicate:
          if (std::uniform_real_distribution<double>(0, 1)(a->rng) < a->spec.rate)
            twice = true, ++c.duplicated;
          break;
        default:
          break;
      }
    }
    if (silent) {
      ++c.silenced;
      continue;
    }
    if (!keep) continue;
    out.push_back(b);
    if (twice) out.push_back(b);
  }
  bytes.swap(out);
}

void FaultInjector::on_quantum() {
  const double t = sim_.time_s();
  for (auto& a : faults_) {
    const FaultSpec& f = a.spec;
    if (f.kind == FaultKind::kLimit) {
      const auto role = sim_.physics().role(f.axis);
      if (role == AxisRole::kNone) continue;
      const double x = sim_.physics().position(f.axis);
      const bool closed = f.max_side ? x >= f.position : x <= f.position;
      if (closed != a.limit_closed) {
        a.limit_closed = closed;
        sim_.set_limit_switch(f.axis, f.max_side, closed);
        log(&a, closed ? "closed" : "opened", fmt::format(R"({{"position":{}}})", x));
      }
      continue;
    }
    if (f.kind == FaultKind::kClock) continue;  // applied at start-up
    const double s = start_of(a);
    if (!a.begun && t >= s) {
      a.begun = true;
      log(&a, "begin");
      const int dev = f.device == FaultDevice::kImu ? 1 : 0;
      switch (f.kind) {
        case FaultKind::kUnplug:
          port(dev).unplug();
          break;
        case FaultKind::kReset: {
          AvrDevice* d = dev == 0 ? sim_.table() : sim_.imu();
          if (d) sim_.reset_device(*d);
          a.ended = true;  // instantaneous
          break;
        }
        case FaultKind::kImuStop:
          sim_.set_imu_chip_state(f.imu_nack ? ImuChipState::kNack : ImuChipState::kNoDataReady);
          break;
        default:
          break;
      }
    }
    if (a.begun && !a.ended && t >= s + f.duration_s) {
      a.ended = true;
      const int dev = f.device == FaultDevice::kImu ? 1 : 0;
      std::string extra;
      if (f.kind == FaultKind::kUnplug) {
        port(dev).replug();
        const nlohmann::json j = {{"replugged", kDeviceNames[dev]}, {"port", port(dev).port()}};
        extra = j.dump();
        if (announce_) announce_(extra);
      } else if (f.kind == FaultKind::kImuStop) {
        sim_.set_imu_chip_state(ImuChipState::kWorking);
      }
      log(&a, "end", extra);
    }
  }
}

void FaultInjector::finish() {
  if (finished_) return;
  finished_ = true;
  for (int d = 0; d < 2; ++d) {
    for (int dir = 0; dir < 2; ++dir) {
      const Counters& c = counters_[d][dir];
      log(nullptr, "bytes",
          fmt::format(R"({{"device":"{}","direction":"{}","bytes":{},"corrupted":{},"dropped":{},)"
                      R"("duplicated":{},"silenced":{}}})",
                      kDeviceNames[d], kDirectionNames[dir], c.bytes, c.corrupted, c.dropped,
                      c.duplicated, c.silenced));
    }
    log(nullptr, "frames",
        fmt::format(R"({{"device":"{}","frames":{}}})", kDeviceNames[d], frames_sent(d)));
    // When the host's last byte reached the bridge (before any fault): a host that vanished
    // stopped there, and the dead-man's delay counts from it.
    log(nullptr, "host_bytes",
        fmt::format(R"({{"device":"{}","last_s":{},"last_table_us":{},"last_wall_s":{}}})",
                    kDeviceNames[d], last_from_host_s_[d], last_from_host_table_us_[d],
                    last_from_host_wall_s_[d]));
  }
  log(nullptr, "steps", fmt::format(R"({{"missed":{}}})", missed_steps_));
}

}  // namespace rig::emulator
