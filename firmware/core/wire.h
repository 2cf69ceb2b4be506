// Bounds-checked little-endian cursors over one payload: a short read or a
// full buffer sets ok = false instead of touching memory out of range.
#pragma once
#include <stddef.h>
#include <stdint.h>

namespace sculptor {

class Reader {
 public:
  Reader(const uint8_t* p, size_t n) : p_(p), n_(n) {}
  uint8_t u8() { return have(1) ? p_[pos_++] : 0; }
  uint16_t u16() {
    if (!have(2)) return 0;
    pos_ += 2;
    return static_cast<uint16_t>(p_[pos_ - 2] | p_[pos_ - 1] << 8);
  }
  uint32_t u32() {
    const uint32_t lo = u16();
    return lo | static_cast<uint32_t>(u16()) << 16;
  }
  const uint8_t* bytes(size_t k) {
    if (!have(k)) return nullptr;
    pos_ += k;
    return p_ + pos_ - k;
  }
  bool ok() const { return ok_; }
  bool done() const { return ok_ && pos_ == n_; }

 private:
  bool have(size_t k) {
    if (ok_ && n_ - pos_ >= k) return true;
    ok_ = false;
    return false;
  }
  const uint8_t* p_;
  size_t n_;
  size_t pos_ = 0;
  bool ok_ = true;
};

class Writer {
 public:
  Writer(uint8_t* p, size_t cap) : p_(p), cap_(cap) {}
  void u8(uint8_t v) {
    if (have(1)) p_[pos_++] = v;
  }
  void u16(uint16_t v) {
    u8(static_cast<uint8_t>(v));
    u8(static_cast<uint8_t>(v >> 8));
  }
  void u32(uint32_t v) {
    u16(static_cast<uint16_t>(v));
    u16(static_cast<uint16_t>(v >> 16));
  }
  void bytes(const uint8_t* b, size_t k) {
    for (size_t i = 0; i < k; ++i) u8(b[i]);
  }
  // Length written, or 0 if the buffer was too small.
  size_t size() const { return ok_ ? pos_ : 0; }

 private:
  bool have(size_t k) {
    if (ok_ && cap_ - pos_ >= k) return true;
    ok_ = false;
    return false;
  }
  uint8_t* p_;
  size_t cap_;
  size_t pos_ = 0;
  bool ok_ = true;
};

}  // namespace sculptor
