# A linear table with a home switch 5 cm behind its start, for the re-homing tests on the
# firmware-sim rig (the emulator's end-of-travel switches sit at the table's min_m and max_m):
# a 1 s rest, a 0.2 m move at 0.1 m/s (2.5 s: 16000 microsteps at 80 000 per metre), a 0.5 s
# rest. The bench that goes with it, with home_switch: true, is
# tests/emulator/fixtures/homing_bench.yaml.
schema_version: 1
name: fault_homing_short_travel
description: "linear table with 5 cm behind the start: +0.2 m along x, for homing after a reset"
site: {name: Mexicali, latitude_deg: 32.62, longitude_deg: -115.45, height_m: 10, date: 2026-07-01}
tables:
  linear:
    x: {min_m: -0.05, max_m: 0.25, max_speed_mps: 0.2, max_accel_mps2: 1.0}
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
