#include "teensy_hal.h"

#include <Arduino.h>
#include <Wire.h>
#include <avr/eeprom.h>

#include "../core/protocol.h"

namespace sculptor {

namespace {

// Kinetis K20 registers (reference manual, chapters "WDOG" and "RCM").
inline volatile uint16_t& reg16(uint32_t addr) { return *reinterpret_cast<volatile uint16_t*>(addr); }
inline volatile uint8_t& reg8(uint32_t addr) { return *reinterpret_cast<volatile uint8_t*>(addr); }
constexpr uint32_t kWdogStctrlh = 0x40052000, kWdogTovalh = 0x40052004, kWdogTovall = 0x40052006;
constexpr uint32_t kWdogRefresh = 0x4005200C, kWdogUnlock = 0x4005200E, kWdogPresc = 0x40052016;
constexpr uint16_t kWdogEn = 0x0001, kAllowUpdate = 0x0010, kStopEn = 0x0040, kWaitEn = 0x0080;
constexpr uint32_t kRcmSrs0 = 0x4007F000, kRcmSrs1 = 0x4007F001;

inline void irq_off() { __asm__ volatile("cpsid i" ::: "memory"); }
inline void irq_on() { __asm__ volatile("cpsie i" ::: "memory"); }

constexpr uint8_t kPwmPins[kNativePwmPorts] = {3, 4, 5, 6, 9, 10, 25, 32};
constexpr uint8_t kAdcPins[kFirstAccPort - kFirstAdcPort] = {A0, A1, A2, A3, A4, A5, A6, A7, A8, A9, A10, A11};

constexpr uint8_t kPca = 0x40;    // PCA9685 on Wire1
constexpr uint8_t kMux = 0x70;    // I2C multiplexer on Wire, one channel per device port
constexpr uint8_t kAdxl = 0x53;   // ADXL345, SDO low

bool i2c_write(TwoWire& bus, uint8_t addr, const uint8_t* data, uint8_t n) {
  bus.beginTransmission(addr);
  for (uint8_t i = 0; i < n; ++i) bus.write(data[i]);
  return bus.endTransmission() == 0;
}

}  // namespace

void TeensyHal::begin() {
  for (uint8_t pin : kPwmPins) {
    pinMode(pin, OUTPUT);
    digitalWrite(pin, LOW);
  }
  const uint8_t srs0 = reg8(kRcmSrs0), srs1 = reg8(kRcmSrs1);
  reset_cause_ = (srs0 & 0x20) ? kResetWatchdog : (srs1 & 0x04) ? kResetSoftware : (srs0 & 0x40) ? kResetPin : kResetPowerOn;
  analogWriteResolution(8);
  analogReadResolution(12);
  analogReadAveraging(32);
  Serial.begin(115200);  // USB CDC: returns at once, host or not
  Wire.begin();
  Wire.setClock(400000);
  Wire1.begin();
  Wire1.setClock(400000);
  // PCA9685: sleep, prescale for ~1.5 kHz PWM, wake with auto-increment, totem-pole outputs, all off.
  const uint8_t sleep[] = {0x00, 0x10}, prescale[] = {0xFE, 3}, wake[] = {0x00, 0x20}, mode2[] = {0x01, 0x04};
  const uint8_t all_off[] = {0xFA, 0x00, 0x00, 0x00, 0x10};
  pca_ok_ = i2c_write(Wire1, kPca, sleep, 2) && i2c_write(Wire1, kPca, prescale, 2) && i2c_write(Wire1, kPca, wake, 2) &&
            i2c_write(Wire1, kPca, mode2, 2) && i2c_write(Wire1, kPca, all_off, 5);
  delayMicroseconds(500);  // oscillator start-up before RESTART
  const uint8_t restart[] = {0x00, 0xA0};
  pca_ok_ = pca_ok_ && i2c_write(Wire1, kPca, restart, 2);
}

uint32_t TeensyHal::millis() { return ::millis(); }

size_t TeensyHal::serial_read(uint8_t* buf, size_t cap) {
  size_t n = 0;
  while (n < cap && Serial.available() > 0) buf[n++] = static_cast<uint8_t>(Serial.read());
  return n;
}

bool TeensyHal::serial_write(const uint8_t* buf, size_t n) {
  if (!Serial.dtr()) return false;  // no host has the port open: drop, never block
  return Serial.write(buf, n) == n;
}

void TeensyHal::write_output(uint8_t port, uint16_t value) {
  if (value > kMaxValue) value = 0;
  if (port < kNativePwmPorts) {
    analogWrite(kPwmPins[port], value >> 4);
  } else if (port < kOutputPorts) {
    pca_write(static_cast<uint8_t>(port - kNativePwmPorts), value);
  }
}

bool TeensyHal::pca_write(uint8_t channel, uint16_t value) {
  // LEDn_ON/OFF registers; bit 4 of ON_H / OFF_H selects full on / full off.
  uint8_t regs[5] = {static_cast<uint8_t>(0x06 + 4 * channel), 0, 0, 0, 0};
  if (value == 0) {
    regs[4] = 0x10;
  } else if (value == kMaxValue) {
    regs[2] = 0x10;
  } else {
    regs[3] = static_cast<uint8_t>(value);
    regs[4] = static_cast<uint8_t>(value >> 8);
  }
  return i2c_write(Wire1, kPca, regs, 5);
}

bool TeensyHal::read_input(uint8_t port, uint8_t kind, uint16_t* words) {
  if (port >= kFirstAdcPort && port < kFirstAccPort && (kind == kIr || kind == kAls)) {
    words[0] = static_cast<uint16_t>(analogRead(kAdcPins[port - kFirstAdcPort]));
    return true;
  }
  if (port >= kFirstAccPort && port < kPortCount && kind == kAcc) {
    return adxl_read(static_cast<uint8_t>(port - kFirstAccPort), words);
  }
  return false;
}

bool TeensyHal::adxl_init() {
  const uint8_t rate[] = {0x2C, 0x0C}, format[] = {0x31, 0x08}, power[] = {0x2D, 0x08};  // 400 Hz, full res, measure
  return i2c_write(Wire, kAdxl, rate, 2) && i2c_write(Wire, kAdxl, format, 2) && i2c_write(Wire, kAdxl, power, 2);
}

bool TeensyHal::adxl_read(uint8_t channel, uint16_t* words) {
  const uint8_t select = static_cast<uint8_t>(1u << channel);
  if (!i2c_write(Wire, kMux, &select, 1)) return false;
  if (!adxl_ready_[channel] && !(adxl_ready_[channel] = adxl_init())) return false;
  Wire.beginTransmission(kAdxl);
  Wire.write(0x32);  // DATAX0; x, y, z follow, little-endian
  if (Wire.endTransmission(0) != 0 || Wire.requestFrom(static_cast<int>(kAdxl), 6) != 6) {
    adxl_ready_[channel] = false;
    return false;
  }
  for (uint8_t k = 0; k < 3; ++k) {
    const uint8_t lo = static_cast<uint8_t>(Wire.read());
    const uint8_t hi = static_cast<uint8_t>(Wire.read());
    words[k] = static_cast<uint16_t>(lo | hi << 8);
  }
  return true;
}

void TeensyHal::watchdog_begin(uint32_t timeout_ms) {
  // Teensyduino's start-up leaves ALLOWUPDATE set, so the watchdog can be configured here.
  irq_off();
  reg16(kWdogUnlock) = 0xC520;
  reg16(kWdogUnlock) = 0xD928;
  __asm__ volatile("nop");
  __asm__ volatile("nop");
  reg16(kWdogTovalh) = static_cast<uint16_t>(timeout_ms >> 16);  // 1 kHz LPO clock: ticks are ms
  reg16(kWdogTovall) = static_cast<uint16_t>(timeout_ms);
  reg16(kWdogPresc) = 0;
  reg16(kWdogStctrlh) = kAllowUpdate | kWdogEn | kStopEn | kWaitEn;
  irq_on();
}

void TeensyHal::watchdog_feed() {
  const uint32_t now = ::millis();
  if (now == fed_ms_) return;  // once per ms is plenty against a 100 ms timeout
  fed_ms_ = now;
  irq_off();
  reg16(kWdogRefresh) = 0xA602;
  reg16(kWdogRefresh) = 0xB480;
  irq_on();
}

uint8_t TeensyHal::storage_read(size_t addr) { return eeprom_read_byte(reinterpret_cast<const uint8_t*>(addr)); }

void TeensyHal::storage_write(size_t addr, uint8_t value) {
  eeprom_write_byte(reinterpret_cast<uint8_t*>(addr), value);  // skips bytes that already hold value
}

uint16_t TeensyHal::capabilities() {
  return static_cast<uint16_t>(kCapNativePwm | (pca_ok_ ? kCapPca9685 : 0) | kCapAdxl345 | kCapWatchdog | kCapSmaLimits);
}

}  // namespace sculptor
