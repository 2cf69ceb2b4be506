// Arduino entry points for the Teensy build: the HAL first (safe state),
// then the protocol core, which runs with or without a host attached.
#include <Arduino.h>

#include "../core/board.h"
#include "teensy_hal.h"

namespace {
sculptor::TeensyHal hal;
sculptor::Board board(hal);
}  // namespace

void setup() {
  hal.begin();
  board.begin();
}

void loop() { board.poll(); }
