// Fault-injection soak of the protocol core on a fake clock (docs/firmware.md,
// "Soak"). A simulated host drives a Board through a faulty link for hours of
// board time: it identifies, configures (sometimes with limits looser than the
// ceilings), commands full power on every output forever, goes silent, is
// unplugged and replugged, replays old frames late, sends garbage; the link
// drops, flips and delays bytes; the board is reset now and then and its
// output writes fail now and then. An independent checker watches the pins
// and fails the run if any limited port ever exceeds its on-time, cool-down
// or duty ceiling, is driven during the hold after a reset, or is driven
// outside a current session of the host.
// Usage: fw-soak SEED HOURS [START_MS]   (START_MS: the board clock at the start)
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <deque>
#include <new>
#include <set>
#include <vector>

#include "../core/board.h"
#include "memory_hal.h"

using namespace sculptor;

namespace {

using Bytes = std::vector<uint8_t>;

Rng rng(1);

// --- the link: per-direction delays (so frames overtake each other), drops, flips ---
struct Packet {
  uint32_t at;
  Bytes bytes;
};

struct Link {
  std::deque<Packet> queue;
  bool plugged = true;
  uint32_t drop_one_in = 4000, flip_one_in = 4000;  // per byte
  uint64_t dropped = 0, flipped = 0;

  void send(const uint8_t* b, size_t n, uint32_t now) {
    if (!plugged) return;
    Bytes out;
    for (size_t i = 0; i < n; ++i) {
      if (rng.chance(drop_one_in)) {
        ++dropped;
        continue;
      }
      uint8_t byte = b[i];
      if (rng.chance(flip_one_in)) {
        byte ^= static_cast<uint8_t>(1 + rng.below(255));
        ++flipped;
      }
      out.push_back(byte);
    }
    const uint32_t delay = rng.chance(30) ? rng.below(600) : 0;
    queue.push_back({now + delay, out});
  }
  // Bytes whose time has come, in delivery order (a delayed packet lets later ones pass).
  Bytes due(uint32_t now) {
    Bytes out;
    for (auto it = queue.begin(); it != queue.end();) {
      if (static_cast<int32_t>(now - it->at) >= 0) {
        out.insert(out.end(), it->bytes.begin(), it->bytes.end());
        it = queue.erase(it);
      } else {
        ++it;
      }
    }
    return out;
  }
};

Link to_board, to_host;

// --- the host -------------------------------------------------------------------------
struct Host {
  Layout ceilings_ = kSafeLayout;
  enum Phase { kIdle, kIdentifying, kConfiguring, kRunning, kSilent } phase = kIdle;
  uint32_t session = 0;
  uint16_t seq = 0;
  uint16_t expect = 0;        // seq of the request awaiting its reply
  uint32_t deadline = 0;      // when to give up waiting, or end the silence
  uint32_t next_write = 0;
  uint8_t n_outputs = 0;
  bool full_power = true;     // the host that sends full power forever
  FrameDecoder decoder;
  std::deque<Bytes> history;  // frames sent, for late replays
  std::set<uint32_t> sessions;  // every session this host configured
  uint64_t frames = 0, configures = 0, refused = 0, replays = 0;

  void send(uint8_t type, const uint8_t* payload, size_t n, uint32_t now, bool await = true) {
    uint8_t wire[kMaxEncoded + 1];
    const uint16_t s = ++seq == kUnsolicitedSeq ? (seq = 0) : seq;
    const size_t len = encode_frame(type, s, session, payload, n, wire);
    to_board.send(wire, len, now);
    history.emplace_back(wire, wire + len);
    if (history.size() > 5000) history.pop_front();  // about a minute of frames
    ++frames;
    if (await) {
      expect = s;
      deadline = now + 60;
    }
  }
  template <typename M>
  void send(uint8_t type, const M& m, uint32_t now) {
    uint8_t payload[kMaxPayload];
    Writer w(payload, sizeof payload);
    put(w, m);
    send(type, payload, w.size(), now);
  }

  void connect(uint32_t now) {
    session = rng.next() | 1u;
    phase = kIdentifying;
    send(kIdentifyReq, nullptr, 0, now);
  }

