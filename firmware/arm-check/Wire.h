// Minimal declaration of Teensyduino's TwoWire, ONLY for `make arm-check`.
#pragma once
#include <stddef.h>
#include <stdint.h>

class TwoWire {
 public:
  void begin();
  void setClock(uint32_t frequency);
  void beginTransmission(uint8_t address);
  size_t write(uint8_t data);
  uint8_t endTransmission(uint8_t sendStop);
  uint8_t endTransmission();
  uint8_t requestFrom(uint8_t address, uint8_t quantity);
  int available();
  int read();
};
extern TwoWire Wire;
extern TwoWire Wire1;
