// Fuzz driver for the frame parser and the protocol core (built with
// ASan/UBSan by `make tools`). Streams random bytes, valid frames and mutated
// frames through a FrameDecoder and through a Board on an in-memory HAL, and
// checks: every non-empty segment is accepted or rejected exactly once, a
// body with a flipped bit is always rejected, the board only ever emits valid
// frames and never drives an output out of range.
// Usage: fw-fuzz SEED ITERATIONS
#include <stdio.h>
#include <stdlib.h>

#include <vector>

#include "../core/board.h"
#include "../core/cobs.h"
#include "../core/crc16.h"

using namespace sculptor;

namespace {

using Bytes = std::vector<uint8_t>;

uint64_t rng_state = 1;
uint32_t rnd() {
  rng_state ^= rng_state << 13;
  rng_state ^= rng_state >> 7;
  rng_state ^= rng_state << 17;
  return static_cast<uint32_t>(rng_state >> 11);
}
uint32_t rnd(uint32_t n) { return n ? rnd() % n : 0; }

[[noreturn]] void fail(const char* what) {
  fprintf(stderr, "FAIL %s\n", what);
  abort();
}

class MemoryHal : public Hal {
 public:
  Bytes in;
  size_t pos = 0;
  uint32_t clock = 0;
  FrameDecoder replies;
  uint32_t sent = 0;

