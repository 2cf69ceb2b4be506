// The Teensy 3.x HAL: USB serial, native PWM and a PCA9685 for outputs,
// 12-bit averaged ADC and ADXL345 accelerometers for inputs, the K20's
// hardware watchdog. Port layout: core/portmap.h and docs/protocol.md.
#pragma once
#include <stdint.h>

#include "../core/hal.h"
#include "../core/layout.h"
#include "../core/portmap.h"

// The build's layout (docs/firmware.md, "SMA limits"): output ports that carry
// no SMA wire, e.g. -DSCULPTOR_FREE_PORTS=0x00FF for LEDs on ports 0-7. Every
// other output port is limited. `sculptor layout write` stores a layout that
// replaces this one without reflashing.
#ifndef SCULPTOR_FREE_PORTS
#define SCULPTOR_FREE_PORTS 0u
#endif

#ifndef SCULPTOR_BOARD_ID
#define SCULPTOR_BOARD_ID "teensy"
#endif

// The Teensy pin wired to the PCA9685's active-low OE (output enable), with a
// pull-up to 3.3 V so the outputs are off while the Teensy is in reset; leave
// it undefined when OE is tied low (docs/hardware.md, "Output enable").
// #define SCULPTOR_PCA_OE_PIN 2

namespace sculptor {

class TeensyHal : public Hal {
 public:
  // Drives every output to its safe state and starts the buses; never waits for USB.
  void begin();

  uint32_t millis() override;
  size_t serial_read(uint8_t* buf, size_t cap) override;
  bool serial_write(const uint8_t* buf, size_t n) override;
  bool write_output(uint8_t port, uint16_t value) override;
  bool outputs_enable(bool on) override;
  uint32_t enable_covers() override;
  bool read_input(uint8_t port, uint8_t kind, uint16_t* words) override;
  void watchdog_begin(uint32_t timeout_ms) override;
  void watchdog_feed() override;
  uint8_t reset_cause() override { return reset_cause_; }
  const char* board_id() override { return SCULPTOR_BOARD_ID; }
  uint16_t capabilities() override;
  Layout default_layout() override;
  uint32_t random32() override;
  size_t storage_size() override { return 2048; }  // Teensy 3.1/3.2 EEPROM
  uint8_t storage_read(size_t addr) override;
  void storage_write(size_t addr, uint8_t value) override;

 private:
  bool pca_init();
  bool pca_write(uint8_t channel, uint16_t value);
  bool pca_is_off(uint8_t channel);
  bool adxl_read(uint8_t channel, uint16_t* words);
  bool adxl_init();  // on the mux channel selected last
  uint8_t reset_cause_ = kResetPowerOn;
  bool pca_ok_ = false;
  bool adxl_ready_[kPortCount - kFirstAccPort] = {};
  uint32_t fed_ms_ = 0;
  uint32_t random_ = 0;
};

}  // namespace sculptor
