// Table controller of the rig: two stepper axes (STEP/DIR/ENABLE), limit switches, and the
// rig's serial protocol (protocols/README.md). Builds with the Arduino IDE / arduino-cli for
// an Uno (arduino:avr:uno) and with the project's CMake (avr-gcc).
#include <Arduino.h>

#include "controller.h"

void setup() { controller_setup(); }

void loop() { controller_loop(); }
