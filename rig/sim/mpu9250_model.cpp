#include "rig/sim/mpu9250_model.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace rig::sim {
namespace mpu = protocols::mpu9250;

namespace {

void require_dlpf_cfg(int cfg) {
  if (cfg < 0 || cfg > 7)
    throw std::invalid_argument("MPU-9250: dlpf_config must be 0..7 (DLPF_CFG), got " +
                                std::to_string(cfg));
}

/// Bilinear first-order low-pass pre-warped to an exact 3 dB point: with K = tan(pi fc / fs),
/// H(z) = K (1 + z^-1) / ((1 + K) + (K - 1) z^-1).
hikz::IirDesign first_order_low_pass(double fc_hz, double fs_hz) {
  const double K = std::tan(std::numbers::pi * fc_hz / fs_hz);
  hikz::SecondOrderSection s;
  s.b0 = s.b1 = K / (1.0 + K);
  s.a1 = (K - 1.0) / (K + 1.0);
  return {{s}};
}

/// Its delay at DC: half a sample for the zero at z = -1 plus p / (1 - p) for the pole
/// p = (1 - K) / (1 + K): 1 / (2 K) samples, i.e. 1 / (2 pi fc) for fc << fs.
double first_order_delay_s(double fc_hz, double fs_hz) {
  return 1.0 / (2.0 * std::tan(std::numbers::pi * fc_hz / fs_hz) * fs_hz);
}

/// Ticks of `rate_hz` in one period of `output_hz`, when whole; 0 otherwise.
std::size_t whole_ratio(double rate_hz, double output_hz) {
  if (!(output_hz > 0.0)) return 0;
  const double r = rate_hz / output_hz;
  const double n = std::round(r);
  return (n >= 1.0 && std::abs(r - n) < 1e-9 * n) ? static_cast<std::size_t>(n) : 0;
}

/// The ADC saturates before the DLPF: nothing beyond full scale reaches the filter.
Vec3 saturate(const Vec3& v, double lsb) {
  return v.cwiseMax(-32768.0 * lsb).cwiseMin(32767.0 * lsb);
}

/// The unit's ASA bytes. The AK8963 datasheet gives the adjustment formula but no spread of
/// the bytes across units; each is drawn uniformly from 96..160 (+-12.5 % sensitivity), an
/// assumption, from its own stream so the other errors of a seed do not depend on it.
mpu::Ak8963Asa draw_asa(std::uint64_t seed) {
  std::mt19937_64 rng(seed ^ 0xA5A5'8963'0000'0001ull);
  std::uniform_int_distribution<int> byte(96, 160);
  mpu::Ak8963Asa asa{};
  for (auto& a : asa) a = static_cast<std::uint8_t>(byte(rng));
  return asa;
}

}  // namespace

DlpfTiming gyro_dlpf_timing(int cfg) {
  require_dlpf_cfg(cfg);
  // RM register 26 (CONFIG), FCHOICE_B = 00: bandwidth Hz, delay ms, internal rate kHz.
  static constexpr double kTable[8][3] = {{250, 0.97, 8}, {184, 2.9, 1},  {92, 3.9, 1},
                                          {41, 5.9, 1},   {20, 9.9, 1},   {10, 17.85, 1},
                                          {5, 33.48, 1},  {3600, 0.17, 8}};
  const auto& row = kTable[cfg];
  return {row[0], row[1] * 1e-3, row[2] * 1e3};
}

DlpfTiming accel_dlpf_timing(int cfg) {
  require_dlpf_cfg(cfg);
  // RM register 29 (ACCEL_CONFIG 2), ACCEL_FCHOICE_B = 0: bandwidth Hz, delay ms; 1 kHz rate.
  static constexpr double kTable[8][2] = {{218.1, 1.88}, {218.1, 1.88}, {99, 2.88},    {44.8, 4.88},
                                          {21.2, 8.87},  {10.2, 16.83}, {5.05, 32.48}, {420, 1.38}};
  const auto& row = kTable[cfg];
  return {row[0], row[1] * 1e-3, 1e3};
}

// ---------------------------------------------------------------- DLPF

DlpfModel::DlpfModel(const DlpfTiming& t)
    : timing_(t),
      design_(first_order_low_pass(t.bandwidth_hz, t.internal_rate_hz)),
      filter_(design_) {
  // The rest of the tabulated delay is pipeline: rounded to whole internal samples.
  const double rest_s = t.delay_s - first_order_delay_s(t.bandwidth_hz, t.internal_rate_hz);
  const auto n = static_cast<std::size_t>(std::max(0.0, std::round(rest_s * t.internal_rate_hz)));
  pipeline_.assign(n, Vec3::Zero());
}

Vec3 DlpfModel::step(const Vec3& x) {
  const Vec3 y = filter_.step(x);
  if (pipeline_.empty()) return y;
  const Vec3 out = pipeline_[head_];
  pipeline_[head_] = y;
  head_ = (head_ + 1) % pipeline_.size();
  return out;
}

void DlpfModel::reset_to(const Vec3& x) {
  filter_.reset_to(x);
  std::fill(pipeline_.begin(), pipeline_.end(), x);  // unit DC gain
}

double DlpfModel::delay_s() const {
  return first_order_delay_s(timing_.bandwidth_hz, timing_.internal_rate_hz) +
         static_cast<double>(pipeline_.size()) / timing_.internal_rate_hz;
}

std::complex<double> DlpfModel::response(double f_hz) const {
  const double w = 2.0 * std::numbers::pi * f_hz / timing_.internal_rate_hz;
  return design_.response(f_hz, timing_.internal_rate_hz) *
         std::polar(1.0, -w * static_cast<double>(pipeline_.size()));
}

// ---------------------------------------------------------------- the chip

Mpu9250Model::Mpu9250Model(const scenario::ImuSettings& s, const devices::ChipMount& mount)
    : settings_(s),
      gyro_timing_(gyro_dlpf_timing(s.dlpf_config)),
      accel_timing_(accel_dlpf_timing(s.dlpf_config)),
      gyro_dlpf_(gyro_timing_),
      accel_dlpf_(accel_timing_),
      errors_(s.errors) {
  const auto afs = mpu::accel_full_scale_from_range_g(s.accel_range_g);
  const auto gfs = mpu::gyro_full_scale_from_range_dps(s.gyro_range_dps);
  if (!afs) throw std::invalid_argument("MPU-9250: accel_range_g must be 2, 4, 8 or 16");
  if (!gfs) throw std::invalid_argument("MPU-9250: gyro_range_dps must be 250, 500, 1000 or 2000");
  config_.accel_full_scale = *afs;
  config_.gyro_full_scale = *gfs;
  config_.asa = draw_asa(s.errors.seed);
  config_.mount = mount;

  // With DLPF_CFG 1..6 the output rate is 1 kHz / (1 + SMPLRT_DIV), SMPLRT_DIV 0..255; with 0
  // or 7 the gyro registers refresh at 8 kHz and the divider does not apply (RM register 25).
  ticks_per_output_ = whole_ratio(internal_rate_hz(), s.rate_hz);
  const bool divider_applies = gyro_timing_.internal_rate_hz == 1e3;
  if (ticks_per_output_ == 0 || (divider_applies && ticks_per_output_ > 256)) {
    throw std::invalid_argument("MPU-9250: rate_hz " + std::to_string(s.rate_hz) + " is not " +
                                (divider_applies ? "1000 / (1 + SMPLRT_DIV)" : "8000 / n") +
                                " for DLPF_CFG " + std::to_string(s.dlpf_config));
  }
  ticks_per_accel_ = whole_ratio(internal_rate_hz(), accel_timing_.internal_rate_hz);
  // The AK8963 measures continuously at 8 Hz (mode 1) or 100 Hz (mode 2) only (AK, CNTL1).
  if (s.mag_rate_hz != 8.0 && s.mag_rate_hz != 100.0)
    throw std::invalid_argument("AK8963: mag_rate_hz must be 8 or 100 (continuous mode 1 or 2)");
}

double Mpu9250Model::temperature_C(double t_s) const {
  return settings_.temperature_C + settings_.temperature_drift_C_per_s * t_s;
}

void Mpu9250Model::feed(const hikz::ImuSample& ideal_b) {
  const Mat3 C_cb = config_.mount.C_bc.transpose();
  const double T = temperature_C(ideal_b.t_s);
  const double a_lsb = mpu::kStandardGravity / mpu::accel_lsb_per_g(config_.accel_full_scale);
  const double g_lsb = mpu::kDegToRad / mpu::gyro_lsb_per_dps(config_.gyro_full_scale);
  const bool first = tick_ == 0;
  // The accelerometer is drawn before the gyroscope, as ImuErrorModel::apply does.
  if (tick_ % ticks_per_accel_ == 0) {
    const Vec3 a = saturate(errors_.apply_accel(C_cb * ideal_b.specific_force_b,
                                                1.0 / accel_timing_.internal_rate_hz, T),
                            a_lsb);
    if (first) accel_dlpf_.reset_to(a);
    accel_out_ = accel_dlpf_.step(a);
  }
  const Vec3 g = saturate(
      errors_.apply_gyro(C_cb * ideal_b.omega_b, 1.0 / gyro_timing_.internal_rate_hz, T), g_lsb);
  if (first) gyro_dlpf_.reset_to(g);
  gyro_out_ = gyro_dlpf_.step(g);

  // The sample-rate divider strobes the output registers; the 8 kHz modes refresh every tick.
  const bool strobe = gyro_timing_.internal_rate_hz != 1e3 || tick_ % ticks_per_output_ == 0;
  if (strobe) {
    mpu::AccelGyroReading r;
    r.specific_force_mps2 = devices::to_array(accel_out_);
    r.omega_radps = devices::to_array(gyro_out_);
    // The temperature sensor has its own, slower filter (RM register 26); a die temperature
    // that drifts by degrees per minute does not need it.
    r.temperature_C = T;
    registers_ = mpu::encode(r, config_.accel_full_scale, config_.gyro_full_scale);
  }
  ++tick_;
}

mpu::Ak8963Registers Mpu9250Model::measure_mag(const hikz::MagSample& ideal_b) {
  // Hard and soft iron belong to the body the chip is fixed to; the noise is the AK8963's.
  const hikz::MagSample m = errors_.apply(ideal_b);
  const Vec3 m_c = config_.mount.C_bc.transpose() * m.m_b;
  // encode() puts the field on the AK8963's own axes (swap_ak8963_and_accel_axes), divides by
  // the unit's sensitivity adjustment, rounds to 0.15 uT and clips, as the chip reports it.
  return mpu::encode(devices::to_array(m_c), config_.asa, mpu::Ak8963Resolution::k16Bit);
}

}  // namespace rig::sim
