#include "cobs.h"

namespace sculptor {

size_t cobs_encode(const uint8_t* in, size_t n, uint8_t* out) {
  size_t o = 0, code_at = 0;
  uint8_t code = 1;
  bool ended_full = false;
  out[o++] = 0;  // placeholder for the first code byte
  for (size_t i = 0; i < n; ++i) {
    ended_full = false;
    if (in[i] == 0) {
      out[code_at] = code;
      code_at = o++;
      code = 1;
      continue;
    }
    out[o++] = in[i];
    if (++code == 0xFF) {
      out[code_at] = code;
      code_at = o++;
      code = 1;
      ended_full = true;
    }
  }
  if (ended_full) return o - 1;  // no empty block after a full one at the end
  out[code_at] = code;
  return o;
}

bool cobs_decode(const uint8_t* in, size_t n, uint8_t* out, size_t cap, size_t* out_n) {
  size_t i = 0, o = 0;
  while (i < n) {
    const uint8_t code = in[i];
    const size_t end = i + code;
    if (code == 0 || end > n) return false;
    for (size_t j = i + 1; j < end; ++j) {
      if (in[j] == 0 || o >= cap) return false;
      out[o++] = in[j];
    }
    i = end;
    if (code < 0xFF && i < n) {
      if (o >= cap) return false;
      out[o++] = 0;
    }
  }
  *out_n = o;
  return true;
}

}  // namespace sculptor
