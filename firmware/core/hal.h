// The hardware-abstraction layer the protocol core runs on. Two
// implementations: firmware/teensy (Arduino APIs) and firmware/host (POSIX
// pty, simulated pins); the fuzz and soak tools add in-memory ones. Every call
// must return promptly: the core's safety timing depends on its loop running.
#pragma once
#include <stddef.h>
#include <stdint.h>

namespace sculptor {

struct Layout;

class Hal {
 public:
  virtual uint32_t millis() = 0;
  // Reads what has arrived, at most cap bytes, without waiting.
  virtual size_t serial_read(uint8_t* buf, size_t cap) = 0;
  // Sends all n bytes or none (returns false: no host or no room); never blocks long.
  virtual bool serial_write(const uint8_t* buf, size_t n) = 0;
  // Drives an output port at a 12-bit level (0 = safe state); false when the
  // write did not reach the hardware (an I2C error): the core retries it.
  virtual bool write_output(uint8_t port, uint16_t value) = 0;
  // Switches the outputs of enable_covers() off at once in hardware (the
  // PCA9685's output-enable pin) or back on; false when the board cannot (then
  // only writes turn them off).
  virtual bool outputs_enable(bool on) {
    (void)on;
    return false;
  }
  // Bit p: outputs_enable(false) switches output port p off (0: no such switch).
  virtual uint32_t enable_covers() { return 0; }
  // Samples an input port of the given kind into 1 (ir, als) or 3 (acc) words.
  virtual bool read_input(uint8_t port, uint8_t kind, uint16_t* words) = 0;
  virtual void watchdog_begin(uint32_t timeout_ms) = 0;
  virtual void watchdog_feed() = 0;
  virtual uint8_t reset_cause() = 0;
  virtual const char* board_id() = 0;
  virtual uint16_t capabilities() = 0;
  // The layout the firmware was built with (core/layout.h): which output ports
  // are free of SMA limits, and the ceilings; a stored layout replaces it.
  virtual Layout default_layout() = 0;
  // True when the HAL knows every wire is cold at boot (the host build's
  // --cold-wires, for tests): the core then skips the hold after a reset.
  virtual bool wires_known_cold() { return false; }
  // A number the host cannot predict from earlier ones (challenges; not for secrets).
  virtual uint32_t random32() = 0;
  // Non-volatile bytes for the maintenance counters and the layout; size 0 = none.
  virtual size_t storage_size() = 0;
  virtual uint8_t storage_read(size_t addr) = 0;
  // Writes one byte; may take a few milliseconds (flash-backed EEPROM).
  virtual void storage_write(size_t addr, uint8_t value) = 0;
  // Diagnostics hook for events (safe state, limit hits); the host build logs them.
  virtual void note(const char* event, uint32_t detail) {
    (void)event;
    (void)detail;
  }

 protected:
  ~Hal() = default;
};

}  // namespace sculptor
