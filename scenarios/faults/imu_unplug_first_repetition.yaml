# The short move with a fault in its scenario: in repetition 0 the IMU streamer's USB cable is
# pulled 0.3 s into the move and plugged back 1 s later; repetition 1 runs clean. A campaign of
# two repetitions shows that a device fault ends one run, not the campaign.
schema_version: 1
name: fault_imu_unplug_first_repetition
description: "linear table: +0.2 m along x; the IMU is unplugged mid-move in repetition 0"
site: {name: Mexicali, latitude_deg: 32.62, longitude_deg: -115.45, height_m: 10, date: 2026-07-01}
tables:
  linear:
    x: {min_m: -0.3, max_m: 0.3, max_speed_mps: 0.2, max_accel_mps2: 1.0}
mount: {on: linear, table_heading_deg: 0}
imu: {accel_range_g: 4, gyro_range_dps: 500, dlpf_config: 1, rate_hz: 500, mag_rate_hz: 100}
steps:
  - label: opening rest
    rest: {duration_s: 1}
  - label: X+ move
    move: {axis: x, distance_m: 0.2, speed_mps: 0.1, accel_mps2: 0.2, profile: trapezoidal}
  - label: closing rest
    rest: {duration_s: 0.5}
algorithms: [ikz_cf]
seed: 5
faults:
  - "unplug,device=imu,at=step+0.3,for=1,repetition=0"
