// Fault-injection soak of the protocol core on a fake clock (docs/firmware.md,
// "Tests"). A simulated host drives a Board through a faulty link for hours of
// board time: it identifies, reads the layout and configures (sometimes with
// limits looser than the ceilings), now and then stores another layout first,
// commands full power on every output forever, goes silent, is unplugged and
// replugged, replays old frames late, sends garbage; a stranger on the port
// sends layouts that free every port; the link drops, flips and delays bytes;
// the board is reset now and then, runs with or without the PCA9685's
// output-enable, and its output writes fail now and then, sometimes for
// seconds. An independent checker watches the pins and fails the run if any
// limited port ever exceeds its on-time, cool-down or duty limit (the
// layout's, or the tighter ones of the host's session), is driven during a
// hold (after a reset, or a layout change), or if any output is driven
// outside a current session of the host, by a session the host went silent
// on, or on a port the session did not configure.
// Usage: fw-soak SEED HOURS [START_MS]   (START_MS: the board clock at the start)
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <deque>
#include <map>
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

// --- what the host meant, for the checker: its sessions' configurations and its layouts ---
struct Limits {
  uint32_t max_on_ms, min_cool_ms, duty_permille;
};

struct SessionPlan {
  uint32_t host_timeout_ms = kHostTimeoutMs.fallback;
  uint8_t kind[kOutputPorts] = {};
  PortConfig entry[kOutputPorts] = {};
};

struct Intent {
  std::map<uint32_t, SessionPlan> sessions;   // every session the host configured
  std::map<uint64_t, LayoutSet> layouts;      // (session, seq) of every layout the host stored, until applied
  static uint64_t key(uint32_t session, uint16_t seq) { return uint64_t{session} << 16 | seq; }
};

Intent intent;

// The layouts the host stores now and then: more ports free, a stricter
// cool-down ratio in the same window, another window, every port limited.
const Layout kLayouts[] = {
    {0x000000FF, 1500, 4000, 150, 12000},
    {0x00000003, 1000, 5000, 100, 12000},
    {0x0000000F, 1500, 4000, 150, 8000},
    {0x00000000, 2000, 8000, 200, 20000},
};

// --- the host -------------------------------------------------------------------------
struct Host {
  Layout ceilings_ = kSafeLayout;  // the board's layout as last read
  enum Phase { kIdle, kIdentifying, kReading, kStoring, kConfiguring, kRunning, kSilent } phase = kIdle;
  uint32_t session = 0;
  uint16_t seq = 0;
  uint16_t expect = 0;        // seq of the request awaiting its reply
  uint32_t deadline = 0;      // when to give up waiting, or end the silence
  uint32_t next_write = 0;
  uint32_t challenge = 0;
  uint8_t n_outputs = 0;
  bool full_power = true;     // the host that sends full power forever
  bool maintain = false;      // this connection stores a layout before it configures
  FrameDecoder decoder;
  std::deque<Bytes> history;  // frames sent, for late replays
  uint64_t frames = 0, configures = 0, refused = 0, replays = 0, layouts = 0, strangers = 0;

  uint16_t send(uint8_t type, const uint8_t* payload, size_t n, uint32_t now, bool await = true,
                uint32_t as_session = 0) {
    uint8_t wire[kMaxEncoded + 1];
    const uint16_t s = ++seq == kUnsolicitedSeq ? (seq = 0) : seq;
    const size_t len = encode_frame(type, s, as_session ? as_session : session, payload, n, wire);
    to_board.send(wire, len, now);
    history.emplace_back(wire, wire + len);
    if (history.size() > 5000) history.pop_front();  // about a minute of frames
    ++frames;
    if (await) {
      expect = s;
      deadline = now + 60;
    }
    return s;
  }
  template <typename M>
  uint16_t send_message(uint8_t type, const M& m, uint32_t now, bool await = true, uint32_t as_session = 0) {
    uint8_t payload[kMaxPayload];
    Writer w(payload, sizeof payload);
    put(w, m);
    return send(type, payload, w.size(), now, await, as_session);
  }

