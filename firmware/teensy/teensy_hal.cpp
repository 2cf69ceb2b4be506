#include "teensy_hal.h"

#include <Arduino.h>
#include <Wire.h>
#include <avr/eeprom.h>

#include "../core/protocol.h"

namespace sculptor {

namespace {

// Kinetis K20 registers (reference manual, chapters "WDOG", "RCM", "SIM", "PORT", "GPIO").
inline volatile uint16_t& reg16(uint32_t addr) { return *reinterpret_cast<volatile uint16_t*>(addr); }
inline volatile uint32_t& reg32(uint32_t addr) { return *reinterpret_cast<volatile uint32_t*>(addr); }
inline volatile uint8_t& reg8(uint32_t addr) { return *reinterpret_cast<volatile uint8_t*>(addr); }
constexpr uint32_t kWdogStctrlh = 0x40052000, kWdogTovalh = 0x40052004, kWdogTovall = 0x40052006;
constexpr uint32_t kWdogRefresh = 0x4005200C, kWdogUnlock = 0x4005200E, kWdogPresc = 0x40052016;
constexpr uint16_t kWdogEn = 0x0001, kAllowUpdate = 0x0010, kStopEn = 0x0040, kWaitEn = 0x0080;
constexpr uint32_t kRcmSrs0 = 0x4007F000, kRcmSrs1 = 0x4007F001;
constexpr uint32_t kSimScgc5 = 0x40048038, kPortClocks = 0x3E00;  // clock gates of ports A-E
// Wire1 (I2C1) on Teensy 3.1/3.2 pins 29 (SCL1, PTC10) and 30 (SDA1, PTC11).
constexpr uint32_t kPortcPcr10 = 0x4004B028, kPortcPcr11 = 0x4004B02C;
constexpr uint32_t kGpiocPdor = 0x400FF080, kGpiocPdir = 0x400FF090, kGpiocPddr = 0x400FF094;
constexpr uint32_t kScl1 = 1u << 10, kSda1 = 1u << 11;
constexpr uint32_t kPcrGpioPullUp = 0x103;  // MUX 1 (GPIO), pull enable, pull-up

inline void irq_off() { __asm__ volatile("cpsid i" ::: "memory"); }
inline void irq_on() { __asm__ volatile("cpsie i" ::: "memory"); }

void watchdog_start(uint32_t timeout_ms) {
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

// --- bit-banged I2C on Wire1's pins, for the first microseconds after a reset --------
// An open-drain line: released (input, pulled up) for 1, driven low for 0.
void line(uint32_t bit, bool high) {
  if (high) {
    reg32(kGpiocPddr) &= ~bit;
  } else {
    reg32(kGpiocPdor) &= ~bit;
    reg32(kGpiocPddr) |= bit;
  }
}
void pause() {
  for (volatile uint32_t i = 0; i < 60; i = i + 1) {  // ~10 us at the reset clock (~21 MHz): a slow, valid I2C
  }
}
bool bang_byte(uint8_t b) {
  for (uint8_t k = 0; k < 8; ++k) {
    line(kSda1, b & 0x80);
    b = static_cast<uint8_t>(b << 1);
    pause();
    line(kScl1, true);
    pause();
    line(kScl1, false);
  }
  line(kSda1, true);
  pause();
  line(kScl1, true);
  pause();
  const bool ack = !(reg32(kGpiocPdir) & kSda1);
  line(kScl1, false);
  return ack;
}
// The I2C general call "software reset" (0x00, 0x06): every PCA9685 on the bus
// returns to its power-up state, all outputs off. First clocks out a slave that
// holds SDA low (a transfer cut by the reset), then START, 0x00, 0x06, STOP.
void bang_pca_reset() {
  reg32(kSimScgc5) |= kPortClocks;
  reg32(kPortcPcr10) = kPcrGpioPullUp;
  reg32(kPortcPcr11) = kPcrGpioPullUp;
  line(kScl1, true);
  line(kSda1, true);
  pause();
  for (uint8_t k = 0; k < 9 && !(reg32(kGpiocPdir) & kSda1); ++k) {
    line(kScl1, false);
    pause();
    line(kScl1, true);
    pause();
  }
  line(kSda1, false);  // START
  pause();
  line(kScl1, false);
  if (bang_byte(0x00)) bang_byte(0x06);
  line(kSda1, false);  // STOP
  pause();
  line(kScl1, true);
  pause();
  line(kSda1, true);
}

constexpr uint8_t kPwmPins[kNativePwmPorts] = {3, 4, 5, 6, 9, 10, 25, 32};
constexpr uint8_t kAdcPins[kFirstAccPort - kFirstAdcPort] = {A0, A1, A2, A3, A4, A5, A6, A7, A8, A9, A10, A11};

constexpr uint8_t kPca = 0x40;    // PCA9685 on Wire1
constexpr uint8_t kMux = 0x70;    // I2C multiplexer on Wire, one channel per device port
constexpr uint8_t kAdxl = 0x53;   // ADXL345, SDO low
constexpr uint8_t kGeneralCall = 0x00, kSwReset = 0x06;

bool i2c_write(TwoWire& bus, uint8_t addr, const uint8_t* data, uint8_t n) {
  bus.beginTransmission(addr);
  for (uint8_t i = 0; i < n; ++i) bus.write(data[i]);
  return bus.endTransmission() == 0;
}

}  // namespace

}  // namespace sculptor

// Teensyduino calls this first thing after a reset, before its clocks, USB and
// ~300 ms of start-up delays: the PCA9685 would hold its last duty all that time.
// So: the output-enable line off, the PCA9685 reset to all-off over a bit-banged
// I2C, and the watchdog running (2 s, longer than the start-up; begin() sets 100 ms),
// so a bus that hangs in setup() resets the board instead of holding it there.
extern "C" void startup_early_hook(void) {
#ifdef SCULPTOR_PCA_OE_PIN
  sculptor::reg32(sculptor::kSimScgc5) |= sculptor::kPortClocks;
  *portConfigRegister(SCULPTOR_PCA_OE_PIN) = PORT_PCR_MUX(1);
  *portSetRegister(SCULPTOR_PCA_OE_PIN) = 1;
  *portModeRegister(SCULPTOR_PCA_OE_PIN) = 1;
#endif
  sculptor::bang_pca_reset();
  sculptor::watchdog_start(2000);
}

namespace sculptor {

void TeensyHal::begin() {
  for (uint8_t pin : kPwmPins) {
    pinMode(pin, OUTPUT);
    digitalWrite(pin, LOW);
  }
#ifdef SCULPTOR_PCA_OE_PIN
  pinMode(SCULPTOR_PCA_OE_PIN, OUTPUT);
  digitalWrite(SCULPTOR_PCA_OE_PIN, HIGH);  // outputs off until the PCA9685 is known to be all-off
#endif
  const uint8_t srs0 = reg8(kRcmSrs0), srs1 = reg8(kRcmSrs1);
  reset_cause_ = (srs0 & 0x20) ? kResetWatchdog : (srs1 & 0x04) ? kResetSoftware : (srs0 & 0x40) ? kResetPin : kResetPowerOn;
  analogWriteResolution(8);
  analogReadResolution(12);
  analogReadAveraging(32);
  random_ = micros() ^ static_cast<uint32_t>(analogRead(38)) << 16;  // the K20's temperature sensor: noisy low bits
  Serial.begin(115200);  // USB CDC: returns at once, host or not
  Wire.begin();
  Wire.setClock(400000);
  Wire1.begin();
  Wire1.setClock(400000);
  pca_ok_ = pca_init();
#ifdef SCULPTOR_PCA_OE_PIN
  if (pca_ok_) digitalWrite(SCULPTOR_PCA_OE_PIN, LOW);
#endif
}

bool TeensyHal::pca_init() {
  // Power-up state (all off), sleep, prescale for ~1.5 kHz PWM, wake with
  // auto-increment, totem-pole outputs, all off; then check that it is off.
  const uint8_t reset[] = {kSwReset}, sleep[] = {0x00, 0x10}, prescale[] = {0xFE, 3}, wake[] = {0x00, 0x20};
  const uint8_t mode2[] = {0x01, 0x04}, all_off[] = {0xFA, 0x00, 0x00, 0x00, 0x10};
  bool ok = i2c_write(Wire1, kGeneralCall, reset, 1) && i2c_write(Wire1, kPca, sleep, 2) &&
            i2c_write(Wire1, kPca, prescale, 2) && i2c_write(Wire1, kPca, wake, 2) && i2c_write(Wire1, kPca, mode2, 2) &&
            i2c_write(Wire1, kPca, all_off, 5);
  delayMicroseconds(500);  // oscillator start-up before RESTART
  const uint8_t restart[] = {0x00, 0xA0};
  ok = ok && i2c_write(Wire1, kPca, restart, 2);
  for (uint8_t ch = 0; ok && ch < kOutputPorts - kNativePwmPorts; ++ch) ok = pca_is_off(ch);
  return ok;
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

bool TeensyHal::write_output(uint8_t port, uint16_t value) {
  if (value > kMaxValue) value = 0;
  if (port < kNativePwmPorts) {
    analogWrite(kPwmPins[port], value >> 4);
    return true;
  }
  if (port >= kOutputPorts) return false;
  const uint8_t channel = static_cast<uint8_t>(port - kNativePwmPorts);
  // An "off" is read back: a lost one would leave a wire powered.
  return pca_write(channel, value) && (value != 0 || pca_is_off(channel));
}

bool TeensyHal::outputs_enable(bool on) {
#ifdef SCULPTOR_PCA_OE_PIN
  digitalWrite(SCULPTOR_PCA_OE_PIN, on ? LOW : HIGH);
  return true;
#else
  (void)on;
  return false;
#endif
}

uint32_t TeensyHal::enable_covers() {
#ifdef SCULPTOR_PCA_OE_PIN
  return kPca9685Ports;
#else
  return 0;
#endif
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

bool TeensyHal::pca_is_off(uint8_t channel) {
  Wire1.beginTransmission(kPca);
  Wire1.write(static_cast<uint8_t>(0x09 + 4 * channel));  // LEDn_OFF_H
  if (Wire1.endTransmission(0) != 0 || Wire1.requestFrom(static_cast<int>(kPca), 1) != 1) return false;
  return (Wire1.read() & 0x10) != 0;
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

void TeensyHal::watchdog_begin(uint32_t timeout_ms) { watchdog_start(timeout_ms); }

void TeensyHal::watchdog_feed() {
  const uint32_t now = ::millis();
  if (now == fed_ms_) return;  // once per ms is plenty against a 100 ms timeout
  fed_ms_ = now;
  irq_off();
  reg16(kWdogRefresh) = 0xA602;
  reg16(kWdogRefresh) = 0xB480;
  irq_on();
}

Layout TeensyHal::default_layout() {
  Layout l = kSafeLayout;
  l.free_mask = SCULPTOR_FREE_PORTS;
  return l;
}

uint32_t TeensyHal::random32() {
  random_ ^= micros();  // when the host asks varies from run to run
  random_ ^= random_ << 13;
  random_ ^= random_ >> 17;
  random_ ^= random_ << 5;
  return random_;
}

uint8_t TeensyHal::storage_read(size_t addr) { return eeprom_read_byte(reinterpret_cast<const uint8_t*>(addr)); }

void TeensyHal::storage_write(size_t addr, uint8_t value) {
  eeprom_write_byte(reinterpret_cast<uint8_t*>(addr), value);  // skips bytes that already hold value
}

uint16_t TeensyHal::capabilities() {
  uint16_t caps = kCapNativePwm | kCapAdxl345 | kCapWatchdog | kCapSmaLimits;
  if (pca_ok_) caps |= kCapPca9685;
#ifdef SCULPTOR_PCA_OE_PIN
  caps |= kCapOutputEnable;
#endif
  return caps;
}

}  // namespace sculptor
