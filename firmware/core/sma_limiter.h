// Safety limits of one SMA output, enforced on the board whatever the host
// sends (docs/protocol.md, "Safety on the board"). On-time is counted in
// full-power-equivalent units (value x ms), so heat, not just time, is bounded.
#pragma once
#include <stdint.h>

namespace sculptor {

struct SmaLimits {
  uint32_t max_on_ms, min_cool_ms, duty_permille, window_ms;
};

class SmaLimiter {
 public:
  static constexpr uint8_t kBuckets = 16;

  // Sets the limits. The first call starts the clocks; later calls keep the
  // wire's heat and cool-down, so re-configuring cannot reset a hot wire.
  void configure(const SmaLimits& limits, uint32_t now);
  // The value the output may be driven at now, given the host's request.
  uint16_t step(uint16_t requested, uint32_t now);
  // True while a limit holds the output below the request.
  bool limited() const { return limited_; }
  // Number of times a limit started cutting or blocking a request.
  uint32_t hits() const { return hits_; }

 private:
  void account(uint32_t now);
  SmaLimits lim_{};
  uint32_t last_ = 0;
  uint16_t driven_ = 0;
  uint32_t episode_ = 0;        // value x ms in the current on-period
  uint32_t cool_until_ = 0;
  uint32_t bucket_[kBuckets] = {};
  uint32_t window_ = 0;         // value x ms over the last window
  uint32_t bucket_start_ = 0;
  uint8_t current_ = 0;
  bool limited_ = false;
  uint32_t hits_ = 0;
};

}  // namespace sculptor
