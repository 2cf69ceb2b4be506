// Minimal declarations of the Teensyduino functions the Teensy HAL calls,
// used ONLY by `make arm-check` (the Teensy core cannot be downloaded in CI).
// A real build uses Teensyduino's own Arduino.h; see docs/firmware.md.
#pragma once
#include <stddef.h>
#include <stdint.h>

#define OUTPUT 1
#define LOW 0
#define HIGH 1
#define PORT_PCR_MUX(n) (((n) & 7) << 8)
// Teensyduino's pin register macros (core_pins.h): the pin's bit-band aliases and its PORT_PCR.
#define portConfigRegister(pin) (sculptor_arm_check_pcr(pin))
#define portSetRegister(pin) (sculptor_arm_check_bitband(pin, 32))
#define portModeRegister(pin) (sculptor_arm_check_bitband(pin, 160))
#define A0 14
#define A1 15
#define A2 16
#define A3 17
#define A4 18
#define A5 19
#define A6 20
#define A7 21
#define A8 22
#define A9 23
#define A10 34
#define A11 35

extern "C" {
volatile uint32_t* sculptor_arm_check_pcr(uint8_t pin);
volatile uint8_t* sculptor_arm_check_bitband(uint8_t pin, uint32_t offset);
uint32_t millis(void);
uint32_t micros(void);
void delayMicroseconds(uint32_t usec);
void pinMode(uint8_t pin, uint8_t mode);
void digitalWrite(uint8_t pin, uint8_t val);
int analogRead(uint8_t pin);
void analogReadResolution(unsigned int bits);
void analogReadAveraging(unsigned int num);
void analogWrite(uint8_t pin, int val);
void analogWriteResolution(uint32_t bits);
}

class usb_serial_class {
 public:
  void begin(long baud);
  int available();
  int read();
  size_t write(const uint8_t* buffer, size_t size);
  uint8_t dtr();
};
extern usb_serial_class Serial;
