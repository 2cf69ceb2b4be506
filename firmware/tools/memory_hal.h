// An in-memory HAL for the host-only tools (fw-fuzz, fw-soak): a clock the
// tool sets, a byte queue for the serial port, the EEPROM as an array,
// outputs that can be made to fail, and a seeded random source.
#pragma once
#include <stdio.h>
#include <stdlib.h>

#include <functional>
#include <vector>

#include "../core/hal.h"
#include "../core/layout.h"
#include "../core/portmap.h"
#include "../core/protocol.h"

namespace sculptor {

// xorshift64: the tools' one random source, so a seed replays a run exactly.
struct Rng {
  uint64_t state = 1;
  explicit Rng(uint64_t seed) : state(seed * 2654435761u + 1) {}
  uint32_t next() {
    state ^= state << 13;
    state ^= state >> 7;
    state ^= state << 17;
    return static_cast<uint32_t>(state >> 11);
  }
  uint32_t below(uint32_t n) { return n ? next() % n : 0; }
  bool chance(uint32_t one_in) { return below(one_in) == 0; }
};

[[noreturn]] inline void tool_fail(const char* what) {
  fprintf(stderr, "FAIL %s\n", what);
  abort();
}

class MemoryHal : public Hal {
 public:
  explicit MemoryHal(Rng& rng) : rng_(rng) {}

  uint32_t clock = 0;
  std::vector<uint8_t> in;  // host -> board bytes not yet read
  size_t pos = 0;
  std::function<void(const uint8_t*, size_t)> on_send;  // board -> host bytes
  std::function<void(uint8_t, uint16_t)> on_output;     // every write that reached the pins
  std::function<void(size_t)> on_storage;               // every byte written to the EEPROM, by address
  uint32_t write_fail_one_in = 0;  // 0: writes never fail (else: now and then, on a PCA9685 port)
  uint32_t burst_from[kOutputPorts] = {}, burst_ms[kOutputPorts] = {};  // every write fails for a while
  uint32_t send_fail_one_in = 0;   // the host is not listening now and then
  bool has_enable = true;
  bool enabled = true;
  uint16_t pins[kOutputPorts] = {};  // what was last written to each port
  Layout layout = kSafeLayout;
  uint8_t eeprom[2048];

  void clear_eeprom() {
    for (uint8_t& b : eeprom) b = 0xFF;
  }
  // The level an output port really has: a PCA9685 port is off while its output-enable is.
  uint16_t level(uint8_t port) const { return (enabled || port < kNativePwmPorts) ? pins[port] : 0; }

  uint32_t millis() override { return clock; }
  size_t serial_read(uint8_t* buf, size_t cap) override {
    size_t n = rng_.below(static_cast<uint32_t>(cap) + 1);
    if (n > in.size() - pos) n = in.size() - pos;
    for (size_t i = 0; i < n; ++i) buf[i] = in[pos++];
    if (pos == in.size()) {
      in.clear();
      pos = 0;
    }
    return n;
  }
  bool serial_write(const uint8_t* buf, size_t n) override {
    if (send_fail_one_in && rng_.chance(send_fail_one_in)) return false;
    if (on_send) on_send(buf, n);
    return true;
  }
  // True when a write of the port failed in this millisecond of the clock or the one before.
  bool failed_recently(uint8_t port, uint32_t now) const { return failed_[port] && now - failed_at_[port] <= 1; }

  bool write_output(uint8_t port, uint16_t value) override {
    if (port >= kOutputPorts || value > kMaxValue) tool_fail("output out of range");
    if ((write_fail_one_in && port >= kNativePwmPorts && rng_.chance(write_fail_one_in)) ||
        clock - burst_from[port] < burst_ms[port]) {
      failed_[port] = true;
      failed_at_[port] = clock;
      return false;
    }
    pins[port] = value;
    if (on_output) on_output(port, level(port));
    return true;
  }
  uint32_t enable_covers() override { return has_enable ? kPca9685Ports : 0; }
  bool outputs_enable(bool on) override {
    if (!has_enable) return false;
    enabled = on;
    for (uint8_t p = kNativePwmPorts; p < kOutputPorts; ++p) {
      if (on_output && pins[p]) on_output(p, level(p));
    }
    return true;
  }
  bool read_input(uint8_t port, uint8_t kind, uint16_t* words) override {
    if (port >= kPortCount || input_words(kind) == 0) tool_fail("read of a port that is not an input");
    for (uint8_t k = 0; k < input_words(kind); ++k) words[k] = static_cast<uint16_t>(rng_.next());
    return !rng_.chance(20);
  }
  void watchdog_begin(uint32_t) override {}
  void watchdog_feed() override {}
  uint8_t reset_cause() override { return kResetWatchdog; }
  const char* board_id() override { return "memory"; }
  uint16_t capabilities() override { return kCapSimulated | kCapSmaLimits | (has_enable ? kCapOutputEnable : 0); }
  Layout default_layout() override { return layout; }
  uint32_t random32() override { return rng_.next(); }
  size_t storage_size() override { return sizeof eeprom; }
  uint8_t storage_read(size_t addr) override { return addr < sizeof eeprom ? eeprom[addr] : 0xFF; }
  void storage_write(size_t addr, uint8_t value) override {
    if (addr >= sizeof eeprom) tool_fail("storage write out of range");
    eeprom[addr] = value;
    if (on_storage) on_storage(addr);
  }

 private:
  Rng& rng_;
  bool failed_[kOutputPorts] = {};
  uint32_t failed_at_[kOutputPorts] = {};
};

}  // namespace sculptor
