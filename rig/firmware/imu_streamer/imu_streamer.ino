#include <Arduino.h>
#include "rig_link.h"
void rig_realtime_byte(uint8_t) {}
void setup() {}
void loop() {}
