#include "protocols/messages.h"

namespace protocols {

namespace {
struct Writer {
  std::vector<std::uint8_t> out;
  void u8(std::uint8_t v) { out.push_back(v); }
  void u16(std::uint16_t v) {
    u8(static_cast<std::uint8_t>(v)), u8(static_cast<std::uint8_t>(v >> 8));
  }
  void u32(std::uint32_t v) {
    u16(static_cast<std::uint16_t>(v)), u16(static_cast<std::uint16_t>(v >> 16));
  }
  void i32(std::int32_t v) { u32(static_cast<std::uint32_t>(v)); }
};
struct Reader {
  const std::vector<std::uint8_t>& in;
  std::size_t pos = 0;
  std::uint8_t u8() { return in[pos++]; }
  std::uint16_t u16() {
    const std::uint16_t lo = u8();
    return static_cast<std::uint16_t>(lo | (u8() << 8));
  }
  std::uint32_t u32() {
    const std::uint32_t lo = u16();
    return lo | (static_cast<std::uint32_t>(u16()) << 16);
  }
  std::int32_t i32() { return static_cast<std::int32_t>(u32()); }
};
constexpr std::size_t kHelloFixed = 13;
bool fits(const Frame& f, std::uint8_t type, std::size_t len) {
  return f.type == type && f.payload.size() == len;
}
}  // namespace

std::vector<std::uint8_t> encode_payload(const HelloPayload& p) {
  Writer w;
  w.u16(p.protocol_version);
  w.u8(p.device_kind);
  w.u8(p.fw_major), w.u8(p.fw_minor), w.u8(p.fw_patch);
  w.u16(p.config_crc);
  w.u32(p.clock_hz);
  w.u8(p.rx_buffer_bytes);
  for (std::size_t i = 0; i < p.name.size() && i < 16; ++i)
    w.u8(static_cast<std::uint8_t>(p.name[i]));
  return w.out;
}
std::vector<std::uint8_t> encode_payload(const AckPayload& p) {
  Writer w;
  w.u8(p.seq), w.u8(p.code), w.u8(p.next_expected_seq), w.u8(p.reserved);
  w.u16(p.info);
  return w.out;
}
std::vector<std::uint8_t> encode_payload(const StatusPayload& p) {
  Writer w;
  w.u32(p.t_us);
  w.u8(p.state), w.u8(p.alarm_code), w.u8(p.switches), w.u8(p.flags);
  for (const auto& a : p.axes) w.i32(a.position_steps), w.i32(a.rate_sps);
  return w.out;
}
std::vector<std::uint8_t> encode_payload(const EventPayload& p) {
  Writer w;
  w.u32(p.t_us);
  w.u8(p.event), w.u8(p.axis), w.u8(p.cmd_seq), w.u8(p.code);
  w.i32(p.position_steps);
  w.u32(p.step_count);
  return w.out;
}
std::vector<std::uint8_t> encode_payload(const ClockPayload& p) {
  Writer w;
  w.u32(p.t_us);
  return w.out;
}
std::vector<std::uint8_t> encode_payload(const ImuSamplePayload& p) {
  Writer w;
  w.u32(p.t_us);
  w.u16(p.sample_index);
  for (auto b : p.regs) w.u8(b);
  return w.out;
}
std::vector<std::uint8_t> encode_payload(const MagSamplePayload& p) {
  Writer w;
  w.u32(p.t_us);
  for (auto b : p.regs) w.u8(b);
  return w.out;
}
std::vector<std::uint8_t> encode_payload(const ImuConfigPayload& p) {
  Writer w;
  w.u8(p.accel_fs), w.u8(p.gyro_fs), w.u8(p.dlpf_cfg), w.u8(p.smplrt_div), w.u8(p.ak_mode),
      w.u8(p.ak_bits);
  for (auto b : p.asa) w.u8(b);
  w.u8(p.who_am_i), w.u8(p.ak_wia);
  return w.out;
}

std::optional<HelloPayload> decode_hello(const Frame& f) {
  if (f.type != RIG_FRAME_HELLO || f.payload.size() < kHelloFixed ||
      f.payload.size() > kHelloFixed + 16)
    return std::nullopt;
  Reader r{f.payload};
  HelloPayload p;
  p.protocol_version = r.u16();
  p.device_kind = r.u8();
  p.fw_major = r.u8(), p.fw_minor = r.u8(), p.fw_patch = r.u8();
  p.config_crc = r.u16();
  p.clock_hz = r.u32();
  p.rx_buffer_bytes = r.u8();
  p.name.assign(f.payload.begin() + kHelloFixed, f.payload.end());
  if (const auto nul = p.name.find('\0'); nul != std::string::npos) p.name.resize(nul);
  return p;
}
std::optional<AckPayload> decode_ack(const Frame& f) {
  if (!fits(f, RIG_FRAME_ACK, 6)) return std::nullopt;
  Reader r{f.payload};
  AckPayload p;
  p.seq = r.u8(), p.code = r.u8(), p.next_expected_seq = r.u8(), p.reserved = r.u8();
  p.info = r.u16();
  return p;
}
std::optional<StatusPayload> decode_status(const Frame& f) {
  if (!fits(f, RIG_FRAME_STATUS, 24)) return std::nullopt;
  Reader r{f.payload};
  StatusPayload p;
  p.t_us = r.u32();
  p.state = r.u8(), p.alarm_code = r.u8(), p.switches = r.u8(), p.flags = r.u8();
  for (auto& a : p.axes) a.position_steps = r.i32(), a.rate_sps = r.i32();
  return p;
}
std::optional<EventPayload> decode_event(const Frame& f) {
  if (!fits(f, RIG_FRAME_EVENT, 16)) return std::nullopt;
  Reader r{f.payload};
  EventPayload p;
  p.t_us = r.u32();
  p.event = r.u8(), p.axis = r.u8(), p.cmd_seq = r.u8(), p.code = r.u8();
  p.position_steps = r.i32();
  p.step_count = r.u32();
  return p;
}
std::optional<ClockPayload> decode_clock(const Frame& f) {
  if (!fits(f, RIG_FRAME_CLOCK, 4)) return std::nullopt;
  Reader r{f.payload};
  return ClockPayload{r.u32()};
}
std::optional<ImuSamplePayload> decode_imu_sample(const Frame& f) {
  if (!fits(f, RIG_FRAME_IMU_SAMPLE, 20)) return std::nullopt;
  Reader r{f.payload};
  ImuSamplePayload p;
  p.t_us = r.u32();
  p.sample_index = r.u16();
  for (auto& b : p.regs) b = r.u8();
  return p;
}
std::optional<MagSamplePayload> decode_mag_sample(const Frame& f) {
  if (!fits(f, RIG_FRAME_MAG_SAMPLE, 11)) return std::nullopt;
  Reader r{f.payload};
  MagSamplePayload p;
  p.t_us = r.u32();
  for (auto& b : p.regs) b = r.u8();
  return p;
}
std::optional<ImuConfigPayload> decode_imu_config(const Frame& f) {
  if (!fits(f, RIG_FRAME_IMU_CONFIG, 11)) return std::nullopt;
  Reader r{f.payload};
  ImuConfigPayload p;
  p.accel_fs = r.u8(), p.gyro_fs = r.u8(), p.dlpf_cfg = r.u8(), p.smplrt_div = r.u8(),
  p.ak_mode = r.u8(), p.ak_bits = r.u8();
  for (auto& b : p.asa) b = r.u8();
  p.who_am_i = r.u8(), p.ak_wia = r.u8();
  return p;
}

std::string protocol_version_string(std::uint16_t version) {
  return std::to_string(version >> 8) + "." + std::to_string(version & 0xFF);
}

}  // namespace protocols
