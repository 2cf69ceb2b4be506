#include "frame.h"

#include "cobs.h"
#include "crc32.h"
#include "wire.h"

namespace sculptor {

bool known_type(uint8_t t) {
  switch (t) {
    case kIdentifyReq: case kIdentify: case kConfigure: case kConfigureAck: case kWrite: case kInputs:
    case kHeartbeat: case kHeartbeatAck: case kCountersReq: case kCountersReset: case kCounters:
    case kLayoutReq: case kLayout: case kLayoutSet: case kError:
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
  Reader crc(body_ + len - kCrcSize, kCrcSize);
  if (crc.u32() != crc32(body_, len - kCrcSize)) return fail(Reject::kCrc);
  Reader head(body_, kHeaderSize);
  frame_.version = head.u8();
  frame_.type = head.u8();
  frame_.seq = head.u16();
  frame_.session = head.u32();
  frame_.length = head.u16();
  frame_.payload = body_ + kHeaderSize;
  if (frame_.length != len - kHeaderSize - kCrcSize) return fail(Reject::kLength);
  if (!known_type(frame_.type)) return fail(Reject::kUnknownType);
  if (frame_.version != kProtocolVersion && !version_free(frame_.type)) return fail(Reject::kVersion);
  reject_ = Reject::kNone;
  ++stats.ok;
  return kFrame;
}

size_t encode_frame(uint8_t type, uint16_t seq, uint32_t session, const uint8_t* payload, size_t n, uint8_t* out,
                    uint8_t version) {
  if (n > kMaxPayload) return 0;
  uint8_t body[kMaxBody];
  Writer w(body, sizeof body);
  w.u8(version);
  w.u8(type);
  w.u16(seq);
  w.u32(session);
  w.u16(static_cast<uint16_t>(n));
  w.bytes(payload, n);
  w.u32(crc32(body, kHeaderSize + n));
  const size_t m = cobs_encode(body, kHeaderSize + n + kCrcSize, out);
  out[m] = 0;
  return m + 1;
}

}  // namespace sculptor
