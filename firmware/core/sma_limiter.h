// Safety limits of one limited output port (one that may carry an SMA wire),
// enforced on the board whatever the host sends (docs/firmware.md, "SMA limits").
// On-time is counted in full-power-equivalent units (value x ms), so heat, not
// just time, is bounded. Every millisecond of the clock an output touches is
// charged at the highest value it had in it, so pulses shorter than the
// clock's tick count in full; an on-period's rest counts the whole
// milliseconds after the one it ended in. Every quantity is a count-down or a
// difference of two clock readings, so the limits hold for any uptime, across
// the 2^31 and 2^32 ms wraps of the board clock. sculptor/safety/limiter.py is
// its twin for the simulator (same arithmetic for outputs whose writes always
// land, checked on shared replays by fw-limiter).
#pragma once
#include <stdint.h>

#include "ceilings.h"

namespace sculptor {

struct SmaLimits {
  uint32_t max_on_ms, min_cool_ms, duty_permille, window_ms;
};

class SmaLimiter {
 public:
  static constexpr uint8_t kSlots = kWindowBuckets + 1;  // 16 completed spans and the running one
  static constexpr uint32_t kMaxStepMs = 65535;          // a longer gap exceeds every budget anyway

  // Starts afresh (a reset, or a port that just became limited): off, held off
  // for hold_ms, an empty duty window of limits.window_ms.
  void reset(const SmaLimits& limits, uint32_t now, uint32_t hold_ms);
  // New on-time, cool-down and duty limits (same window). The wire keeps its
  // heat, and the rest it still owes never shrinks: a longer cool-down per
  // on-time rescales the rest owed since the last cut to the new ratio.
  void set_limits(const SmaLimits& limits);
  // The value the output may be driven at from now until the next step; then
  // settle() with the level the output really has.
  uint16_t decide(uint16_t requested, uint32_t now);
  // The level the output holds after the write of decide()'s value: that value,
  // or the old level when the write failed. The on-period ends, and its rest
  // begins to count, only once the output is really off.
  void settle(uint16_t level);
  // decide() and settle() for an output whose writes always land.
  uint16_t step(uint16_t requested, uint32_t now) {
    const uint16_t allowed = decide(requested, now);
    settle(allowed);
    return allowed;
  }
  // True while a limit holds the output below the request.
  bool limited() const { return limited_; }
  // Number of times a limit started cutting or blocking a request.
  uint32_t hits() const { return hits_; }
  // Milliseconds of cool-down left before the port may be driven again.
  uint32_t cool_left() const { return owed_ > rested_ ? owed_ - rested_ : 0; }

 private:
  void rotate(uint32_t dt);
  void charge(uint32_t heat);
  uint32_t cool_for(uint32_t heat) const;
  void owe(uint32_t ms);
  SmaLimits lim_{kDefaultMaxOnMs, kDefaultMinCoolMs, kDefaultDutyPermille, kDefaultWindowMs};
  uint32_t span_ = 1;            // ms per window slot
  uint32_t last_ = 0;            // clock at the previous step
  uint16_t driven_ = 0;          // value driven since the previous step
  uint16_t peak_ = 0;            // the highest value charged for the running millisecond
  uint32_t episode_ = 0;         // value x ms of the running on-period
  uint32_t owed_ = 0;            // ms of rest the last cut (or hold) owes
  uint32_t rested_ = 0;          // ms rested since then (counts only while off)
  uint32_t owed_on_ = 1, owed_cool_ = 0;  // the cool-down ratio owed_ was counted at
  uint32_t slot_[kSlots] = {};   // value x ms per span, slot_[current_] the running one
  uint32_t window_ = 0;          // sum of slot_, never less than the heat of the last window_ms
  uint32_t age_ = 0;             // ms since the running span began
  uint8_t current_ = 0;
  bool limited_ = false;
  uint32_t hits_ = 0;
};

}  // namespace sculptor
