// CRC-32 (IEEE 802.3: reflected polynomial 0xEDB88320, init and final XOR
// 0xFFFFFFFF), the frame check of protocol version 2; Python's zlib.crc32
// computes the same. Check value: crc32("123456789") == 0xCBF43926.
#pragma once
#include <stddef.h>
#include <stdint.h>

namespace sculptor {

uint32_t crc32(const uint8_t* data, size_t n);

}  // namespace sculptor
