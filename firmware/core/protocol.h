// Constants of the sculptor board protocol, version 2 (docs/protocol.md).
// Mirrors sculptor/backends/teensy/protocol.py; tests/vectors/ pins both.
#pragma once
#include <stddef.h>
#include <stdint.h>

namespace sculptor {

constexpr uint8_t kProtocolVersion = 2;
constexpr uint8_t kFirmwareMajor = 2, kFirmwareMinor = 0, kFirmwarePatch = 0;

constexpr size_t kHeaderSize = 10;  // version, type, seq u16, session u32, length u16
constexpr size_t kCrcSize = 4;     // CRC-32 (IEEE 802.3, as zlib.crc32)
constexpr size_t kMaxBody = 512;
constexpr size_t kMaxPayload = kMaxBody - kHeaderSize - kCrcSize;
constexpr size_t kMaxEncoded = kMaxBody + (kMaxBody + 253) / 254;
constexpr uint16_t kUnsolicitedSeq = 0xFFFF;
constexpr uint16_t kMaxValue = 4095;
constexpr size_t kMaxBoardId = 32;

enum MsgType : uint8_t {
  kIdentifyReq = 0x01,
  kIdentify = 0x81,
  kConfigure = 0x02,
  kConfigureAck = 0x82,
  kWrite = 0x03,
  kInputs = 0x83,
  kHeartbeat = 0x04,
  kHeartbeatAck = 0x84,
  kCountersReq = 0x05,
  kCountersReset = 0x06,
  kCounters = 0x85,
  kLayoutReq = 0x07,
  kLayout = 0x87,
  kLayoutSet = 0x08,
  kError = 0xE0,
};

bool known_type(uint8_t type);
bool version_free(uint8_t type);

enum Kind : uint8_t { kNone = 0, kLed, kSma, kMotor, kIr, kAls, kAcc, kKindCount };

inline bool is_output(uint8_t kind) { return kind == kLed || kind == kSma || kind == kMotor; }
inline uint8_t input_words(uint8_t kind) { return kind == kAcc ? 3 : (kind == kIr || kind == kAls) ? 1 : 0; }

enum Capability : uint16_t {
  kCapNativePwm = 1 << 0,
  kCapPca9685 = 1 << 1,
  kCapAdxl345 = 1 << 2,
  kCapWatchdog = 1 << 3,
  kCapSimulated = 1 << 4,
  kCapSmaLimits = 1 << 5,
  kCapOutputEnable = 1 << 6,  // the outputs can be switched off at once in hardware (PCA9685 OE wired)
};

enum ResetCause : uint8_t { kResetPowerOn = 0, kResetPin, kResetWatchdog, kResetSoftware };

enum InputFlag : uint8_t { kFlagLimited = 1, kFlagTimedOut = 2, kFlagSensorFault = 4, kFlagOutputFault = 8 };

enum BoardState : uint8_t { kStateUnconfigured = 0, kStateRunning, kStateSafe };

enum ErrorCode : uint8_t {
  kErrBadFrame = 1,
  kErrUnknownType,
  kErrVersionMismatch,
  kErrNotConfigured,
  kErrConfigInvalid,
  kErrWriteCount,
  kErrValueRange,
  kErrHostTimeout,
  kErrBadPayload,
  kErrStaleSession,    // a request of a session that is not the board's current one
  kErrBadChallenge,    // a CONFIGURE that does not answer the board's latest IDENTIFY
  kErrSessionRunning,  // LAYOUT_SET while a session drives the outputs
};

// Defaults and the board's own accepted ranges (docs/protocol.md, CONFIGURE).
struct Range {
  uint32_t lo, hi, fallback;
};
constexpr Range kHostTimeoutMs{10, 5000, 200};
constexpr Range kSamplePeriodMs{1, 1000, 1};
constexpr uint32_t kWatchdogMs = 100;

}  // namespace sculptor
