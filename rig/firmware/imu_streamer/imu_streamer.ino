// IMU streamer of the rig: an MPU-9250 (and its AK8963 magnetometer through the I2C bypass)
// on an Arduino Uno, sampled on the data-ready interrupt (INT0, D2) and streamed as binary
// frames (protocols/README.md section 7). Builds with the Arduino IDE / arduino-cli and CMake.
#include <Arduino.h>

#include "imu.h"

void setup() { imu_setup(); }

void loop() { imu_loop(); }
