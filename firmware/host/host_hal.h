// The host HAL: a pseudo-terminal stands in for the Teensy's USB serial port,
// pins are simulated, and a thread plays the hardware watchdog. The test
// interface (stdout lines, stdin commands) is described in docs/firmware.md.
#pragma once
#include <time.h>

#include <atomic>
#include <stdint.h>
#include <string>
#include <thread>

#include "../core/hal.h"
#include "../core/layout.h"
#include "../core/portmap.h"

namespace sculptor {

struct HostOptions {
  std::string id = "host";
  int fd = -1;  // an open pty master to reuse (after a simulated watchdog reset)
  uint8_t reset_cause = kResetPowerOn;
  bool log_outputs = true;
  Layout layout = kSafeLayout;  // --free-ports 0,3 and --ceilings ON,COOL,DUTY,WINDOW: the build's layout
  std::string store;            // --store FILE: the simulated EEPROM
  std::string self;  // path of this executable, for the simulated reset
  bool fake_clock = false;  // --clock MS: the clock stands still but for `tick N` (no watchdog)
  bool cold_wires = false;  // --cold-wires: as a board idle for longer than its hold (not after a reset)
  uint32_t start_ms = 0;
};

class HostHal : public Hal {
 public:
  explicit HostHal(const HostOptions& opt);
  ~HostHal();
  // Opens (or adopts) the pty and prints "ready pty=PATH"; false on failure.
  bool open_port();

  uint32_t millis() override;
  size_t serial_read(uint8_t* buf, size_t cap) override;
  bool serial_write(const uint8_t* buf, size_t n) override;
  bool write_output(uint8_t port, uint16_t value) override;
  bool outputs_enable(bool on) override;
  uint32_t enable_covers() override { return kPca9685Ports; }  // the simulated OE, as a Teensy's
  bool read_input(uint8_t port, uint8_t kind, uint16_t* words) override;
  void watchdog_begin(uint32_t timeout_ms) override;
  void watchdog_feed() override;
  uint8_t reset_cause() override { return opt_.reset_cause; }
  const char* board_id() override { return opt_.id.c_str(); }
  uint16_t capabilities() override;
  Layout default_layout() override { return opt_.layout; }
  bool wires_known_cold() override { return opt_.cold_wires; }
  uint32_t random32() override;
  size_t storage_size() override { return store_ >= 0 ? kStoreSize : 0; }
  uint8_t storage_read(size_t addr) override;
  void storage_write(size_t addr, uint8_t value) override;
  void note(const char* event, uint32_t detail) override;

  // Waits up to timeout_ms for serial bytes or a stdin command.
  void wait(int timeout_ms);
  // Runs pending stdin commands; false after "quit".
  bool commands();
  bool hung() const { return hung_; }
  // Milliseconds the fake clock is to advance (from `tick N`), taken by the main loop; -1: no tick asked.
  int64_t take_ticks() {
    const int64_t n = ticked_ ? static_cast<int64_t>(ticks_) : -1;
    ticks_ = 0;
    ticked_ = false;
    return n;
  }
  void advance() { ++fake_ms_; }
  void ticked() { line("ticked %u", fake_ms_.load()); }

 private:
  void command(const std::string& line);
  void line(const char* fmt, ...);
  void watchdog_loop();
  void print_output(uint8_t port);
  uint32_t clock_ms() const;  // a reading for the log's own lines, which the board never sees
  [[noreturn]] void reset(const char* cause = "watchdog", uint32_t start_ms = 0);

  HostOptions opt_;
  static constexpr size_t kStoreSize = 2048;  // as a Teensy 3.2's EEPROM
  int store_ = -1;
  int master_ = -1;
  bool stdin_open_ = true;
  bool quit_ = false;
  bool hung_ = false;
  uint32_t ticks_ = 0;
  bool ticked_ = false;
  std::atomic<uint32_t> fake_ms_{0};
  std::string pending_;
  uint64_t start_ns_ = 0;
  uint16_t outputs_[kOutputPorts] = {};  // what was last written to each port
  uint32_t write_failures_[kOutputPorts] = {};  // `outfail PORT N`: the next N writes fail
  bool enabled_ = true;  // the simulated PCA9685 output-enable (ports 8-23)
  uint16_t inputs_[kPortCount][3] = {};
  bool input_ok_[kPortCount] = {};
  std::atomic<uint64_t> feeds_{0};
  std::atomic<bool> stop_{false};
  std::thread watchdog_;
  clockid_t loop_clock_ = CLOCK_MONOTONIC;
  std::atomic<uint32_t> watchdog_ms_{0};
  // The board's latest clock reading: "out" lines carry it, so an output's logged time is the
  // time the board decided it (as on a Teensy, where the write follows within microseconds),
  // not a later reading after a serial write that waited for the host.
  std::atomic<uint32_t> last_ms_{0};
};

}  // namespace sculptor
