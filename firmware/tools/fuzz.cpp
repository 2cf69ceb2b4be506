// Fuzz driver for the frame parser and the protocol core (built with
// ASan/UBSan by `make tools`). Streams random bytes, valid frames and mutated
// frames through a FrameDecoder and through a Board on an in-memory HAL, and
// checks: every non-empty segment is accepted or rejected exactly once, a
// body with flipped bits is always rejected, the board only ever emits valid
// frames and never drives an output out of range. Valid frames use the
// board's latest challenge and a few session numbers now and then, so the
// session, configure and layout paths are reached too.
// Usage: fw-fuzz SEED ITERATIONS
#include <stdio.h>
#include <stdlib.h>

#include <vector>

#include "../core/board.h"
#include "../core/cobs.h"
#include "memory_hal.h"

using namespace sculptor;

namespace {

using Bytes = std::vector<uint8_t>;

Rng rng(1);
uint32_t challenge = 0;  // the latest one the board handed out
uint32_t sent = 0;
FrameDecoder replies;

uint32_t rnd() { return rng.next(); }
uint32_t rnd(uint32_t n) { return rng.below(n); }

void on_reply(const uint8_t* buf, size_t n) {
  for (size_t i = 0; i < n; ++i) {
    const FrameDecoder::Result r = replies.push(buf[i]);
    if (r == FrameDecoder::kRejected) tool_fail("the board sent a bad frame");
    if (r != FrameDecoder::kFrame) continue;
    ++sent;
    const Frame& f = replies.frame();
    if (f.type == kIdentify) {
      static Identify id;
      Reader rd(f.payload, f.length);
      if (!parse(rd, id)) tool_fail("the board sent an identify that does not parse");
      challenge = id.challenge;
    }
  }
}

Bytes random_payload(uint8_t type) {
  uint8_t buf[kMaxPayload];
  Writer w(buf, sizeof buf);
  if (type == kConfigure) {
    static Configure c;
    c.challenge = rnd(3) ? challenge : rnd();
    c.host_timeout_ms = static_cast<uint16_t>(rnd(6000));
    c.sample_period_ms = static_cast<uint16_t>(rnd(3));
    c.n = static_cast<uint8_t>(rnd(6));
    for (uint8_t i = 0; i < c.n; ++i) {
      const uint8_t kind = static_cast<uint8_t>(rnd(8));
      uint8_t port = static_cast<uint8_t>(rnd(46));
      if (rnd(10) && is_output(kind)) port = static_cast<uint8_t>(rnd(kOutputPorts));
      if (rnd(10) && input_words(kind) == 1) port = static_cast<uint8_t>(kFirstAdcPort + rnd(12));
      if (rnd(10) && kind == kAcc) port = static_cast<uint8_t>(kFirstAccPort + rnd(6));
      c.ports[i] = {port, kind, static_cast<uint16_t>(rnd(3000)), rnd(2) ? 0 : 500 + rnd(20000),
                    static_cast<uint16_t>(rnd(600))};
    }
    put(w, c);
  } else if (type == kWrite) {
    static Write m;
    m.values.n = static_cast<uint8_t>(rnd(30));
    for (uint8_t i = 0; i < m.values.n; ++i) m.values.w[i] = static_cast<uint16_t>(rnd(10) ? rnd(4096) : rnd(65536));
    put(w, m);
  } else if (type == kLayoutSet) {
    put(w, LayoutSet{static_cast<uint8_t>(rnd(3)),
                     {rnd(), static_cast<uint16_t>(rnd(6000)), static_cast<uint16_t>(rnd(70000)),
                      static_cast<uint16_t>(rnd(400)), static_cast<uint16_t>(rnd(65536))},
                     rnd(3) ? challenge : rnd()});
  } else if (rnd(4) == 0) {
    const uint32_t n = rnd(40);
    for (uint32_t i = 0; i < n; ++i) w.u8(static_cast<uint8_t>(rnd()));
  }
  return Bytes(buf, buf + w.size());
}

Bytes random_frame() {
  static const uint8_t kTypes[] = {kIdentifyReq, kConfigure, kWrite,  kWrite, kWrite, kHeartbeat,   kCountersReq,
                                   kCountersReset, kLayoutReq, kLayoutSet, kInputs, kError, 0x42};
  static const uint32_t kSessions[] = {1, 2, 0xDEADBEEF};
  const uint8_t type = kTypes[rnd(sizeof kTypes)];
  const Bytes payload = random_payload(type);
  Bytes wire(kMaxEncoded + 1);
  const uint8_t version = rnd(20) ? kProtocolVersion : static_cast<uint8_t>(rnd(256));
  const uint32_t session = rnd(5) ? kSessions[rnd(3)] : rnd();
  wire.resize(encode_frame(type, static_cast<uint16_t>(rnd(65536)), session, payload.data(), payload.size(), wire.data(),
                           version));
  return wire;
}

void mutate(Bytes& wire) {
  if (wire.empty()) return;
  switch (rnd(5)) {
    case 0: wire[rnd(static_cast<uint32_t>(wire.size()))] ^= static_cast<uint8_t>(1u << rnd(8)); break;
    case 1: wire[rnd(static_cast<uint32_t>(wire.size()))] = static_cast<uint8_t>(rnd()); break;
    case 2: wire.insert(wire.begin() + rnd(static_cast<uint32_t>(wire.size())), static_cast<uint8_t>(rnd())); break;
    case 3: wire.erase(wire.begin() + rnd(static_cast<uint32_t>(wire.size()))); break;
    default: wire.resize(rnd(static_cast<uint32_t>(wire.size()))); break;
  }
}

// A body with up to three flipped bits, re-stuffed: CRC-32 must reject it
// (it detects every error of up to three bits in a frame of this size).
void check_bit_flips() {
  const Bytes wire = random_frame();
  uint8_t body[kMaxEncoded];
  size_t n = 0;
  if (!cobs_decode(wire.data(), wire.size() - 1, body, sizeof body, &n)) tool_fail("own frame is not valid COBS");
  const uint32_t bits = 1 + rnd(3);
  uint32_t done = 0;
  uint32_t flipped[3] = {};
  while (done < bits) {
    const uint32_t at = rnd(static_cast<uint32_t>(n * 8));
    bool again = false;
    for (uint32_t k = 0; k < done; ++k) again |= flipped[k] == at;
    if (again) continue;
    flipped[done++] = at;
    body[at / 8] ^= static_cast<uint8_t>(1u << (at % 8));
  }
  Bytes stuffed(kMaxEncoded + 1);
  stuffed.resize(cobs_encode(body, n, stuffed.data()));
  stuffed.push_back(0);
  FrameDecoder dec;
  for (uint8_t b : stuffed) {
    if (dec.push(b) == FrameDecoder::kFrame) tool_fail("a body with flipped bits was accepted");
  }
  if (dec.stats.rejected() != 1) tool_fail("a flipped frame was not counted once");
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    fprintf(stderr, "usage: fw-fuzz SEED ITERATIONS\n");
    return 2;
  }
  rng = Rng(strtoull(argv[1], nullptr, 10));
  const long iterations = atol(argv[2]);
  static MemoryHal hal(rng);
  hal.clear_eeprom();
  hal.layout.free_mask = 0x0F;
  hal.send_fail_one_in = 50;
  hal.write_fail_one_in = 200;
  hal.on_send = on_reply;
  static Board board(hal);
  board.begin();
  FrameDecoder dec;
  uint64_t segments = 0;
  size_t run = 0;  // length of the segment being streamed
  for (long it = 0; it < iterations; ++it) {
    check_bit_flips();
    Bytes chunk;
    switch (rnd(4)) {
      case 0:
        for (uint32_t n = rnd(700); n > 0; --n) chunk.push_back(static_cast<uint8_t>(rnd(8) ? rnd() : 0));
        break;
      case 1:
        chunk = random_frame();
        break;
      default:
        chunk = random_frame();
        for (uint32_t k = 1 + rnd(3); k > 0; --k) mutate(chunk);
        if (rnd(2)) chunk.push_back(0);
    }
    for (uint8_t b : chunk) {
      if (b == 0) {
        segments += run > 0;
        run = 0;
      } else {
        ++run;
      }
      dec.push(b);
    }
    hal.in.insert(hal.in.end(), chunk.begin(), chunk.end());
    while (!hal.in.empty()) {
      board.poll();
      hal.clock += rnd(3) + (rnd(500) ? 0 : 1000 + rnd(30000));
    }
  }
  dec.push(0);
  segments += run > 0;
  if (dec.stats.ok + dec.stats.rejected() != segments) tool_fail("a segment was lost or counted twice");
  const DecoderStats& b = board.link_stats();
  printf("segments %llu ok %u rejected %u board_ok %u board_rejected %u board_sent %u\n",
         static_cast<unsigned long long>(segments), dec.stats.ok, dec.stats.rejected(), b.ok, b.rejected(), sent);
  return 0;
}
