#include "sma_limiter.h"

namespace sculptor {

namespace {

uint32_t sat_add(uint32_t a, uint32_t b) { return a > UINT32_MAX - b ? UINT32_MAX : a + b; }
uint32_t sat32(uint64_t v) { return v > UINT32_MAX ? UINT32_MAX : static_cast<uint32_t>(v); }

// ceil(a x num / den) without overflow, saturated at 2^32 - 1: exact while num
// and den are below 2^32 (as for every ceiling a layout may set); above, num is
// rounded up and den down first, so the result can only be larger.
uint32_t scale_up(uint32_t a, uint64_t num, uint64_t den) {
  while (num > UINT32_MAX || den > UINT32_MAX) {
    num = (num + 1) >> 1;
    den = den > 1 ? den >> 1 : 1;
  }
  const uint64_t q = a / den, r = a % den;  // a x num / den = q x num + r x num / den, each within 64 bits
  return sat32(q * num + (r * num + den - 1) / den);
}

}  // namespace

void SmaLimiter::reset(const SmaLimits& limits, uint32_t now, uint32_t hold_ms) {
  lim_ = limits;
  span_ = (limits.window_ms + kWindowBuckets - 1) / kWindowBuckets;
  if (span_ == 0) span_ = 1;
  last_ = now;
  driven_ = peak_ = 0;
  episode_ = 0;
  owed_ = hold_ms;
  rested_ = 0;
  owed_cool_ = 0;  // a hold, not the rest of an on-period: no cool-down ratio rescales it
  for (uint32_t& s : slot_) s = 0;
  window_ = age_ = 0;
  current_ = 0;
  limited_ = false;
}

void SmaLimiter::set_limits(const SmaLimits& limits) {
  lim_.max_on_ms = limits.max_on_ms;
  lim_.min_cool_ms = limits.min_cool_ms;
  lim_.duty_permille = limits.duty_permille;
  // The rest owed since the last cut was counted for its heat at owed_cool_ per
  // owed_on_; a wire now said to need more rest per on-time owes that much more.
  const uint64_t now_per = uint64_t{limits.min_cool_ms} * owed_on_, was_per = uint64_t{owed_cool_} * limits.max_on_ms;
  if (owed_cool_ != 0 && now_per > was_per) {
    owed_ = scale_up(owed_, now_per, was_per);
    owed_on_ = limits.max_on_ms;
    owed_cool_ = limits.min_cool_ms;
  }
}

uint32_t SmaLimiter::cool_for(uint32_t heat) const {
  return scale_up(heat, lim_.min_cool_ms, uint64_t{lim_.max_on_ms} * kFullValue);
}

void SmaLimiter::owe(uint32_t ms) {
  if (ms <= cool_left()) return;  // an older rest is longer: it stands
  owed_ = ms;
  rested_ = 0;
  owed_on_ = lim_.max_on_ms;
  owed_cool_ = lim_.min_cool_ms;
}

void SmaLimiter::rotate(uint32_t dt) {
  // The window covers 16 completed spans and the running one: never less than
  // window_ms, so its sum bounds the heat of the last window_ms from above.
  age_ += dt;
  const uint32_t turns = age_ / span_;
  age_ %= span_;
  if (turns >= kSlots) {
    for (uint32_t& s : slot_) s = 0;
    window_ = 0;
    current_ = static_cast<uint8_t>((current_ + turns) % kSlots);
  } else {
    for (uint32_t k = 0; k < turns; ++k) {
      current_ = static_cast<uint8_t>((current_ + 1) % kSlots);
      window_ -= slot_[current_];
      slot_[current_] = 0;
    }
  }
}

void SmaLimiter::charge(uint32_t heat) {
  slot_[current_] = sat_add(slot_[current_], heat);
  window_ = sat_add(window_, heat);
  episode_ = sat_add(episode_, heat);
}

uint16_t SmaLimiter::decide(uint16_t requested, uint32_t now) {
  uint32_t dt = now - last_;  // wrap-safe: a difference of two readings
  last_ = now;
  if (dt > kMaxStepMs) dt = kMaxStepMs;
  rotate(dt);
  if (dt > 0) {
    // The milliseconds since the last step, the current one included, at the
    // value driven meanwhile (all heat goes to the running span: counted longest).
    charge(static_cast<uint32_t>(driven_) * dt);
    peak_ = driven_;
    if (driven_ == 0) rested_ = sat_add(rested_, dt);
  }
  // What driving `requested` until the next step adds, if that step is as far
  // off as this one was (at least 1 ms): a limit is never overrun by a step.
  const uint32_t raise = requested > peak_ ? requested - peak_ : 0;
  const uint32_t next = raise + static_cast<uint32_t>(requested) * (dt > 0 ? dt : 1);
  const uint32_t max_episode = lim_.max_on_ms * kFullValue;
  const uint32_t max_window =
      static_cast<uint32_t>(static_cast<uint64_t>(lim_.duty_permille) * lim_.window_ms * kFullValue / 1000);
  uint16_t allowed = 0;
  if (requested > 0 && cool_left() == 0 && sat_add(episode_, next) <= max_episode &&
      sat_add(window_, next) <= max_window) {
    allowed = requested;
  }
  const bool limited = allowed < requested;
  if (limited && !limited_) ++hits_;
  limited_ = limited;
  return allowed;
}

void SmaLimiter::settle(uint16_t level) {
  if (level > peak_) {  // the current millisecond at its highest value
    charge(level - peak_);
    peak_ = level;
  }
  if (driven_ > 0 && level == 0) {
    // The on-period ends within this millisecond (it was charged for it); the
    // rest it owes for its heat counts from the next one.
    owe(sat_add(cool_for(episode_), 1));
    episode_ = 0;
  }
  driven_ = level;
}

}  // namespace sculptor
