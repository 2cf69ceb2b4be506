// The Control Module's ports (docs/protocol.md, "Device kinds and ports"):
// 24 PWM outputs, 12 ADC inputs, 6 accelerometers. Both HALs implement it.
#pragma once
#include <stdint.h>

#include "protocol.h"

namespace sculptor {

constexpr uint8_t kNativePwmPorts = 8;   // ports 0-7: Teensy PWM pins, 8-bit
constexpr uint8_t kOutputPorts = 24;     // ports 8-23: PCA9685 channels 0-15, 12-bit
constexpr uint8_t kFirstAdcPort = 24;    // ports 24-35: A0-A11
constexpr uint8_t kFirstAccPort = 36;    // ports 36-41: ADXL345 on mux channels 0-5
constexpr uint8_t kPortCount = 42;
constexpr uint8_t kMaxInputWords = 12 + 6 * 3;
// The output ports behind the PCA9685 (8-23): the ones its output-enable line switches.
constexpr uint32_t kPca9685Ports = ((uint32_t{1} << kOutputPorts) - 1) & ~((uint32_t{1} << kNativePwmPorts) - 1);

struct PortDesc {
  uint8_t kinds;  // bit k: kind k may sit here
  uint8_t bits;   // output resolution, 0 for inputs
};

PortDesc port_desc(uint8_t port);

inline bool port_supports(uint8_t port, uint8_t kind) {
  return port < kPortCount && kind < kKindCount && (port_desc(port).kinds >> kind & 1);
}

}  // namespace sculptor
