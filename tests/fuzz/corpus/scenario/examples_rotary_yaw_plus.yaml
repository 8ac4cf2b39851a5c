# Rotary plate: +90 deg of yaw (clockwise seen from above) between rests.
schema_version: 1
name: rotary_yaw_plus
description: "rotary plate: +90 deg at 45 deg/s"
tables:
  rotary: {max_rate_dps: 180, max_accel_dps2: 360, min_angle_deg: -360, max_angle_deg: 360}
mount: {on: rotary}
steps:
  - rest: {duration_s: 3}
  - turn: {angle_deg: 90, rate_dps: 45, accel_dps2: 90, profile: s_curve}
  - rest: {duration_s: 3}
  - turn: {angle_deg: -90, rate_dps: 45, accel_dps2: 90, profile: trapezoidal}
  - rest: {duration_s: 3}
metrics:
  - {name: final_yaw_error, algorithm: "*", max: 0.0873}   # 5 deg, in rad
