#include "frame.h"

#include "cobs.h"
#include "crc16.h"

namespace sculptor {

bool known_type(uint8_t t) {
  switch (t) {
    case kIdentifyReq: case kIdentify: case kConfigure: case kConfigureAck: case kWrite: case kInputs:
    case kHeartbeat: case kHeartbeatAck: case kCountersReq: case kCountersReset: case kCounters: case kError:
      return true;
    default:
      return false;
  }
}

bool version_free(uint8_t t) { return t == kIdentifyReq || t == kIdentify || t == kError; }

const char* reject_name(Reject r) {
  static const char* const names[] = {"none", "oversize", "cobs", "length", "crc", "unknown_type", "version", "length"};
  return names[static_cast<uint8_t>(r)];
}

FrameDecoder::Result FrameDecoder::push(uint8_t byte) {
  if (byte == 0) return finish();
  if (overflow_) return kNothing;
  if (n_ == sizeof seg_) {
    overflow_ = true;
    n_ = 0;
    return kNothing;
  }
  seg_[n_++] = byte;
  return kNothing;
}

FrameDecoder::Result FrameDecoder::fail(Reject r) {
  reject_ = r;
  switch (r) {
    case Reject::kOversize: ++stats.oversize; break;
    case Reject::kCobs: ++stats.cobs; break;
    case Reject::kCrc: ++stats.crc; break;
    case Reject::kUnknownType: ++stats.unknown_type; break;
    case Reject::kVersion: ++stats.version; break;
    default: ++stats.length; break;
  }
  return kRejected;
}

FrameDecoder::Result FrameDecoder::finish() {
  const size_t n = n_;
  const bool overflow = overflow_;
  n_ = 0;
  overflow_ = false;
  if (overflow) return fail(Reject::kOversize);
  if (n == 0) return kNothing;
  size_t len = 0;
  if (!cobs_decode(seg_, n, body_, sizeof body_, &len)) return fail(Reject::kCobs);
  if (len < kHeaderSize + kCrcSize) return fail(Reject::kLength);
  const uint16_t crc = static_cast<uint16_t>(body_[len - 2] | body_[len - 1] << 8);
  if (crc != crc16(body_, len - kCrcSize)) return fail(Reject::kCrc);
  frame_.version = body_[0];
  frame_.type = body_[1];
  frame_.seq = static_cast<uint16_t>(body_[2] | body_[3] << 8);
  frame_.length = static_cast<uint16_t>(body_[4] | body_[5] << 8);
  frame_.payload = body_ + kHeaderSize;
  if (frame_.length != len - kHeaderSize - kCrcSize) return fail(Reject::kLength);
  if (!known_type(frame_.type)) return fail(Reject::kUnknownType);
  if (frame_.version != kProtocolVersion && !version_free(frame_.type)) return fail(Reject::kVersion);
  reject_ = Reject::kNone;
  ++stats.ok;
  return kFrame;
}

size_t encode_frame(uint8_t type, uint16_t seq, const uint8_t* payload, size_t n, uint8_t* out, uint8_t version) {
  if (n > kMaxPayload) return 0;
  uint8_t body[kMaxBody];
  body[0] = version;
  body[1] = type;
  body[2] = static_cast<uint8_t>(seq);
  body[3] = static_cast<uint8_t>(seq >> 8);
  body[4] = static_cast<uint8_t>(n);
  body[5] = static_cast<uint8_t>(n >> 8);
  for (size_t i = 0; i < n; ++i) body[kHeaderSize + i] = payload[i];
  const uint16_t crc = crc16(body, kHeaderSize + n);
  body[kHeaderSize + n] = static_cast<uint8_t>(crc);
  body[kHeaderSize + n + 1] = static_cast<uint8_t>(crc >> 8);
  const size_t m = cobs_encode(body, kHeaderSize + n + kCrcSize, out);
  out[m] = 0;
  return m + 1;
}

}  // namespace sculptor
