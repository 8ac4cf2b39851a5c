#include "protocols/mpu9250_registers.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>

namespace protocols::mpu9250 {
namespace {

/// Nearest count, saturated at [lo, hi]. A NaN (never produced by a sensor) maps to 0 so that
/// the conversion stays defined.
std::int16_t saturate(double counts, double lo, double hi) {
  if (std::isnan(counts)) return 0;
  return static_cast<std::int16_t>(std::clamp(std::nearbyint(counts), lo, hi));
}

std::int16_t saturate_int16(double counts) { return saturate(counts, -32768.0, 32767.0); }

std::int16_t from_big_endian(std::uint8_t high, std::uint8_t low) {
  return static_cast<std::int16_t>(static_cast<std::uint16_t>((high << 8) | low));
}

void to_big_endian(std::int16_t v, std::uint8_t& high, std::uint8_t& low) {
  const auto u = static_cast<std::uint16_t>(v);
  high = static_cast<std::uint8_t>(u >> 8);
  low = static_cast<std::uint8_t>(u & 0xFFu);
}

}  // namespace

double accel_lsb_per_g(AccelFullScale fs) {
  switch (fs) {
    case AccelFullScale::k2g:
      return 16384.0;
    case AccelFullScale::k4g:
      return 8192.0;
    case AccelFullScale::k8g:
      return 4096.0;
    case AccelFullScale::k16g:
      return 2048.0;
  }
  return 16384.0;
}

double gyro_lsb_per_dps(GyroFullScale fs) {
  switch (fs) {
    case GyroFullScale::k250dps:
      return 131.0;
    case GyroFullScale::k500dps:
      return 65.5;
    case GyroFullScale::k1000dps:
      return 32.8;
    case GyroFullScale::k2000dps:
      return 16.4;
  }
  return 131.0;
}

double accel_range_g(AccelFullScale fs) { return 2.0 * std::pow(2.0, static_cast<int>(fs)); }
double gyro_range_dps(GyroFullScale fs) { return 250.0 * std::pow(2.0, static_cast<int>(fs)); }

std::optional<AccelFullScale> accel_full_scale_from_range_g(double range_g) {
  for (auto fs :
       {AccelFullScale::k2g, AccelFullScale::k4g, AccelFullScale::k8g, AccelFullScale::k16g})
    if (range_g == accel_range_g(fs)) return fs;
  return std::nullopt;
}

std::optional<GyroFullScale> gyro_full_scale_from_range_dps(double range_dps) {
  for (auto fs : {GyroFullScale::k250dps, GyroFullScale::k500dps, GyroFullScale::k1000dps,
                  GyroFullScale::k2000dps})
    if (range_dps == gyro_range_dps(fs)) return fs;
  return std::nullopt;
}

// ---------------------------------------------------------------- accel, temperature, gyro

AccelGyroRegisters pack(const AccelGyroCounts& c) {
  AccelGyroRegisters r{};
  const std::array<std::int16_t, 7> words{c.accel[0], c.accel[1], c.accel[2], c.temperature,
                                          c.gyro[0],  c.gyro[1],  c.gyro[2]};
  for (std::size_t i = 0; i < words.size(); ++i) to_big_endian(words[i], r[2 * i], r[2 * i + 1]);
  return r;
}

AccelGyroCounts unpack_accel_gyro(const AccelGyroRegisters& r) {
  std::array<std::int16_t, 7> w{};
  for (std::size_t i = 0; i < w.size(); ++i) w[i] = from_big_endian(r[2 * i], r[2 * i + 1]);
  return {{w[0], w[1], w[2]}, w[3], {w[4], w[5], w[6]}};
}

std::int16_t temperature_to_counts(double temperature_C) {
  return saturate_int16((temperature_C - kTempOffsetC) * kTempLsbPerC);
}

double temperature_from_counts(std::int16_t counts) {
  return static_cast<double>(counts) / kTempLsbPerC + kTempOffsetC;
}

AccelGyroCounts to_counts(const AccelGyroReading& r, AccelFullScale accel_fs,
                          GyroFullScale gyro_fs) {
  const double a_scale = accel_lsb_per_g(accel_fs) / kStandardGravity;
  const double g_scale = gyro_lsb_per_dps(gyro_fs) / kDegToRad;
  AccelGyroCounts c;
  for (std::size_t i = 0; i < 3; ++i) {
    c.accel[i] = saturate_int16(r.specific_force_mps2[i] * a_scale);
    c.gyro[i] = saturate_int16(r.omega_radps[i] * g_scale);
  }
  c.temperature = temperature_to_counts(r.temperature_C);
  return c;
}

AccelGyroReading from_counts(const AccelGyroCounts& c, AccelFullScale accel_fs,
                             GyroFullScale gyro_fs) {
  const double a_lsb = kStandardGravity / accel_lsb_per_g(accel_fs);
  const double g_lsb = kDegToRad / gyro_lsb_per_dps(gyro_fs);
  AccelGyroReading r;
  for (std::size_t i = 0; i < 3; ++i) {
    r.specific_force_mps2[i] = static_cast<double>(c.accel[i]) * a_lsb;
    r.omega_radps[i] = static_cast<double>(c.gyro[i]) * g_lsb;
  }
  r.temperature_C = temperature_from_counts(c.temperature);
  return r;
}

// ---------------------------------------------------------------- AK8963

double ak8963_tesla_per_lsb(Ak8963Resolution resolution) {
  return resolution == Ak8963Resolution::k16Bit ? 0.15e-6 : 0.6e-6;
}

std::int16_t ak8963_max_count(Ak8963Resolution resolution) {
  return resolution == Ak8963Resolution::k16Bit ? std::int16_t{32760} : std::int16_t{8190};
}

double ak8963_sensitivity_adjustment(std::uint8_t asa) {
  return (static_cast<double>(asa) - 128.0) * 0.5 / 128.0 + 1.0;
}

std::array<double, 3> swap_ak8963_and_accel_axes(const std::array<double, 3>& v) {
  return {v[1], v[0], -v[2]};
}

Ak8963Registers pack(const Ak8963Counts& c) {
  Ak8963Registers r{};
  for (std::size_t i = 0; i < 3; ++i) {
    const auto u = static_cast<std::uint16_t>(c.h[i]);
    r[2 * i] = static_cast<std::uint8_t>(u & 0xFFu);  // little-endian: low byte first
    r[2 * i + 1] = static_cast<std::uint8_t>(u >> 8);
  }
  r[6] = c.st2;
  return r;
}

Ak8963Counts unpack_ak8963(const Ak8963Registers& r) {
  Ak8963Counts c;
  for (std::size_t i = 0; i < 3; ++i) c.h[i] = from_big_endian(r[2 * i + 1], r[2 * i]);
  c.st2 = r[6];
  return c;
}

Ak8963Counts to_counts(const std::array<double, 3>& b_T, const Ak8963Asa& asa,
                       Ak8963Resolution resolution) {
  const std::array<double, 3> b_ak = swap_ak8963_and_accel_axes(b_T);
  const double lsb = ak8963_tesla_per_lsb(resolution);
  const double max = ak8963_max_count(resolution);
  Ak8963Counts c;
  double sum_abs = 0.0;
  for (std::size_t i = 0; i < 3; ++i) {
    c.h[i] = saturate(b_ak[i] / (lsb * ak8963_sensitivity_adjustment(asa[i])), -max, max);
    sum_abs += std::abs(b_ak[i]);
  }
  c.st2 = resolution == Ak8963Resolution::k16Bit ? kSt2Bitm : std::uint8_t{0};
  if (sum_abs >= kAk8963OverflowSumT) c.st2 = static_cast<std::uint8_t>(c.st2 | kSt2Hofl);
  return c;
}

MagReading from_counts(const Ak8963Counts& c, const Ak8963Asa& asa) {
  const auto resolution = (c.st2 & kSt2Bitm) ? Ak8963Resolution::k16Bit : Ak8963Resolution::k14Bit;
  const double lsb = ak8963_tesla_per_lsb(resolution);
  std::array<double, 3> b_ak{};
  for (std::size_t i = 0; i < 3; ++i)
    b_ak[i] = static_cast<double>(c.h[i]) * lsb * ak8963_sensitivity_adjustment(asa[i]);
  MagReading m;
  m.b_T = swap_ak8963_and_accel_axes(b_ak);
  m.status = (c.st2 & kSt2Hofl) ? MagStatus::kOverflow : MagStatus::kOk;
  return m;
}

}  // namespace protocols::mpu9250
