// Minimal declarations of Teensyduino's EEPROM functions, ONLY for `make arm-check`.
#pragma once
#include <stdint.h>

extern "C" {
uint8_t eeprom_read_byte(const uint8_t* addr);
void eeprom_write_byte(uint8_t* addr, uint8_t value);
}
