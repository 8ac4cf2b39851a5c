#include "rig/devices/mpu9250_decoder.h"

#include <cmath>
#include <stdexcept>

namespace rig::devices {

namespace mpu = protocols::mpu9250;

ChipMount ChipMount::flat_x_forward_z_up() {
  ChipMount m;
  m.C_bc = Vec3(1.0, -1.0, -1.0).asDiagonal();
  return m;
}

ChipMount ChipMount::from_rotation(const Mat3& C_bc) {
  // A reflection here would silently turn a right-handed chip into a left-handed body.
  if (!(C_bc.transpose() * C_bc).isIdentity(1e-9) || std::abs(C_bc.determinant() - 1.0) > 1e-9)
    throw std::invalid_argument("ChipMount: C_bc must be a rotation (orthonormal, determinant +1)");
  ChipMount m;
  m.C_bc = C_bc;
  return m;
}

Mpu9250Decoder::Mpu9250Decoder(const Mpu9250Config& config) : config_(config) {}

hikz::ImuSample Mpu9250Decoder::decode_imu(const mpu::AccelGyroRegisters& registers,
                                           double t_s) const {
  const mpu::AccelGyroReading r =
      mpu::decode(registers, config_.accel_full_scale, config_.gyro_full_scale);
  hikz::ImuSample s;
  s.t_s = t_s;
  s.specific_force_b = config_.mount.C_bc * to_vec3(r.specific_force_mps2);
  s.omega_b = config_.mount.C_bc * to_vec3(r.omega_radps);
  return s;
}

double Mpu9250Decoder::decode_temperature_C(const mpu::AccelGyroRegisters& registers) const {
  return mpu::temperature_from_counts(mpu::unpack_accel_gyro(registers).temperature);
}

DecodedMag Mpu9250Decoder::decode_mag(const mpu::Ak8963Registers& registers, double t_s) const {
  // decode() maps the AK8963's axes to the accel/gyro axes (swap_ak8963_and_accel_axes), so
  // from here on the magnetometer shares the accel/gyro mount.
  const mpu::MagReading r = mpu::decode(registers, config_.asa);
  DecodedMag out;
  out.sample.t_s = t_s;
  out.sample.m_b = config_.mount.C_bc * to_vec3(r.b_T);
  out.status = r.status;
  return out;
}

}  // namespace rig::devices
