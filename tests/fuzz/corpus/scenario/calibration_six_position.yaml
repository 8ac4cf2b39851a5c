# Six-position accelerometer test (IEEE Std 1293 annex A): each body axis up, then down, on a
# two-axis gimbal, with 12 s rests. The unit is an uncalibrated MPU-9250: zero-g offset and
# sensitivity at a third of the datasheet's initial tolerances (+-60 mg, +-3 %) as 1-sigma, so
# the calibration has something to find. Calibrate with
#   rig run scenarios/calibration/six_position.yaml --results results
#   rig calibrate six-position results/<run-id>
schema_version: 1
name: six_position
description: "six-position accelerometer calibration on a two-axis gimbal"
site: {name: Mexicali, latitude_deg: 32.62, longitude_deg: -115.45, height_m: 0, date: 2026-06-01}
tables:
  tilt: {max_tilt_deg: 180, max_rate_dps: 60, max_accel_dps2: 120}
mount: {on: tilt}
imu:
  rate_hz: 200
  errors:
    accel: {turn_on_bias_mg: 20, scale_factor_percent: 1}
steps:
  - {label: "-z up (level)", rest: {duration_s: 12}}
  - tilt: {roll_deg: 90, rate_dps: 45, accel_dps2: 90}
  - {label: "-y up", rest: {duration_s: 12}}
  - tilt: {roll_deg: -90, rate_dps: 45, accel_dps2: 90}
  - {label: "+y up", rest: {duration_s: 12}}
  - tilt: {roll_deg: 0, pitch_deg: 90, rate_dps: 45, accel_dps2: 90}
  - {label: "+x up", rest: {duration_s: 12}}
  - tilt: {pitch_deg: -90, rate_dps: 45, accel_dps2: 90}
  - {label: "-x up", rest: {duration_s: 12}}
  - tilt: {roll_deg: 180, pitch_deg: 0, rate_dps: 45, accel_dps2: 90}
  - {label: "+z up", rest: {duration_s: 12}}
algorithms: [strapdown]
