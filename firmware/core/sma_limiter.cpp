#include "sma_limiter.h"

#include "protocol.h"

namespace sculptor {

namespace {
// Wrap-safe "a is before b" on the 32-bit millisecond clock.
bool before(uint32_t a, uint32_t b) { return static_cast<int32_t>(a - b) < 0; }
}  // namespace

void SmaLimiter::configure(const SmaLimits& limits, uint32_t now) {
  if (lim_.max_on_ms == 0) last_ = bucket_start_ = cool_until_ = now;
  lim_ = limits;
}

void SmaLimiter::account(uint32_t now) {
  const uint32_t dt = now - last_;
  last_ = now;
  const uint32_t span = lim_.window_ms / kBuckets;
  for (uint8_t k = 0; k <= kBuckets && now - bucket_start_ >= span; ++k) {
    current_ = static_cast<uint8_t>((current_ + 1) % kBuckets);
    window_ -= bucket_[current_];
    bucket_[current_] = 0;
    bucket_start_ += span;
  }
  if (now - bucket_start_ >= span) bucket_start_ = now;  // clock jumped past the whole window
  const uint32_t units = static_cast<uint32_t>(driven_) * dt;
  episode_ += units;
  bucket_[current_] += units;
  window_ += units;
}

uint16_t SmaLimiter::step(uint16_t requested, uint32_t now) {
  if (lim_.max_on_ms == 0 || lim_.window_ms < kBuckets) return 0;  // never configured: stay safe
  account(now);
  const uint32_t full = kMaxValue;
  const uint32_t max_episode = lim_.max_on_ms * full;
  const uint32_t max_window = lim_.duty_permille * lim_.window_ms / 1000 * full;
  uint16_t allowed = requested;
  if (driven_ > 0 && (requested == 0 || episode_ >= max_episode || window_ >= max_window)) {
    // the on-period ends: cool for min_cool scaled by the heat it put in
    const uint32_t heat = episode_ < max_episode ? episode_ : max_episode;
    cool_until_ = now + static_cast<uint32_t>(static_cast<uint64_t>(lim_.min_cool_ms) * heat / max_episode);
    episode_ = 0;
    allowed = 0;
  }
  if (driven_ == 0 && (before(now, cool_until_) || window_ >= max_window)) allowed = 0;
  const bool limited = allowed < requested;
  if (limited && !limited_) ++hits_;
  limited_ = limited;
  driven_ = allowed;
  return allowed;
}

}  // namespace sculptor
