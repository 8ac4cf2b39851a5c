#include "rig/serial/imu_source.h"

#include <fmt/core.h>

#include "protocols/command_line.h"

namespace rig::serial {

namespace mpu = protocols::mpu9250;

ImuSource::ImuSource(DeviceLink& link, ImuStreamSettings s)
    : link_(link), s_(s), heartbeat_(link.io()), watchdog_(link.io()) {
  link_.on_frame = [this, alive = alive_](const protocols::Frame& f, double t) {
    if (*alive) on_frame(f, t);
  };
}

ImuSource::~ImuSource() {
  *alive_ = false;
  link_.on_frame = nullptr;
  heartbeat_.cancel();
  watchdog_.cancel();
}

void ImuSource::watchdog_tick() {
  if (!streaming_) return;
  const double silent = link_.now_s() - last_sample_s_;
  if (silent > s_.stall_timeout_s) {
    link_.fail(fmt::format(
        "{}: no IMU sample for {:.0f} ms while streaming (the chip or the streamer stopped)",
        link_.where(), silent * 1e3));
    return;
  }
  watchdog_.expires_after(std::chrono::milliseconds(20));
  watchdog_.async_wait([this, alive = alive_](const boost::system::error_code& ec) {
    if (!*alive || ec) return;
    watchdog_tick();
  });
}

void ImuSource::heartbeat_tick() {
  if (!streaming_) return;
  link_.realtime(RIG_RT_HEARTBEAT);
  heartbeat_.expires_after(std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double>(s_.heartbeat_interval_s)));
  heartbeat_.async_wait([this, alive = alive_](const boost::system::error_code& ec) {
    if (!*alive || ec) return;
    heartbeat_tick();
  });
}

void ImuSource::on_frame(const protocols::Frame& f, double t) {
  if (f.type == RIG_FRAME_EVENT) {
    if (const auto e = protocols::decode_event(f); e && e->event == RIG_EVENT_ALARM)
      link_.fail(fmt::format("{}: the IMU streamer reports alarm {}", link_.where(),
                             protocols::code_name(e->code)));
    return;
  }
  if (const auto s = protocols::decode_imu_sample(f)) {
    last_sample_s_ = t;
    if (last_index_) index_gaps_ += static_cast<std::uint16_t>(s->sample_index - *last_index_ - 1);
    last_index_ = s->sample_index;
    imu_.push_back({link_.clock().unwrap_stream(s->t_us), s->regs});
  } else if (const auto m = protocols::decode_mag_sample(f)) {
    mag_.push_back({link_.clock().unwrap_stream(m->t_us), m->regs});
  } else if (const auto c = protocols::decode_imu_config(f)) {
    config_ = *c;
    ++config_frames_;
  }
}

void ImuSource::configure() {
  auto expect_config = [&](const char* verb, std::vector<std::int32_t> args) {
    const int before = config_frames_;
    const auto ack = link_.command(verb, args);
    if (ack.code != RIG_CODE_OK)
      throw LinkError(fmt::format("{}: {} refused with {}", link_.where(), verb,
                                  protocols::code_name(ack.code)));
    if (!link_.run_until([&] { return config_frames_ > before; }, link_.now_s() + 0.5))
      throw LinkError(fmt::format("{}: no IMU_CONFIG frame after {}", link_.where(), verb));
  };
  expect_config("IMUCFG", {static_cast<int>(s_.accel_fs), static_cast<int>(s_.gyro_fs), s_.dlpf_cfg,
                           s_.smplrt_div});
  expect_config("MAGCFG", {s_.mag_mode, s_.mag_bits});
  const auto& c = *config_;
  if (c.accel_fs != static_cast<int>(s_.accel_fs) || c.gyro_fs != static_cast<int>(s_.gyro_fs))
    throw LinkError(fmt::format(
        "{}: the chip reports ranges accel_fs {} gyro_fs {}, asked for {} and {}", link_.where(),
        c.accel_fs, c.gyro_fs, static_cast<int>(s_.accel_fs), static_cast<int>(s_.gyro_fs)));
  if (c.who_am_i != 0x71 && c.who_am_i != 0x73)
    throw LinkError(
        fmt::format("{}: WHO_AM_I 0x{:02X} is not an MPU-9250 (0x71)", link_.where(), c.who_am_i));
  if (c.ak_wia != 0x48)
    throw LinkError(fmt::format("{}: AK8963 WIA 0x{:02X}, expected 0x48", link_.where(), c.ak_wia));
}

void ImuSource::start() {
  const std::vector<std::int32_t> on{1};
  const auto ack = link_.command("STREAM", on);
  if (ack.code != RIG_CODE_OK)
    throw LinkError(
        fmt::format("{}: STREAM 1 refused with {}", link_.where(), protocols::code_name(ack.code)));
  // The streamer's dead-man stops the stream when the host is silent (section 7): CLOCK queries
  // alone come once a second, the timeout's own length, so the host beats every 200 ms.
  streaming_ = true;
  last_sample_s_ = link_.now_s();
  heartbeat_tick();
  watchdog_tick();
}

void ImuSource::stop(bool quiet) {
  streaming_ = false;
  heartbeat_.cancel();
  watchdog_.cancel();
  try {
    const std::vector<std::int32_t> off{0};
    link_.command("STREAM", off);
  } catch (const std::exception&) {
    if (!quiet) throw;
  }
}

Recording ImuSource::recording(const protocols::DeviceTimeBase& time, double t0_s) const {
  devices::Mpu9250Config dc;
  dc.accel_full_scale = s_.accel_fs;
  dc.gyro_full_scale = s_.gyro_fs;
  if (config_) dc.asa = config_->asa;
  dc.mount = s_.mount;
  const devices::Mpu9250Decoder dec(dc);
  Recording r;
  double last = -1e300;
  for (const auto& s : imu_) {
    const double t = time.of_imu_ticks(s.ticks) - t0_s;
    if (t < 0.0 || t <= last) continue;  // before the run, or not increasing
    r.imu.push_back(dec.decode_imu(s.regs, t));
    last = t;
  }
  for (const auto& m : mag_) {
    const double t = time.of_imu_ticks(m.ticks) - t0_s;
    if (t < 0.0) continue;
    const auto d = dec.decode_mag(m.regs, t);
    if (d.status == mpu::MagStatus::kOk) r.mag.push_back(d.sample);
  }
  return r;
}

}  // namespace rig::serial
