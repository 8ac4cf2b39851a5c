# RepoIMU (Szczesna et al., ICCVG 2016, Silesian University of Technology, Gliwice): a T-stick
# wand and a 3-segment pendulum with an IMU and a Vicon reference orientation, 100 Hz:
#   rig replay --input ../shared/data/repoimu/TStick_Test02_Trial2.csv \
#              --format scenarios/formats/repoimu.yaml --out results/replay-tstick02
# The Vicon quaternion (columns 2-5) is the reference: the record scores each pipeline's
# orientation against it (orientation_rms_deg, after fitting the two fixed frame rotations).
schema_version: 1
name: repoimu
description: RepoIMU T-stick / pendulum IMU, accel m/s^2, gyro rad/s, magnetometer normalised, 100 Hz
delimiter: semicolon
# two header lines: the groups ("Time (s);Vicon Orientation;;;;IMU Acceleration;...") and the axes
skip_lines: 2
header: false
time:
  column: 1
  unit: s
accelerometer:
  columns: [6, 7, 8]
  unit: m/s^2
gyroscope:
  columns: [9, 10, 11]
  unit: rad/s
magnetometer:
  columns: [12, 13, 14]
  unit: normalised
# +9.8 m/s^2 on z at rest (specific force, z up): body FRD is x forward, y right, z down.
sensor_to_body: [+x, -y, -z]
# Gliwice; the recording date is not given beyond the 2016 paper: the middle of 2016 (WMM2015v2).
site: {name: Gliwice, latitude_deg: 50.29, longitude_deg: 18.67, height_m: 250, decimal_year: 2016.5}
# The Vicon orientation, W X Y Z: it rotates the marker body's vectors into the Vicon frame (the
# other convention fits the T-stick 02/2 estimates to 2.4 deg RMS instead of 0.87 for eskf; docs/real-data.md).
reference:
  orientation:
    columns: [2, 3, 4, 5]
    order: wxyz
    rotates: body_to_reference
