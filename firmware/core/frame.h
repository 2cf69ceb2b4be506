// Frame envelope: encoding, and a streaming decoder that checks every segment
// between 0x00 delimiters in the order of docs/protocol.md ("Frames").
#pragma once
#include <stddef.h>
#include <stdint.h>

#include "protocol.h"

namespace sculptor {

// Reasons a segment is rejected, numbered as ERROR bad_frame's detail (1-4).
enum class Reject : uint8_t { kNone = 0, kOversize, kCobs, kLength, kCrc, kUnknownType, kVersion, kPayload };

const char* reject_name(Reject r);

struct Frame {
  uint8_t version;
  uint8_t type;
  uint16_t seq;
  uint32_t session;  // the host's connection nonce; a reply carries its request's
  const uint8_t* payload;
  uint16_t length;
};

struct DecoderStats {
  uint32_t ok, oversize, cobs, length, crc, unknown_type, version;
  uint32_t rejected() const { return oversize + cobs + length + crc + unknown_type + version; }
};

class FrameDecoder {
 public:
  enum Result : uint8_t { kNothing, kFrame, kRejected };

  // Feeds one byte. kFrame: frame() holds a frame that passed checks 1-7;
  // kRejected: reject() says why (for kUnknownType and kVersion, frame()
  // still holds the CRC-checked header so the sender can be told).
  Result push(uint8_t byte);
  const Frame& frame() const { return frame_; }
  Reject reject() const { return reject_; }
  // The caller found the last frame's payload does not fit its type (check 8).
  void reject_payload() {
    --stats.ok;
    ++stats.length;
    reject_ = Reject::kPayload;
  }
  DecoderStats stats{};

 private:
  Result finish();
  Result fail(Reject r);
  uint8_t seg_[kMaxEncoded];
  uint8_t body_[kMaxEncoded];
  size_t n_ = 0;
  bool overflow_ = false;
  Frame frame_{};
  Reject reject_ = Reject::kNone;
};

// Writes COBS(header + payload + crc) and the 0x00 delimiter to out, which
// must hold kMaxEncoded + 1 bytes. Returns the length, 0 if payload is too long.
size_t encode_frame(uint8_t type, uint16_t seq, uint32_t session, const uint8_t* payload, size_t n, uint8_t* out,
                    uint8_t version = kProtocolVersion);

}  // namespace sculptor
