// The Teensy 3.x HAL: USB serial, native PWM and a PCA9685 for outputs,
// 12-bit averaged ADC and ADXL345 accelerometers for inputs, the K20's
// hardware watchdog. Port layout: core/portmap.h and docs/protocol.md.
#pragma once
#include <stdint.h>

#include "../core/hal.h"
#include "../core/portmap.h"

#ifndef SCULPTOR_SMA_PORTS
#define SCULPTOR_SMA_PORTS 0u  // e.g. -DSCULPTOR_SMA_PORTS=0x3F00 for SMA on ports 8-13
#endif

#ifndef SCULPTOR_BOARD_ID
#define SCULPTOR_BOARD_ID "teensy"
#endif

namespace sculptor {

class TeensyHal : public Hal {
 public:
  // Drives every output to its safe state and starts the buses; never waits for USB.
  void begin();

  uint32_t millis() override;
  size_t serial_read(uint8_t* buf, size_t cap) override;
  bool serial_write(const uint8_t* buf, size_t n) override;
  void write_output(uint8_t port, uint16_t value) override;
  bool read_input(uint8_t port, uint8_t kind, uint16_t* words) override;
  void watchdog_begin(uint32_t timeout_ms) override;
  void watchdog_feed() override;
  uint8_t reset_cause() override { return reset_cause_; }
  const char* board_id() override { return SCULPTOR_BOARD_ID; }
  uint16_t capabilities() override;
  uint32_t sma_ports() override { return SCULPTOR_SMA_PORTS; }
  size_t storage_size() override { return 2048; }  // Teensy 3.1/3.2 EEPROM
  uint8_t storage_read(size_t addr) override;
  void storage_write(size_t addr, uint8_t value) override;

 private:
  bool pca_write(uint8_t channel, uint16_t value);
  bool adxl_read(uint8_t channel, uint16_t* words);
  bool adxl_init();  // on the mux channel selected last
  uint8_t reset_cause_ = kResetPowerOn;
  bool pca_ok_ = false;
  bool adxl_ready_[kPortCount - kFirstAccPort] = {};
  uint32_t fed_ms_ = 0;
};

}  // namespace sculptor
