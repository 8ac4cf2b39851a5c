# Shaking table: the El Centro 1940 N-S ground acceleration, scaled to a 20 mm stroke.
#
# The record is not copied into this repository: it lives in the shared data folder beside it
# (../shared/data/elcentro_1940/ from the repository root; see its README.txt for source and
# licence). Relative paths resolve against this file's folder, hence the three "..".
schema_version: 1
name: shaker_elcentro
description: "shaking table: El Centro 1940 N-S, whole record, 20 mm peak-to-peak"
tables:
  shaker: {stroke_limit_mm: 30}
mount: {on: shaker}
imu: {accel_range_g: 8, rate_hz: 500}
steps:
  - rest: {duration_s: 2}
  - label: El Centro 1940 N-S
    playback:
      file: ../../../shared/data/elcentro_1940/elcentro_1940_NS.csv
      column: acc_g
      unit: g
      scale_to_stroke_mm: 20
      highpass_hz: 0.1
  - rest: {duration_s: 2}