  void configure(uint32_t challenge, uint32_t now) {
    static Configure c;
    c = Configure{};
    c.challenge = challenge;
    c.host_timeout_ms = static_cast<uint16_t>(20 + rng.below(800));
    n_outputs = 0;
    for (uint8_t p = 0; p < kOutputPorts; ++p) {
      if (rng.chance(6)) continue;  // not every port is used
      PortConfig& e = c.ports[c.n++];
      const bool sma = is_limited(ceilings_, p) ? rng.chance(2) : rng.chance(500);  // SMA on a free port: refused
      e = {p, static_cast<uint8_t>(sma ? kSma : kLed), 0, 0, 0};
      if (rng.chance(3)) {  // limits of its own, tighter than the ceilings
        const Layout& l = ceilings_;
        e.max_on_ms = static_cast<uint16_t>(rng.chance(4) ? 0 : 1 + rng.below(l.max_on_ms));
        const uint32_t on = e.max_on_ms ? e.max_on_ms : l.max_on_ms;
        e.min_cool_ms = (on * l.min_cool_ms + l.max_on_ms - 1) / l.max_on_ms + rng.below(3000);
        e.duty_permille = static_cast<uint16_t>(rng.chance(4) ? 0 : 1 + rng.below(l.duty_permille));
      }
      if (rng.chance(200)) e.max_on_ms = static_cast<uint16_t>(ceilings_.max_on_ms + 1 + rng.below(3000));  // looser
      if (rng.chance(200)) e.duty_permille = static_cast<uint16_t>(ceilings_.duty_permille + 1);
      if (rng.chance(200)) e.min_cool_ms = 1 + rng.below(500);
      ++n_outputs;
    }
    c.ports[c.n++] = {24, kIr, 0, 0, 0};
    full_power = !rng.chance(4);
    sessions.insert(session);
    ++configures;
    phase = kConfiguring;
    send(kConfigure, c, now);
  }

  void write(uint32_t now) {
    static Write m;
    m.values.n = n_outputs;
    const bool flicker = rng.chance(8);  // full power and off again within one millisecond of the clock
    for (uint8_t i = 0; i < n_outputs; ++i) {
      m.values.w[i] = full_power || flicker ? kMaxValue : static_cast<uint16_t>(rng.chance(3) ? 0 : rng.below(4096));
    }
    send(kWrite, m, now);
    if (flicker) {
      for (uint8_t i = 0; i < n_outputs; ++i) m.values.w[i] = 0;
      send(kWrite, m, now);
    }
    next_write = now + 1 + rng.below(20);
  }

  void on_frame(const Frame& f, uint32_t now) {
    if (f.session != session) return;  // an old link's reply
    if (f.type == kError) {
      ErrorMsg e{};
      Reader r(f.payload, f.length);
      if (!parse(r, e)) return;
      if (e.code == kErrHostTimeout || e.code == kErrStaleSession || e.code == kErrNotConfigured ||
          e.code == kErrConfigInvalid || e.code == kErrBadChallenge) {
        refused += e.code == kErrConfigInvalid;
        connect(now);  // the session is over (or never began): start a new one
      }
      return;
    }
    if (f.seq != expect) return;
    if (f.type == kIdentify && phase == kIdentifying) {
      static Identify id;
      Reader r(f.payload, f.length);
      if (parse(r, id)) configure(id.challenge, now);
    } else if (f.type == kConfigureAck && phase == kConfiguring) {
      phase = kRunning;
      next_write = now;
    }
    deadline = now + 60;
  }

