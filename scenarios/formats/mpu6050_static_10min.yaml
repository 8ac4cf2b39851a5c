# An MPU6050 + HMC5883L at rest for 655 s (github.com/sunsided/sensor-fusion, data/set-2,
# EUPL-1.2). Two files: give the MPU6050 log first and the HMC5883L log second:
#   rig replay --input ../shared/data/mpu6050_static_10min/unmoved-with-x-pointing-forward-10min_mpu6050.csv \
#              --input ../shared/data/mpu6050_static_10min/unmoved-with-x-pointing-forward-10min_hmc5883l.csv \
#              --format scenarios/formats/mpu6050_static_10min.yaml --out results/replay-mpu6050
# The same file describes the log for rig calibrate (for `rig calibrate mag`, the HMC5883L log second):
#   rig calibrate allan --format scenarios/formats/mpu6050_static_10min.yaml \
#              ../shared/data/mpu6050_static_10min/unmoved-with-x-pointing-forward-10min_mpu6050.csv
schema_version: 1
name: mpu6050_static_10min
description: InvenSense MPU6050 (accel g, gyro deg/s, ~100 Hz, bursty host timestamps) and Honeywell HMC5883L (gauss, ~77 Hz)
delimiter: ","
header: true
time:
  column: time_s
  unit: s
# The README: axes X forward, Y left, Z up, but the accelerometer reads -1 g on an axis that
# points up (it reports gravity, not specific force) and the gyro's X sign is flipped.
gyroscope:
  columns: [gyr_x_dps, gyr_y_dps, gyr_z_dps]
  unit: deg/s
  axes: [-x, +y, +z]
accelerometer:
  columns: [acc_x_g, acc_y_g, acc_z_g]
  unit: g
  axes: [-x, -y, -z]
magnetometer:
  file: second
  time:
    column: time_s
    unit: s
  columns: [mag_x_gauss, mag_y_gauss, mag_z_gauss]
  unit: gauss
# X forward, Y left, Z up -> body FRD.
sensor_to_body: [+x, -y, -z]
# The whole log is a rest; the detector is left to find it (the earliest quiet run).
# The sensor never moves: the record scores the tilt against the log's mean specific force.
reference: {stationary: true}
