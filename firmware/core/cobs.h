// Canonical COBS byte stuffing: encoded data holds no zero, so 0x00 can delimit frames.
#pragma once
#include <stddef.h>
#include <stdint.h>

namespace sculptor {

// Encodes n bytes into out (capacity at least n + (n + 253) / 254 + 1); returns the length.
size_t cobs_encode(const uint8_t* in, size_t n, uint8_t* out);

// Decodes n bytes into out (capacity cap). Returns false on invalid COBS or overflow.
bool cobs_decode(const uint8_t* in, size_t n, uint8_t* out, size_t cap, size_t* out_n);

}  // namespace sculptor
