// Writes an image to the HAL's non-volatile storage one byte per main-loop
// pass: an EEPROM byte can take milliseconds, and the loop must keep feeding
// the watchdog and enforcing the limits meanwhile. Used by the wear counters
// and the layout.
#pragma once
#include <stddef.h>
#include <stdint.h>

#include "hal.h"

namespace sculptor {

class SlotWriter {
 public:
  // Queues image[0..n) for address base (replacing a write still running). The
  // image must stay unchanged until done.
  void start(const uint8_t* image, size_t n, size_t base) {
    image_ = image;
    n_ = n;
    base_ = base;
    pos_ = 0;
  }
  // Writes at most one byte; true when this call wrote the last one.
  bool poll(Hal& hal) {
    if (pos_ >= n_) return false;
    hal.storage_write(base_ + pos_, image_[pos_]);
    return ++pos_ == n_;
  }
  bool busy() const { return pos_ < n_; }

 private:
  const uint8_t* image_ = nullptr;
  size_t n_ = 0, base_ = 0, pos_ = 0;
};

}  // namespace sculptor