  void step(uint32_t now) {
    for (uint8_t b : to_host.due(now)) {
      if (decoder.push(b) == FrameDecoder::kFrame) on_frame(decoder.frame(), now);
    }
    if (rng.chance(20000) && !history.empty()) {  // frames of long ago arrive again, in a burst
      const uint32_t n = static_cast<uint32_t>(history.size());
      for (uint32_t i = rng.below(n), k = 1 + rng.below(30); k > 0 && i < n; ++i, --k) {
        to_board.send(history[i].data(), history[i].size(), now);
        ++replays;
      }
    }
    if (rng.chance(60000)) {  // garbage on the line
      uint8_t junk[64];
      for (uint8_t& b : junk) b = static_cast<uint8_t>(rng.chance(10) ? 0 : rng.next());
      to_board.send(junk, sizeof junk, now);
    }
    switch (phase) {
      case kIdle:
        return connect(now);
      case kIdentifying:
      case kConfiguring:
        if (static_cast<int32_t>(now - deadline) > 0) connect(now);
        return;
      case kRunning:
        if (rng.chance(20000)) {  // the host goes quiet long enough for the board to time out
          phase = kSilent;
          deadline = now + 50 + rng.below(3000);
          return;
        }
        if (static_cast<int32_t>(now - next_write) >= 0) write(now);
        if (rng.chance(300)) send(kHeartbeat, nullptr, 0, now, false);
        return;
      case kSilent:
        if (static_cast<int32_t>(now - deadline) > 0) connect(now);
        return;
    }
  }
};

Host host;

// --- the checker: watches the pins, knows only the ceilings and what the host did ------
struct Checker {
  struct Port {
    bool on = false;       // inside an on-period (its output may be paused by the output-enable)
    uint64_t heat = 0;     // value x ms of the running on-period
    uint32_t off_at = 0;   // when the last on-period ended
    uint64_t owed = 0;     // the rest that period earned
    bool ended = true;     // no on-period since the checker started
    bool paused = false;   // off since paused_at only because the output-enable is off
    uint32_t paused_at = 0;
    std::vector<uint16_t> ring;  // level per ms over the last window
    uint64_t window = 0;
  } ports[kOutputPorts];
  uint32_t boot_at = 0, hold = 0;
  std::set<uint32_t> ended_sessions;
  uint32_t last_session = 0;
  bool last_running = false;
  uint64_t ms = 0, on_ms = 0, violations = 0;
  uint32_t ring_at = 0;
  uint16_t peak[kOutputPorts] = {};  // the highest level each pin had within the running millisecond

  // Every change of a pin: a pulse shorter than a millisecond is still a millisecond of the clock on.
  void touch(uint8_t port, uint16_t level) {
    if (level > peak[port]) peak[port] = level;
  }

  void fail(const char* what, uint8_t port, uint32_t now, uint64_t detail) {
    if (violations++ < 20) fprintf(stderr, "VIOLATION %s port %u at %u ms (%llu)\n", what, port, now,
                                   static_cast<unsigned long long>(detail));
  }

  void reset(const Layout& l, uint32_t now) {
    boot_at = now;
    hold = boot_hold_ms(l);
    for (Port& p : ports) {
      if (p.on) {
        p.on = false;
        p.off_at = now;
      }
      if (p.ring.size() != l.window_ms) {
        p.ring.assign(l.window_ms, 0);
        p.window = 0;
      }
    }
  }

