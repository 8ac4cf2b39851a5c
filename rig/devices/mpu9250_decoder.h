#pragma once
// Register images of an MPU-9250 (+ AK8963) and device timestamps -> body-frame samples in SI.
// The one decoding path of every rig: the sensor model (rig/sim/mpu9250_model.h), the virtual
// chip of the firmware emulator and a real chip on a serial link all hand their bytes here.
#include <cstdint>

#include "hikz/types.h"
#include "protocols/mpu9250_registers.h"

namespace rig::devices {

using hikz::Mat3;
using hikz::Vec3;

/// How the chip sits on the body: C_bc maps vectors in the chip's accel/gyro axes (right-handed,
/// Z out of the top of the package) to the body frame FRD, v_b = C_bc v_chip.
struct ChipMount {
  Mat3 C_bc = Mat3::Identity();
  /// Flat, package X forward, Z up (docs/conventions.md): b = [x, -y, -z]_chip.
  static ChipMount flat_x_forward_z_up();
  /// Any other mounting, given as the chip-to-body rotation (must be proper orthonormal).
  static ChipMount from_rotation(const Mat3& C_bc);
};

/// What the host has configured and read back from the chip at start-up; the decoder needs
/// exactly this to turn counts into physics.
struct Mpu9250Config {
  protocols::mpu9250::AccelFullScale accel_full_scale = protocols::mpu9250::AccelFullScale::k4g;
  protocols::mpu9250::GyroFullScale gyro_full_scale = protocols::mpu9250::GyroFullScale::k500dps;
  protocols::mpu9250::Ak8963Asa asa{128, 128, 128};  ///< the unit's fuse-ROM bytes
  ChipMount mount = ChipMount::flat_x_forward_z_up();
};

/// A decoded magnetometer sample. An overflowed measurement (HOFL) is flagged, not thrown: the
/// AK8963 datasheet calls its data invalid, and the estimators reject it.
struct DecodedMag {
  hikz::MagSample sample;
  protocols::mpu9250::MagStatus status = protocols::mpu9250::MagStatus::kOk;
};

class Mpu9250Decoder {
 public:
  explicit Mpu9250Decoder(const Mpu9250Config& config = {});

  /// Accel/gyro burst read taken at device time t_s -> body-frame specific force and rate.
  hikz::ImuSample decode_imu(const protocols::mpu9250::AccelGyroRegisters& registers,
                             double t_s) const;
  /// The temperature in the same burst read, degC.
  double decode_temperature_C(const protocols::mpu9250::AccelGyroRegisters& registers) const;
  /// AK8963 HXL..ST2 read at device time t_s -> body-frame field (ASA applied).
  DecodedMag decode_mag(const protocols::mpu9250::Ak8963Registers& registers, double t_s) const;

  const Mpu9250Config& config() const { return config_; }

 private:
  Mpu9250Config config_;
};

/// Chip-axis arrays <-> Eigen, for the code on either side of the codec.
inline Vec3 to_vec3(const std::array<double, 3>& a) { return {a[0], a[1], a[2]}; }
inline std::array<double, 3> to_array(const Vec3& v) { return {v.x(), v.y(), v.z()}; }

}  // namespace rig::devices