  void connect(uint32_t now) {
    session = rng.next() | 1u;
    phase = kIdentifying;
    maintain = rng.chance(6);
    send(kIdentifyReq, nullptr, 0, now);
  }

  void store_layout(uint32_t now) {
    LayoutSet m{};
    m.op = rng.chance(5) ? 1 : 0;
    m.layout = kLayouts[rng.below(sizeof kLayouts / sizeof kLayouts[0])];
    m.challenge = challenge;
    phase = kStoring;
    intent.layouts[Intent::key(session, send_message(kLayoutSet, m, now))] = m;
    ++layouts;
  }

  // Another program on the port: a layout that frees every port, with no challenge or a guessed one.
  void stranger(uint32_t now) {
    LayoutSet m{};
    m.layout = {(uint32_t{1} << kOutputPorts) - 1, kDefaultMaxOnMs, kDefaultMinCoolMs, kDefaultDutyPermille,
                kDefaultWindowMs};
    m.challenge = rng.chance(2) ? 0 : rng.next();
    send_message(kLayoutSet, m, now, false, rng.next() | 1u);
    ++strangers;
  }

  void configure(uint32_t now) {
    static Configure c;
    c = Configure{};
    c.challenge = challenge;
    c.host_timeout_ms = static_cast<uint16_t>(20 + rng.below(800));
    SessionPlan plan;
    plan.host_timeout_ms = c.host_timeout_ms;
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
      plan.kind[p] = e.kind;
      plan.entry[p] = e;
      ++n_outputs;
    }
    c.ports[c.n++] = {24, kIr, 0, 0, 0};
    full_power = !rng.chance(4);
    intent.sessions[session] = plan;
    ++configures;
    phase = kConfiguring;
    send_message(kConfigure, c, now);
  }

  void write(uint32_t now) {
    static Write m;
    m.values.n = n_outputs;
    const bool flicker = rng.chance(8);  // full power and off again within one millisecond of the clock
    for (uint8_t i = 0; i < n_outputs; ++i) {
      m.values.w[i] = full_power || flicker ? kMaxValue : static_cast<uint16_t>(rng.chance(3) ? 0 : rng.below(4096));
    }
    send_message(kWrite, m, now);
    if (flicker) {
      for (uint8_t i = 0; i < n_outputs; ++i) m.values.w[i] = 0;
      send_message(kWrite, m, now);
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
          e.code == kErrConfigInvalid || e.code == kErrBadChallenge || e.code == kErrSessionRunning) {
        refused += e.code == kErrConfigInvalid;
        connect(now);  // the session is over (or never began): start a new one
      }
      return;
    }
    if (f.seq != expect) return;
    if (f.type == kIdentify && phase == kIdentifying) {
      static Identify id;
      Reader r(f.payload, f.length);
      if (!parse(r, id)) return;
      challenge = id.challenge;
      if (maintain) {
        store_layout(now);
      } else {
        phase = kReading;  // as `sculptor run` does: the layout first, then the configuration
        send(kLayoutReq, nullptr, 0, now);
      }
    } else if (f.type == kLayout && (phase == kReading || phase == kStoring)) {
      LayoutMsg m{};
      Reader r(f.payload, f.length);
      if (!parse(r, m)) return;
      ceilings_ = m.layout;
      if (phase == kStoring) {
        maintain = false;
        return connect(now);  // the store used the challenge up: identify again
      }
      configure(now);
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
    if (rng.chance(3000)) stranger(now);
    switch (phase) {
      case kIdle:
        return connect(now);
      case kIdentifying:
      case kReading:
      case kStoring:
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

// --- the checker ---------------------------------------------------------------------------
// It watches the pins (and which writes the rig made fail), reads the frames
// on the line with a decoder of its own, and knows what the host meant
// (Intent). Its own models: the layout in force (the build's, then each
// layout the host stored once the board answered it; the board's own layout
// must always be that one), the session running (from the board's
// CONFIGURE_ACK and host_timeout replies) and the hold of each port (after a
// reset, or a layout change). It checks the firmware's rules to the
// millisecond, never its arithmetic.
struct Checker {
  struct Port {
    bool on = false;       // inside an on-period (its output may be paused by the output-enable)
    uint64_t heat = 0;     // value x ms of the running on-period
    Limits lim{};          // the limits in force while it ran
    uint32_t off_at = 0;   // the first millisecond off after the last on-period
    uint64_t owed = 0;     // the rest that period earned, in ms
    Limits owed_at{};      // the limits owed was counted at
    bool ended = true;     // no on-period since the checker (re)started
    bool paused = false;   // off since paused_at only because the output-enable is off
    uint32_t paused_at = 0;
    uint32_t hold_from = 0, hold_ms = 0;  // held off after a reset or a layout change
    std::vector<uint16_t> ring;  // level per ms over the last window
    uint64_t window = 0;
  } ports[kOutputPorts];

  Layout build{};   // the firmware's build layout (what an erase goes back to)
  Layout layout{};  // the layout in force, as the checker knows it
  // What the board's EEPROM slot can hold now, as the board would read it: a
  // write cut short leaves the slot damaged (read as every port limited), or
  // as it was, or already the new layout where the rest did not change.
  std::vector<Layout> disk;
  Layout writing{};   // the layout whose write the board has queued
  bool queued = false, begun = false;
  uint32_t tear_at = 0;  // a power cut planned while the layout is written
  bool tear = false;
  uint32_t session = 0;    // the session running (0: none)
  std::set<uint32_t> started;
  std::map<uint32_t, uint32_t> alive;  // last frame of each session that keeps a host alive, delivered at
  FrameDecoder delivered, sent;
  struct Event {
    uint8_t type;
    uint32_t session;
    Layout layout;  // of a LAYOUT answering a store of the host
  };
  std::vector<Event> events;  // the board's replies of this millisecond, applied after its pins
  uint64_t ms = 0, on_ms = 0, violations = 0, relayouts = 0, rescaled = 0;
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

  // Bytes the link delivered to the board: which frames keep which session alive.
  void on_delivered(const Bytes& bytes, uint32_t now) {
    for (uint8_t b : bytes) {
      if (delivered.push(b) != FrameDecoder::kFrame) continue;
      const uint8_t t = delivered.frame().type;
      if (t == kWrite || t == kHeartbeat || t == kCountersReq || t == kCountersReset || t == kLayoutReq) {
        alive[delivered.frame().session] = now;
      }
    }
  }

  // A byte the board wrote to its EEPROM: the layout's slot is LayoutStore's (docs/firmware.md).
  void on_storage(size_t addr) {
    if (addr < LayoutStore::kBase || addr >= LayoutStore::kBase + LayoutStore::kSize || !queued) return;
    if (!begun) {
      may_hold(kSafeLayout);
      may_hold(writing);
      begun = true;
    }
    if (addr == LayoutStore::kBase + LayoutStore::kSize - 1) {  // the last byte: the slot is the new layout
      disk.assign(1, writing);
      queued = begun = false;
    }
  }

  void may_hold(const Layout& l) {
    for (const Layout& d : disk) {
      if (same(d, l)) return;
    }
    disk.push_back(l);
  }

  // Bytes the board sent (before the link's faults): its answers to sessions and layouts.
  void on_sent(const uint8_t* b, size_t n) {
    for (size_t i = 0; i < n; ++i) {
      if (sent.push(b[i]) != FrameDecoder::kFrame) continue;
      const Frame& f = sent.frame();
      if (f.type == kConfigureAck) events.push_back({f.type, f.session, {}});
      const auto it = f.type == kLayout ? intent.layouts.find(Intent::key(f.session, f.seq)) : intent.layouts.end();
      if (it != intent.layouts.end()) {  // a layout the host stored: the board queues its write now
        writing = it->second.op == 1 ? build : it->second.layout;
        queued = true;
        begun = false;  // a write still running is replaced, and starts again at the slot's first byte
        intent.layouts.erase(it);  // each store applies once
        events.push_back({f.type, f.session, writing});
      }
      if (f.type == kError && f.seq == kUnsolicitedSeq && f.length == 4 && f.payload[0] == kErrHostTimeout) {
        events.push_back({kErrHostTimeout, f.session, {}});
      }
    }
  }

  static uint64_t owed_for(const Port& s) {
    const uint64_t per = uint64_t{s.lim.max_on_ms} * kFullValue;
    return (s.heat * s.lim.min_cool_ms + per - 1) / per;
  }

  static void end_period(Port& s, uint32_t off_at) {
    s.owed = owed_for(s);
    s.owed_at = s.lim;
    s.off_at = off_at;
    s.on = s.paused = false;
    s.ended = false;
  }

  void hold(Port& s, uint32_t now, uint32_t ms_held) {
    s.hold_from = now;
    s.hold_ms = ms_held;
  }

  // A reset: the pins dropped at the start of `now`; the board forgets every
  // rest and holds every limited port, and a layout written just before may
  // have been torn (then every port is limited).
  void reset(const Board& b, uint32_t now) {
    // A write cut short leaves the slot damaged (every port limited), or
    // still the old layout, or already the new one where the rest did not change.
    const Layout& found = b.layout();
    bool ok = false;
    for (const Layout& d : disk) ok = ok || same(found, d);
    if (!ok) fail("layout changed by a reset", 0, now, found.free_mask);
    disk.assign(1, found);  // what the board read is what its EEPROM holds
    queued = begun = tear = false;
    use(found);
    session = 0;
    events.clear();
    delivered = FrameDecoder{};
    sent = FrameDecoder{};
    for (uint8_t p = 0; p < kOutputPorts; ++p) {
      Port& s = ports[p];
      peak[p] = 0;
      s.on = s.paused = false;
      s.ended = true;  // after a reset the board owes no rest but the hold
      hold(s, now, is_limited(layout, p) ? boot_hold_ms(layout) : 0);
    }
  }

  void use(const Layout& next) {
    for (Port& s : ports) {
      if (s.ring.size() != next.window_ms) {
        s.ring.assign(next.window_ms, 0);
        s.window = 0;
      }
    }
    layout = next;
  }

  // A layout the host stored and the board took: a port that becomes limited
  // is held as after a reset, one whose window changes too, and every rest
  // still owed is counted at the new cool-down ratio if that is longer.
  void relayout(const Layout& next, uint32_t now) {
    for (uint8_t p = 0; p < kOutputPorts; ++p) {
      Port& s = ports[p];
      if (!is_limited(next, p)) continue;
      if (!is_limited(layout, p) || next.window_ms != layout.window_ms) hold(s, now, boot_hold_ms(next));
      if (!s.ended && uint64_t{next.min_cool_ms} * s.owed_at.max_on_ms > uint64_t{s.owed_at.min_cool_ms} * next.max_on_ms) {
        const uint64_t den = uint64_t{s.owed_at.min_cool_ms} * next.max_on_ms;
        s.owed = (s.owed * next.min_cool_ms * s.owed_at.max_on_ms + den - 1) / den;
        rescaled += now - s.off_at < s.owed;
        s.owed_at = {next.max_on_ms, next.min_cool_ms, next.duty_permille};
      }
    }
    use(next);
  }

  void apply(const Event& e, uint32_t now) {
    if (e.type == kConfigureAck) {
      const auto plan = intent.sessions.find(e.session);
      if (plan == intent.sessions.end()) return fail("a session the host never configured started", 0, now, e.session);
      if (!started.insert(e.session).second) fail("a session started twice (a replayed CONFIGURE)", 0, now, e.session);
      for (uint8_t p = 0; p < kOutputPorts; ++p) {
        if (is_output(plan->second.kind[p]) && is_limited(layout, p) && !tightens(plan->second.entry[p])) {
          fail("a configuration looser than the layout was accepted", p, now, e.session);
        }
      }
      session = e.session;
      alive[e.session] = now;
    } else if (e.type == kErrHostTimeout) {
      if (e.session == session) session = 0;
    } else {
      relayout(e.layout, now);  // a layout the host stored (on_sent)
      ++relayouts;
      tear = rng.chance(4);  // a power cut while the board writes it, now and then
      tear_at = now + rng.below(30);
    }
  }

  // Whether a CONFIGURE entry only tightens the layout (0: the layout's own).
  bool tightens(const PortConfig& e) const {
    const uint32_t on = e.max_on_ms ? e.max_on_ms : layout.max_on_ms, cool = e.min_cool_ms ? e.min_cool_ms : layout.min_cool_ms;
    const uint32_t duty = e.duty_permille ? e.duty_permille : layout.duty_permille;
    return on <= layout.max_on_ms && duty <= layout.duty_permille &&
           uint64_t{cool} * layout.max_on_ms >= uint64_t{layout.min_cool_ms} * on;
  }

  static bool same(const Layout& a, const Layout& b) { return memcmp(&a, &b, sizeof a) == 0; }

  // The limits in force on a port now: the running session's entry for it, else the layout's ceilings.
  Limits limits(uint8_t p) const {
    Limits l{layout.max_on_ms, layout.min_cool_ms, layout.duty_permille};
    const auto it = intent.sessions.find(session);
    if (session == 0 || it == intent.sessions.end() || it->second.kind[p] == kNone) return l;
    const PortConfig& e = it->second.entry[p];
    if (e.max_on_ms) l.max_on_ms = e.max_on_ms;
    if (e.min_cool_ms) l.min_cool_ms = e.min_cool_ms;
    if (e.duty_permille) l.duty_permille = e.duty_permille;
    return l;
  }

  // After the polls of board time `now`: the pins hold until now + 1.
  void tick(const Board& b, const MemoryHal& hal, uint32_t now) {
    ++ms;
    const auto plan = intent.sessions.find(session);
    const bool running = session != 0 && plan != intent.sessions.end();
    const uint32_t silent = running ? now - alive[session] : 0;
    const size_t slot = ring_at++ % layout.window_ms;
    for (uint8_t p = 0; p < kOutputPorts; ++p) {
      Port& s = ports[p];
      const uint16_t level = hal.level(p) > peak[p] ? hal.level(p) : peak[p];
      peak[p] = hal.level(p);  // it starts the next millisecond at this level
      // While the rig makes this port's writes fail, the board can only retry: it is not to blame.
      const bool excused = hal.failed_recently(p, now);
      if (level > 0 && !excused) {
        if (!running) fail("driven outside a current session", p, now, session);
        else if (plan->second.kind[p] == kNone) fail("driven though its session did not configure it", p, now, session);
        else if (silent > plan->second.host_timeout_ms + 1) fail("driven after its host went silent", p, now, silent);
      }
      if (!is_limited(layout, p)) continue;
      s.window += level;
      s.window -= s.ring[slot];
      s.ring[slot] = level;
      if (level > 0) {
        ++on_ms;
        const Limits lim = limits(p);
        if (!excused && now - s.hold_from < s.hold_ms) fail("driven during a hold", p, now, now - s.hold_from);
        // Back from a pause of the output-enable: the wire was off meanwhile. A
        // pause as long as the rest its on-period owed may count as that rest
        // (as the board counts it for the port whose write failed); a shorter
        // one only continues the on-period.
        if (s.paused && now - s.paused_at >= owed_for(s)) end_period(s, s.paused_at);
        s.paused = false;
        if (!s.on) {
          if (!excused && !s.ended && now - s.off_at < s.owed) fail("cool-down cut short", p, now, now - s.off_at);
          s.on = true;
          s.heat = 0;
          s.lim = lim;
        }
        if (running) s.lim = lim;
        s.heat += level;
        const uint64_t max_window = uint64_t{s.lim.duty_permille} * layout.window_ms * kFullValue / 1000;
        if (!excused && s.heat > uint64_t{s.lim.max_on_ms} * kFullValue) fail("on-time limit exceeded", p, now, s.heat);
        if (!excused && s.window > max_window) fail("duty limit exceeded", p, now, s.window);
      } else if (s.on && hal.pins[p] > 0 && !hal.enabled && p >= kNativePwmPorts) {  // paused, not ended: the pin still asks for power
        if (!s.paused) s.paused_at = now;
        s.paused = true;
      } else if (s.on) {
        end_period(s, s.paused ? s.paused_at : now);  // the wire has been off since the pause began
      }
    }
    for (const Event& e : events) apply(e, now);
    events.clear();
    const Layout& found = b.layout();
    if (!same(found, layout)) {
      fail("the board's layout is none the host stored", 0, now, found.free_mask);
      use(found);  // one report, not one per millisecond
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
  static Checker checker;
  hal.on_send = [](const uint8_t* b, size_t n) {
    checker.on_sent(b, n);
    to_host.send(b, n, hal.clock);
  };
  hal.on_output = [](uint8_t port, uint16_t level) { checker.touch(port, level); };
  hal.on_storage = [](size_t addr) { checker.on_storage(addr); };
  alignas(Board) static unsigned char storage[sizeof(Board)];
  Board* board = new (storage) Board(hal);
  board->begin();
  checker.build = checker.layout = hal.layout;
  checker.disk.assign(1, hal.layout);
  checker.reset(*board, hal.clock);
  uint64_t resets = 0, tears = 0, unplugs = 0, no_enable = 0, stuck = 0;
  uint32_t replug_at = 0;
  for (uint64_t t = 0; t < total_ms; ++t) {
    const uint32_t now = hal.clock;
    const bool tear = checker.tear && now == checker.tear_at;
    if (tear || rng.chance(200000)) {  // a watchdog reset or a power cut: the pins drop, the board boots again
      board->~Board();
      for (uint16_t& pin : hal.pins) pin = 0;
      hal.enabled = true;
      hal.has_enable = !rng.chance(3);  // now and then a board without the output-enable wired
      no_enable += !hal.has_enable;
      board = new (storage) Board(hal);
      board->begin();
      checker.reset(*board, now);
      ++resets;
      tears += tear;
    }
    if (rng.chance(30000)) {  // a PCA9685 channel that stops acknowledging for a while
      const uint32_t p = kNativePwmPorts + rng.below(kOutputPorts - kNativePwmPorts);
      hal.burst_from[p] = now;
      hal.burst_ms[p] = 1 + rng.below(3000);
      ++stuck;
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
    checker.on_delivered(in, now);
    hal.in.insert(hal.in.end(), in.begin(), in.end());
    for (uint32_t k = 1 + rng.below(3); k > 0 || !hal.in.empty(); k = k > 0 ? k - 1 : 0) board->poll();
    checker.tick(*board, hal, now);
    hal.clock = now + 1;
  }
  printf("board_hours %.2f start_ms %s resets %llu tears %llu no_enable %llu unplugs %llu sessions %zu configures %llu "
         "refused %llu layouts %llu relayouts %llu rescaled %llu strangers %llu stuck %llu frames %llu replays %llu dropped %llu flipped %llu "
         "on_ms %llu violations %llu\n",
         static_cast<double>(total_ms) / 3.6e6, argc > 3 ? argv[3] : "0", static_cast<unsigned long long>(resets),
         static_cast<unsigned long long>(tears), static_cast<unsigned long long>(no_enable), static_cast<unsigned long long>(unplugs), checker.started.size(),
         static_cast<unsigned long long>(host.configures), static_cast<unsigned long long>(host.refused),
         static_cast<unsigned long long>(host.layouts), static_cast<unsigned long long>(checker.relayouts),
         static_cast<unsigned long long>(checker.rescaled), static_cast<unsigned long long>(host.strangers),
         static_cast<unsigned long long>(stuck), static_cast<unsigned long long>(host.frames),
         static_cast<unsigned long long>(host.replays),
         static_cast<unsigned long long>(to_board.dropped + to_host.dropped),
         static_cast<unsigned long long>(to_board.flipped + to_host.flipped),
         static_cast<unsigned long long>(checker.on_ms), static_cast<unsigned long long>(checker.violations));
  return checker.violations ? 1 : 0;
}
