// placeholder replaced below
#include <Arduino.h>
void setup() {}
void loop() {}
