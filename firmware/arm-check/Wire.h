// Minimal declaration of Teensyduino's TwoWire, ONLY for `make arm-check`.
#pragma once
#include <stddef.h>
#include <stdint.h>

class TwoWire {
 public:
  void begin();
  void setClock(uint32_t frequency);
  void beginTransmission(uint8_t address);
  void beginTransmission(int address);
  size_t write(uint8_t data);
  size_t write(int data);
  size_t write(unsigned int data);
  size_t write(long data);
  size_t write(unsigned long data);
  uint8_t endTransmission(uint8_t sendStop);
  uint8_t endTransmission();
  // Teensyduino has both overload sets; declaring both catches ambiguous calls.
  uint8_t requestFrom(uint8_t address, uint8_t quantity);
  uint8_t requestFrom(int address, int quantity);
  int available();
  int read();
};
extern TwoWire Wire;
extern TwoWire Wire1;