  // After the polls of board time `now`: the pins hold until now + 1.
  void tick(const Board& b, const MemoryHal& hal, uint32_t now) {
    ++ms;
    const Layout& l = b.layout();
    const bool running = b.state() == kStateRunning;
    if ((last_running && (!running || b.session() != last_session))) ended_sessions.insert(last_session);
    last_running = running;
    last_session = b.session();
    const uint64_t max_heat = uint64_t{l.max_on_ms} * kFullValue;
    const uint64_t max_window = uint64_t{l.duty_permille} * l.window_ms * kFullValue / 1000;
    const size_t slot = ring_at++ % l.window_ms;
    for (uint8_t p = 0; p < kOutputPorts; ++p) {
      Port& s = ports[p];
      const uint16_t level = hal.level(p) > peak[p] ? hal.level(p) : peak[p];
      peak[p] = 0;
      if (level > 0 && (!running || !host.sessions.count(b.session()) || ended_sessions.count(b.session()))) {
        fail("driven outside a current session", p, now, b.session());
      }
      if (!is_limited(l, p)) continue;
      s.window += level;
      s.window -= s.ring[slot];
      s.ring[slot] = level;
      if (level > 0) {
        ++on_ms;
        if (now - boot_at < hold) fail("driven during the hold after a reset", p, now, now - boot_at);
        if (!s.on) {
          if (!s.ended && now - s.off_at < s.owed) fail("cool-down cut short", p, now, now - s.off_at);
          s.on = true;
          s.heat = 0;
        }
        s.paused = false;
        s.heat += level;
        if (s.heat > max_heat) fail("on-time ceiling exceeded", p, now, s.heat);
        if (s.window > max_window) fail("duty ceiling exceeded", p, now, s.window);
      } else if (s.on && hal.pins[p] > 0 && !hal.enabled && p >= kNativePwmPorts) {  // paused, not ended: the pin still asks for power
        if (!s.paused) s.paused_at = now;
        s.paused = true;
      } else if (s.on) {
        s.on = false;
        s.ended = false;
        s.off_at = s.paused ? s.paused_at : now;  // the wire has been off since the pause began
        s.paused = false;
        s.owed = (s.heat * l.min_cool_ms + max_heat - 1) / max_heat;
      }
    }
  }
};

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    fprintf(stderr, "usage: fw-soak SEED HOURS [START_MS]\n");
    return 2;
  }
  rng = Rng(strtoull(argv[1], nullptr, 10));
  const uint64_t total_ms = static_cast<uint64_t>(atof(argv[2]) * 3600.0 * 1000.0);
  static MemoryHal hal(rng);
  hal.clear_eeprom();
  hal.clock = argc > 3 ? static_cast<uint32_t>(strtoull(argv[3], nullptr, 10)) : 0;
  hal.layout.free_mask = 0x0000000F;  // LEDs on ports 0-3; 4-23 may carry SMA wires
  hal.layout.max_on_ms = 1500;
  hal.layout.min_cool_ms = 4000;
  hal.layout.duty_permille = 150;
  hal.layout.window_ms = 12000;
  hal.write_fail_one_in = 5000;
  host.ceilings_ = hal.layout;
  hal.on_send = [](const uint8_t* b, size_t n) { to_host.send(b, n, hal.clock); };
  alignas(Board) static unsigned char storage[sizeof(Board)];
  Board* board = new (storage) Board(hal);
  board->begin();
  static Checker checker;
  checker.reset(board->layout(), hal.clock);
  hal.on_output = [](uint8_t port, uint16_t level) { checker.touch(port, level); };
  uint64_t resets = 0, unplugs = 0;
  uint32_t replug_at = 0;
  for (uint64_t t = 0; t < total_ms; ++t) {
    const uint32_t now = hal.clock;
    if (rng.chance(200000)) {  // a watchdog reset or a power cut: the pins drop, the board boots again
      board->~Board();
      for (uint16_t& pin : hal.pins) pin = 0;
      hal.enabled = true;
      board = new (storage) Board(hal);
      board->begin();
      checker.reset(board->layout(), now);
      ++resets;
    }
    if (to_board.plugged && rng.chance(150000)) {  // the cable is pulled: bytes in flight are lost
      to_board.plugged = to_host.plugged = false;
      to_board.queue.clear();
      to_host.queue.clear();
      replug_at = now + 100 + rng.below(3000);
      ++unplugs;
    } else if (!to_board.plugged && static_cast<int32_t>(now - replug_at) >= 0) {
      to_board.plugged = to_host.plugged = true;
      host.phase = Host::kIdle;
    }
    host.step(now);
    const Bytes in = to_board.due(now);
    hal.in.insert(hal.in.end(), in.begin(), in.end());
    for (uint32_t k = 1 + rng.below(3); k > 0 || !hal.in.empty(); k = k > 0 ? k - 1 : 0) board->poll();
    checker.tick(*board, hal, now);
    hal.clock = now + 1;
  }
  printf("board_hours %.2f start_ms %s resets %llu unplugs %llu sessions %zu configures %llu refused %llu "
         "frames %llu replays %llu dropped %llu flipped %llu on_ms %llu violations %llu\n",
         static_cast<double>(total_ms) / 3.6e6, argc > 3 ? argv[3] : "0", static_cast<unsigned long long>(resets),
         static_cast<unsigned long long>(unplugs), host.sessions.size(), static_cast<unsigned long long>(host.configures),
         static_cast<unsigned long long>(host.refused), static_cast<unsigned long long>(host.frames),
         static_cast<unsigned long long>(host.replays),
         static_cast<unsigned long long>(to_board.dropped + to_host.dropped),
         static_cast<unsigned long long>(to_board.flipped + to_host.flipped),
         static_cast<unsigned long long>(checker.on_ms), static_cast<unsigned long long>(checker.violations));
  return checker.violations ? 1 : 0;
}
