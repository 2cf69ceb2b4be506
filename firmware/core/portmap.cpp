#include "portmap.h"

namespace sculptor {

PortDesc port_desc(uint8_t port) {
  constexpr uint8_t out = 1 << kLed | 1 << kSma | 1 << kMotor;
  if (port < kNativePwmPorts) return {out, 8};
  if (port < kOutputPorts) return {out, 12};
  if (port < kFirstAccPort) return {1 << kIr | 1 << kAls, 0};
  if (port < kPortCount) return {1 << kAcc, 0};
  return {0, 0};
}

}  // namespace sculptor