  uint32_t millis() override { return clock; }
  size_t serial_read(uint8_t* buf, size_t cap) override {
    size_t n = rnd(static_cast<uint32_t>(cap) + 1);
    if (n > in.size() - pos) n = in.size() - pos;
    for (size_t i = 0; i < n; ++i) buf[i] = in[pos++];
    return n;
  }
  bool serial_write(const uint8_t* buf, size_t n) override {
    for (size_t i = 0; i < n; ++i) {
      const FrameDecoder::Result r = replies.push(buf[i]);
      if (r == FrameDecoder::kRejected) fail("the board sent a bad frame");
      if (r == FrameDecoder::kFrame) ++sent;
    }
    return rnd(50) != 0;  // now and then the host is not listening
  }
  void write_output(uint8_t port, uint16_t value) override {
    if (port >= kOutputPorts || value > kMaxValue) fail("output out of range");
  }
  bool read_input(uint8_t port, uint8_t kind, uint16_t* words) override {
    if (port >= kPortCount || input_words(kind) == 0) fail("read of a port that is not an input");
    for (uint8_t k = 0; k < input_words(kind); ++k) words[k] = static_cast<uint16_t>(rnd());
    return rnd(20) != 0;
  }
  void watchdog_begin(uint32_t) override {}
  void watchdog_feed() override {}
  uint8_t reset_cause() override { return kResetPowerOn; }
  const char* board_id() override { return "fuzz"; }
  uint16_t capabilities() override { return kCapSimulated; }
  uint32_t sma_ports() override { return 1u << 8; }
  uint8_t eeprom[2048];
  size_t storage_size() override { return sizeof eeprom; }
  uint8_t storage_read(size_t addr) override { return addr < sizeof eeprom ? eeprom[addr] : 0xFF; }
  void storage_write(size_t addr, uint8_t value) override {
    if (addr >= sizeof eeprom) fail("storage write out of range");
    eeprom[addr] = value;
  }
};

Bytes random_payload(uint8_t type) {
  uint8_t buf[kMaxPayload];
  Writer w(buf, sizeof buf);
  if (type == kConfigure) {
    static Configure c;
    c.host_timeout_ms = static_cast<uint16_t>(rnd(6000));
    c.sample_period_ms = static_cast<uint16_t>(rnd(3));
    c.n = static_cast<uint8_t>(rnd(6));
    for (uint8_t i = 0; i < c.n; ++i) {
      const uint8_t kind = static_cast<uint8_t>(rnd(8));
      uint8_t port = static_cast<uint8_t>(rnd(46));
      if (rnd(10) && is_output(kind)) port = static_cast<uint8_t>(rnd(kOutputPorts));
      if (rnd(10) && input_words(kind) == 1) port = static_cast<uint8_t>(kFirstAdcPort + rnd(12));
      if (rnd(10) && kind == kAcc) port = static_cast<uint8_t>(kFirstAccPort + rnd(6));
      c.ports[i] = {port, kind, static_cast<uint16_t>(rnd(3000)),
                    static_cast<uint16_t>(rnd(2) ? 0 : 500 + rnd(2000)), static_cast<uint16_t>(rnd(600)),
                    static_cast<uint16_t>(rnd(2) ? 0 : 1000 + rnd(5000))};
    }
    put(w, c);
  } else if (type == kWrite) {
    static Write m;
    m.values.n = static_cast<uint8_t>(rnd(30));
    for (uint8_t i = 0; i < m.values.n; ++i) m.values.w[i] = static_cast<uint16_t>(rnd(10) ? rnd(4096) : rnd(65536));
    put(w, m);
  } else if (rnd(4) == 0) {
    const uint32_t n = rnd(40);
    for (uint32_t i = 0; i < n; ++i) w.u8(static_cast<uint8_t>(rnd()));
  }
  return Bytes(buf, buf + w.size());
}

Bytes random_frame() {
  static const uint8_t kTypes[] = {kIdentifyReq, kConfigure, kWrite,  kWrite, kWrite, kHeartbeat,
                                   kCountersReq, kCountersReset, kInputs, kError, 0x42};
  const uint8_t type = kTypes[rnd(sizeof kTypes)];
  const Bytes payload = random_payload(type);
  Bytes wire(kMaxEncoded + 1);
  const uint8_t version = rnd(20) ? kProtocolVersion : static_cast<uint8_t>(rnd(256));
  wire.resize(encode_frame(type, static_cast<uint16_t>(rnd(65536)), payload.data(), payload.size(), wire.data(), version));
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

// A body with one flipped bit, re-stuffed: CRC-16 must reject it.
void check_bit_flip() {
  const Bytes wire = random_frame();
  uint8_t body[kMaxEncoded];
  size_t n = 0;
  if (!cobs_decode(wire.data(), wire.size() - 1, body, sizeof body, &n)) fail("own frame is not valid COBS");
  body[rnd(static_cast<uint32_t>(n))] ^= static_cast<uint8_t>(1u << rnd(8));
  Bytes again(kMaxEncoded + 1);
  again.resize(cobs_encode(body, n, again.data()));
  again.push_back(0);
  FrameDecoder dec;
  for (uint8_t b : again) {
    if (dec.push(b) == FrameDecoder::kFrame) fail("a body with a flipped bit was accepted");
  }
  if (dec.stats.rejected() != 1) fail("a flipped frame was not counted once");
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    fprintf(stderr, "usage: fw-fuzz SEED ITERATIONS\n");
    return 2;
  }
  rng_state = strtoull(argv[1], nullptr, 10) * 2654435761u + 1;
  const long iterations = atol(argv[2]);
  static MemoryHal hal;
  static Board board(hal);
  board.begin();
  FrameDecoder dec;
  uint64_t segments = 0;
  size_t run = 0;  // length of the segment being streamed
  for (long it = 0; it < iterations; ++it) {
    check_bit_flip();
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
    while (hal.pos < hal.in.size()) {
      board.poll();
      hal.clock += rnd(3);
    }
    hal.in.clear();
    hal.pos = 0;
  }
  dec.push(0);
  segments += run > 0;
  if (dec.stats.ok + dec.stats.rejected() != segments) fail("a segment was lost or counted twice");
  const DecoderStats& b = board.link_stats();
  printf("segments %llu ok %u rejected %u board_ok %u board_rejected %u board_sent %u\n",
         static_cast<unsigned long long>(segments), dec.stats.ok, dec.stats.rejected(), b.ok, b.rejected(), hal.sent);
  return 0;
}
