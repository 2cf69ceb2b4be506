// CRC-16/CCITT-FALSE: poly 0x1021, init 0xFFFF, no reflection, xorout 0 (check 0x29B1).
#pragma once
#include <stddef.h>
#include <stdint.h>

namespace sculptor {
uint16_t crc16(const uint8_t* data, size_t n, uint16_t crc = 0xFFFF);
}
