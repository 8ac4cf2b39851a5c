#include "rig/sim/sim_faults.h"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "protocols/frame.h"
#include "protocols/messages.h"
#include "rig/sim/crystal_clock.h"

namespace rig::sim {

namespace {

using hikz::Vec3;
using scenario::FaultDevice;
using scenario::FaultDirection;
using scenario::FaultKind;
using scenario::FaultSpec;

constexpr double kInf = std::numeric_limits<double>::infinity();

/// The host's bound on a silent IMU stream: the serial rig's own setting.

template <typename Payload>
std::size_t wire_bytes(const Payload& p) {
  return protocols::encode_frame(protocols::frame_type_of(p), 0, protocols::encode_payload(p))
      .size();
}

bool on_imu_stream(const FaultSpec& f) {
  return f.applies_to(FaultDevice::kImu) && f.applies_to(FaultDirection::kToHost);
}

/// When the fault starts on the recording's time base (`at=step+T`: from the first motion).
double start_of(const FaultSpec& f, const RunRecording& run) {
  if (!f.after_first_step) return f.at_s;
  for (const StepRecord& s : run.steps)
    if (s.kind != "rest") return s.start_s + f.at_s;
  return kInf;  // nothing moves: the fault never starts
}

std::string fault_list(const std::vector<FaultSpec>& faults) {
  std::string s;
  for (const FaultSpec& f : faults) s += (s.empty() ? "" : "; ") + f.text();
  return s;
}

/// The tables stop and the run ends at t, as the serial host reports it.
[[noreturn]] void abort_at(double t, const std::string& why, const RunRecording& run,
                           const std::vector<FaultSpec>& faults) {
  RunProgress p;
  p.phase = "running";
  p.steps_total = run.steps.size();
  for (std::size_t i = 0; i < run.steps.size(); ++i) {
    const StepRecord& s = run.steps[i];
    if (s.end_s <= t) {
      ++p.steps_done;
    } else if (s.start_s <= t && p.failed_step.empty()) {
      p.failed_step =
          fmt::format("step {}{} ({})", i + 1, s.label.empty() ? "" : " '" + s.label + "'", s.kind);
    }
  }
  p.elapsed_s = t;
  const auto before = [t](const auto& v) {
    return static_cast<std::uint64_t>(
        std::count_if(v.begin(), v.end(), [t](const auto& s) { return s.t_s < t; }));
  };
  p.imu_samples = before(run.data.imu);
  p.mag_samples = before(run.data.mag);
  p.safe_stop_sent = true;
  auto info = run.rig_info;
  info["faults"] = fault_list(faults);
  throw RigAbort(fmt::format("{} at t = {:.3f} s; the tables were stopped", why, t), p, info);
}

/// Axis `axis` of the rig config's default mapping, from the start: 0 the shaker or linear x (m,
/// along the table's x), 1 the rotary plate (rad of yaw).
double axis_position(const hikz::MotionState& s, const hikz::MotionState& start, int axis,
                     double table_heading_rad) {
  if (axis == 0) {
    const Eigen::AngleAxisd heading(table_heading_rad, Vec3::UnitZ());
    return (heading.inverse() * (s.p_n - start.p_n)).x();
  }
  const hikz::Quat dq = start.q_nb.conjugate() * s.q_nb;
  return 2.0 * std::atan2(dq.z(), dq.w());  // about z of the start attitude (the plate's axis)
}

}  // namespace

std::string sim_fault_refusal(const FaultSpec& f) {
  const std::string name = f.text();
  switch (f.kind) {
    case FaultKind::kCorrupt:
    case FaultKind::kDrop:
    case FaultKind::kDuplicate:
      if (!on_imu_stream(f))
        return name +
               ": the sim rig has no command link; its byte faults act on the IMU's frames to the "
               "host "
               "(device=imu or both, dir=to-host or both). Use --rig firmware-sim for the table's "
               "link";
      return {};
    case FaultKind::kSilence:
      if (f.device != FaultDevice::kImu || !f.applies_to(FaultDirection::kToHost))
        return name +
               ": on the sim rig only the IMU's stream can go silent (device=imu, dir=to-host); "
               "a silent table link needs --rig firmware-sim (its dead-man)";
      return {};
    case FaultKind::kUnplug:
    case FaultKind::kReset:
    case FaultKind::kImuStop:
    case FaultKind::kLimit:  // axis 0 or 1, as the parser allows
      return {};
    case FaultKind::kStall:
      return name +
             ": a stalled stepper needs the step-level physics of --rig firmware-sim "
             "(the sim's shaker loses steps on its own when its pull-out torque is exceeded)";
    case FaultKind::kClock:
      if (f.device != FaultDevice::kImu)
        return name +
               ": on the sim rig only the IMU's crystal can be set (device=imu); the table's needs "
               "--rig firmware-sim";
      return {};
    case FaultKind::kDisk:
      return name +
             ": the sim rig writes no raw capture as it runs; a slow disk acts on the serial "
             "host's capture "
             "(--rig firmware-sim)";
  }
  return name + ": unknown fault";
}

SimFaultCounts apply_sim_faults(const std::vector<FaultSpec>& faults,
                                const kinematics::Trajectory& trajectory, RunRecording& run) {
  SimFaultCounts counts;
  Recording& data = run.data;
  counts.imu_frames_sent = data.imu.size();
  counts.mag_frames_sent = data.mag.size();
  if (faults.empty()) return counts;
  for (const FaultSpec& f : faults)
    if (const std::string why = sim_fault_refusal(f); !why.empty()) throw RigError(why);

  // 1. Faults that end the run: the earliest wins, as it would on the bench.
  double abort_t = kInf;
  std::string abort_why;
  const auto propose = [&](double t, std::string why) {
    if (t < abort_t) {
      abort_t = t;
      abort_why = std::move(why);
    }
  };
  const double stall_s = kImuStallTimeoutS;
  for (const FaultSpec& f : faults) {
    const double t0 = start_of(f, run);
    switch (f.kind) {
      case FaultKind::kUnplug:
        propose(t0,
                fmt::format("the {} port closed (unplugged); a run is not resumed on a lost port",
                            f.device == FaultDevice::kTable ? "table's"
                            : f.device == FaultDevice::kImu ? "IMU's"
                                                            : "table's and IMU's"));
        break;
      case FaultKind::kReset:
        propose(t0,
                fmt::format("the {} restarted (its HELLO counter began again); the run is not "
                            "resumed blind and the "
                            "table must be homed again",
                            f.device == FaultDevice::kImu ? "IMU streamer" : "table controller"));
        break;
      case FaultKind::kImuStop:
        propose(t0 + stall_s,
                fmt::format("no IMU sample for {:.0f} ms while streaming (the chip stopped: {})",
                            stall_s * 1e3, f.imu_nack ? "I2C NACK" : "no data-ready"));
        break;
      case FaultKind::kSilence:
        if (f.duration_s > stall_s)
          propose(t0 + stall_s,
                  fmt::format("no IMU sample for {:.0f} ms while streaming (the line went silent)",
                              stall_s * 1e3));
        break;
      case FaultKind::kLimit: {
        if (data.truth.empty()) break;
        const hikz::MotionState& start = data.truth.front();
        const double heading = trajectory.table_heading_rad();
        for (const hikz::MotionState& s : data.truth) {
          const double x = axis_position(s, start, f.axis, heading);
          if (s.t_s >= t0 && (f.max_side ? x >= f.position : x <= f.position)) {
            propose(s.t_s,
                    fmt::format("the {} limit switch of axis {} closed (position {:.4g} {})",
                                f.max_side ? "max" : "min", f.axis, x, f.axis == 0 ? "m" : "rad"));
            break;
          }
        }
        break;
      }
      default:
        break;
    }
  }
  if (std::isfinite(abort_t)) abort_at(abort_t, abort_why, run, faults);

  // 2. The IMU's crystal: stamped by the device, mapped to host time by a straight-line fit.
  for (const FaultSpec& f : faults) {
    if (f.kind != FaultKind::kClock || data.imu.size() < 2) continue;
    CrystalClock clock(f.ppm, f.jitter_ppm, f.seed);
    std::vector<double> device_t(data.imu.size());
    for (std::size_t i = 0; i < data.imu.size(); ++i)
      device_t[i] = clock.device_time_at(data.imu[i].t_s);
    // least squares d = a + b t over the run (the host's final clock fit)
    double st = 0, sd = 0, stt = 0, std_ = 0;
    for (std::size_t i = 0; i < data.imu.size(); ++i) {
      const double t = data.imu[i].t_s, d = device_t[i];
      st += t, sd += d, stt += t * t, std_ += t * d;
    }
    const double n = static_cast<double>(data.imu.size());
    const double b = (n * std_ - st * sd) / (n * stt - st * st), a = (sd - b * st) / n;
    for (std::size_t i = 0; i < data.imu.size(); ++i) {
      const double stamped = (device_t[i] - a) / b;
      counts.max_clock_residual_s =
          std::max(counts.max_clock_residual_s, std::abs(stamped - data.imu[i].t_s));
      data.imu[i].t_s = stamped;
      data.truth[i] = trajectory.at(stamped);  // the truth the host takes for that stamp
      data.truth[i].t_s = stamped;
    }
    for (auto& m : data.mag) m.t_s = (clock.device_time_at(m.t_s) - a) / b;
  }

  // 3. Frames lost to damaged bytes and silent windows; the survivors keep their times (gaps).
  std::vector<bool> lose_imu(data.imu.size(), false), lose_mag(data.mag.size(), false);
  const std::size_t imu_bytes = wire_bytes(protocols::ImuSamplePayload{});
  const std::size_t mag_bytes = wire_bytes(protocols::MagSamplePayload{});
  for (const FaultSpec& f : faults) {
    const double t0 = start_of(f, run), t1 = t0 + f.duration_s;
    const auto in_window = [&](double t) { return t >= t0 && t < t1; };
    if (f.kind == FaultKind::kSilence) {
      for (std::size_t i = 0; i < data.imu.size(); ++i)
        lose_imu[i] = lose_imu[i] || in_window(data.imu[i].t_s);
      for (std::size_t i = 0; i < data.mag.size(); ++i)
        lose_mag[i] = lose_mag[i] || in_window(data.mag[i].t_s);
    } else if (f.kind == FaultKind::kCorrupt || f.kind == FaultKind::kDrop ||
               f.kind == FaultKind::kDuplicate) {
      std::mt19937_64 rng(f.seed);
      std::uniform_real_distribution<double> u(0.0, 1.0);
      const double p_imu = 1.0 - std::pow(1.0 - f.rate, static_cast<double>(imu_bytes));
      const double p_mag = 1.0 - std::pow(1.0 - f.rate, static_cast<double>(mag_bytes));
      // Frames in time order, IMU and magnetometer interleaved as they travel on the one line.
      std::size_t i = 0, m = 0;
      while (i < data.imu.size() || m < data.mag.size()) {
        const bool imu_next =
            m >= data.mag.size() || (i < data.imu.size() && data.imu[i].t_s <= data.mag[m].t_s);
        if (imu_next) {
          const bool hit = u(rng) < p_imu;
          lose_imu[i] = lose_imu[i] || (hit && in_window(data.imu[i].t_s));
          ++i;
        } else {
          const bool hit = u(rng) < p_mag;
          lose_mag[m] = lose_mag[m] || (hit && in_window(data.mag[m].t_s));
          ++m;
        }
      }
    }
  }
  const auto erase_marked = [](auto& v, const std::vector<bool>& lose) {
    std::size_t k = 0;
    for (std::size_t i = 0; i < v.size(); ++i)
      if (!lose[i]) v[k++] = v[i];
    v.resize(k);
  };
  counts.imu_frames_lost =
      static_cast<std::uint64_t>(std::count(lose_imu.begin(), lose_imu.end(), true));
  counts.mag_frames_lost =
      static_cast<std::uint64_t>(std::count(lose_mag.begin(), lose_mag.end(), true));
  erase_marked(data.imu, lose_imu);
  erase_marked(data.truth, lose_imu);
  erase_marked(data.mag, lose_mag);
  if (data.imu.empty()) abort_at(0.0, "every IMU frame was lost", run, faults);
  run.rig_info["faults"] = fault_list(faults);
  run.rig_info["imu_frames_lost"] =
      fmt::format("{} of {}", counts.imu_frames_lost, counts.imu_frames_sent);
  run.rig_info["mag_frames_lost"] =
      fmt::format("{} of {}", counts.mag_frames_lost, counts.mag_frames_sent);
  if (counts.max_clock_residual_s > 0.0)
    run.rig_info["imu_clock_residual_max_s"] = fmt::format("{:.3g}", counts.max_clock_residual_s);
  return counts;
}

}  // namespace rig::sim
