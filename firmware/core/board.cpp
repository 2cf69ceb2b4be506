#include "board.h"

namespace sculptor {

namespace {

constexpr uint32_t kSaveEveryMs = 10u * 60u * 1000u;  // and whenever the host goes silent

bool in_range(uint32_t v, const Range& r) { return v == 0 || (v >= r.lo && v <= r.hi); }
uint32_t or_default(uint32_t v, uint32_t fallback) { return v == 0 ? fallback : v; }

// A port's limits from its CONFIGURE entry: each 0 field is the layout's ceiling.
SmaLimits limits_of(const PortConfig& p, const Layout& l) {
  return {or_default(p.max_on_ms, l.max_on_ms), or_default(p.min_cool_ms, l.min_cool_ms),
          or_default(p.duty_permille, l.duty_permille), l.window_ms};
}

// A host may only tighten: a shorter on-time, a cool-down ratio at least the
// layout's (compared exactly, in integers), a lower duty.
bool tightens(const SmaLimits& s, const Layout& l) {
  return s.max_on_ms <= l.max_on_ms && s.duty_permille <= l.duty_permille &&
         uint64_t{s.min_cool_ms} * l.max_on_ms >= uint64_t{l.min_cool_ms} * s.max_on_ms;
}

// A limited port's limits under a configuration: its output entry's, else the layout's ceilings.
SmaLimits limits_for(const Configure& c, uint8_t port, const Layout& l) {
  for (uint8_t i = 0; i < c.n; ++i) {
    if (c.ports[i].port == port && is_output(c.ports[i].kind)) return limits_of(c.ports[i], l);
  }
  return ceilings(l);
}

}  // namespace

void Board::begin() {
  for (uint8_t p = 0; p < kOutputPorts; ++p) {
    if (!hal_.write_output(p, 0)) failing_ |= uint32_t{1} << p;
  }
  if (failing_ & hal_.enable_covers()) disabled_ = hal_.outputs_enable(false);
  hal_.watchdog_begin(kWatchdogMs);
  const uint32_t now = hal_.millis();
  last_rx_ = last_enforce_ = sweep_start_ = saved_at_ = now;
  hal_.note("boot", hal_.reset_cause());
  Layout stored{};
  layout_source_ = layout_store_.load(hal_, &stored);
  const Layout built = hal_.default_layout();
  if (layout_source_ == kLayoutStored) {
    layout_ = stored;
  } else if (layout_source_ == kLayoutBuild && layout_valid(built)) {
    layout_ = built;
  } else {  // a damaged stored layout: which ports it limited is lost, so every port is limited
    layout_ = kSafeLayout;
  }
  if (layout_source_ == kLayoutDamaged) hal_.note("layout_damaged", 0);
  // After any reset every limited port may still be hot, and its last duty
  // window is unknown: it stays off until both have surely passed.
  const uint32_t hold = hal_.wires_known_cold() ? 0 : boot_hold_ms(layout_);
  for (uint8_t p = 0; p < kOutputPorts; ++p) limiter_[p].reset(ceilings(layout_), now, is_limited(layout_, p) ? hold : 0);
  if (store_.load(hal_, counters_)) hal_.note("counters_loaded", 0);
}

void Board::poll() {
  hal_.watchdog_feed();
  uint8_t buf[256];
  const size_t n = hal_.serial_read(buf, sizeof buf);
  for (size_t i = 0; i < n; ++i) {
    const FrameDecoder::Result r = decoder_.push(buf[i]);
    if (r == FrameDecoder::kFrame) handle(decoder_.frame());
    if (r == FrameDecoder::kRejected) on_rejected();
  }
  const uint32_t now = hal_.millis();
  if (state_ == kStateRunning && now - last_rx_ > host_timeout_ms_) end_session(now);
  enforce(now);
  sample(now);
  if (!unsaved_) saved_at_ = now;  // a difference of recent readings: right for any uptime
  if (unsaved_ && now - saved_at_ >= kSaveEveryMs) {
    store_.save(hal_, counters_);
    unsaved_ = false;
    saved_at_ = now;
  }
  if (store_.busy()) {
    store_.poll(hal_);
  } else {
    layout_store_.poll(hal_);
  }
}

bool Board::busy() const { return next_sample_ < kPortCount || store_.busy() || layout_store_.busy(); }

void Board::end_session(uint32_t now) {
  state_ = kStateSafe;
  ++host_timeouts_;
  flags_ |= kFlagTimedOut;
  hal_.note("safe", now - last_rx_);
  send_error(kErrHostTimeout, 0, kUnsolicitedSeq, session_);
  unsaved_ = true;
  saved_at_ = now - kSaveEveryMs;  // the show may be over: save now
}

void Board::handle(const Frame& f) {
  const bool empty = f.length == 0;
  // Only valid frames of the current session are "host alive".
  const bool current = state_ == kStateRunning && f.session == session_;
  switch (f.type) {
    case kIdentifyReq:
      if (!empty) break;
      return on_identify(f);
    case kConfigure:
      return on_configure(f);
    case kWrite:
      return on_write(f);
    case kHeartbeat:
      if (!empty) break;
      if (!current) return send_error(kErrStaleSession, state_, f.seq, f.session);
      last_rx_ = hal_.millis();
      return reply(kHeartbeatAck, f, HeartbeatAck{hal_.millis(), state_});
    case kCountersReq:
      if (!empty) break;
      if (current) last_rx_ = hal_.millis();
      return on_counters(f);
    case kCountersReset:
      return on_counters_reset(f);
    case kLayoutReq:
      if (!empty) break;
      if (current) last_rx_ = hal_.millis();
      return reply(kLayout, f, LayoutMsg{layout_source_, layout_});
    case kLayoutSet:
      return on_layout_set(f);
    default:  // a board -> host type: not a request the board serves
      return send_error(kErrUnknownType, f.type, f.seq, f.session);
  }
  bad_payload(f);
}

void Board::bad_payload(const Frame& f) {
  decoder_.reject_payload();
  send_error(kErrBadPayload, f.type, f.seq, f.session);
}

void Board::on_rejected() {
  const Reject why = decoder_.reject();
  const Frame& f = decoder_.frame();
  if (why == Reject::kUnknownType) return send_error(kErrUnknownType, f.type, f.seq, f.session);
  if (why == Reject::kVersion) return send_error(kErrVersionMismatch, kProtocolVersion, f.seq, f.session);
  send_error(kErrBadFrame, static_cast<uint8_t>(why), kUnsolicitedSeq, 0);
}

void Board::on_identify(const Frame& f) {
  Identify m{};
  m.protocol_version = kProtocolVersion;
  m.fw_major = kFirmwareMajor;
  m.fw_minor = kFirmwareMinor;
  m.fw_patch = kFirmwarePatch;
  m.capabilities = hal_.capabilities();
  m.reset_cause = hal_.reset_cause();
  const char* id = hal_.board_id();
  while (m.id_len < kMaxBoardId && id[m.id_len] >= 0x20 && id[m.id_len] <= 0x7E) {
    m.board_id[m.id_len] = id[m.id_len];
    ++m.id_len;
  }
  m.n_ports = kPortCount;
  for (uint8_t p = 0; p < kPortCount; ++p) {
    const PortDesc d = port_desc(p);
    m.ports[p] = {d.kinds, d.bits};
  }
  challenge_ = hal_.random32();
  if (challenge_ == 0) challenge_ = 1;
  challenge_open_ = true;
  m.challenge = challenge_;
  reply(kIdentify, f, m);
}

void Board::on_configure(const Frame& f) {
  Configure c;
  Reader r(f.payload, f.length);
  if (!parse(r, c)) return bad_payload(f);
  // A CONFIGURE must answer the latest IDENTIFY: a late one of an old link cannot start a session.
  if (!take_challenge(c.challenge)) return send_error(kErrBadChallenge, 0, f.seq, f.session);
  uint8_t bad = 0;
  if (!validate(c, &bad)) return send_error(kErrConfigInvalid, bad, f.seq, f.session);
  apply(c, f.session, hal_.millis());
  reply(kConfigureAck, f, ConfigureAck{n_outputs_, n_input_words_});
}

bool Board::validate(const Configure& c, uint8_t* bad) const {
  *bad = 0xFF;
  if (!in_range(c.host_timeout_ms, kHostTimeoutMs) || !in_range(c.sample_period_ms, kSamplePeriodMs)) return false;
  uint64_t seen = 0;
  for (uint8_t i = 0; i < c.n; ++i) {
    const PortConfig& p = c.ports[i];
    *bad = i;
    if (p.kind != kNone && !port_supports(p.port, p.kind)) return false;
    if (p.port < kPortCount && (seen >> p.port & 1)) return false;
    if (p.port < kPortCount) seen |= uint64_t{1} << p.port;
    if (p.kind == kSma && !is_limited(layout_, p.port)) return false;  // the layout says no wire is there
    if (is_output(p.kind) && is_limited(layout_, p.port) && !tightens(limits_of(p, layout_), layout_)) return false;
  }
  return true;
}

bool Board::take_challenge(uint32_t challenge) {
  if (!challenge_open_ || challenge != challenge_) return false;
  challenge_open_ = false;  // single use: a duplicate or replay of the same request is refused
  return true;
}

void Board::apply(const Configure& c, uint32_t session, uint32_t now) {
  // Every output to its safe state first, through the limiters like any other
  // cut, so a wire switched off here owes its rest.
  for (uint16_t& r : requested_) r = 0;
  enforce(now);
  for (uint8_t p = 0; p < kPortCount; ++p) kind_[p] = kNone;
  host_timeout_ms_ = or_default(c.host_timeout_ms, kHostTimeoutMs.fallback);
  sample_period_ms_ = or_default(c.sample_period_ms, kSamplePeriodMs.fallback);
  for (uint8_t i = 0; i < c.n; ++i) {
    if (c.ports[i].kind != kNone) kind_[c.ports[i].port] = c.ports[i].kind;  // a "none" entry may name any port
  }
  for (uint8_t p = 0; p < kOutputPorts; ++p) {
    if (is_limited(layout_, p)) limiter_[p].set_limits(limits_for(c, p, layout_));  // a free port's limiter is unused
  }
  n_outputs_ = n_input_words_ = 0;
  for (uint8_t p = 0; p < kPortCount; ++p) {
    if (is_output(kind_[p])) ++n_outputs_;
    word_at_[p] = n_input_words_;
    n_input_words_ = static_cast<uint8_t>(n_input_words_ + input_words(kind_[p]));
  }
  for (uint16_t& w : words_) w = 0;
  state_ = kStateRunning;
  session_ = session;
  hal_.note("session", session);
  flags_ = 0;
  last_rx_ = now;
  sweep_start_ = now;
  next_sample_ = kFirstAdcPort;
}

void Board::on_write(const Frame& f) {
  Write m;
  Reader r(f.payload, f.length);
  if (!parse(r, m)) return bad_payload(f);
  if (state_ != kStateRunning || f.session != session_) {
    if (state_ == kStateUnconfigured) return send_error(kErrNotConfigured, 0, f.seq, f.session);
    return send_error(kErrStaleSession, state_, f.seq, f.session);
  }
  if (m.values.n != n_outputs_) return send_error(kErrWriteCount, n_outputs_, f.seq, f.session);
  for (uint8_t i = 0; i < m.values.n; ++i) {
    if (m.values.w[i] > kMaxValue) return send_error(kErrValueRange, i, f.seq, f.session);
  }
  const uint32_t now = hal_.millis();
  last_rx_ = now;  // only a WRITE the board applies is the host alive: a refused one leaves the outputs as they were
  uint8_t i = 0;
  for (uint8_t p = 0; p < kOutputPorts; ++p) {
    if (is_output(kind_[p])) requested_[p] = m.values.w[i++];
  }
  enforce(now);
  Inputs in;
  in.board_ms = now;
  in.flags = flags_;
  for (uint8_t p = 0; p < kOutputPorts; ++p) {
    if (is_output(kind_[p]) && is_limited(layout_, p) && limiter_[p].limited()) in.flags |= kFlagLimited;
  }
  if (failing_) in.flags |= kFlagOutputFault;
  in.words.n = n_input_words_;
  for (uint8_t k = 0; k < n_input_words_; ++k) in.words.w[k] = words_[k];
  flags_ = 0;
  reply(kInputs, f, in);
}

void Board::on_counters(const Frame& f) {
  Counters m;
  m.uptime_ms = hal_.millis();
  m.frames_ok = decoder_.stats.ok;
  m.frames_bad = decoder_.stats.rejected();
  m.host_timeouts = host_timeouts_;
  m.tx_dropped = tx_dropped_;
  m.output_faults = output_faults_;
  m.n = 0;
  for (uint8_t p = 0; p < kOutputPorts; ++p) {
    const OutputCounters& c = counters_[p];
    const uint32_t hold = is_limited(layout_, p) ? limiter_[p].cool_left() : 0;
    if (!is_output(kind_[p]) && c.activations == 0 && c.on_ms == 0 && c.limit_hits == 0 && hold == 0) continue;
    m.actuators[m.n++] = {p, kind_[p], c.activations, c.on_ms, c.limit_hits, hold};
  }
  reply(kCounters, f, m);
}

void Board::on_counters_reset(const Frame& f) {
  CountersReset m;
  Reader r(f.payload, f.length);
  if (!parse(r, m)) return bad_payload(f);
  if (m.port >= kOutputPorts && m.port != 0xFF) return send_error(kErrValueRange, m.port, f.seq, f.session);
  if (state_ == kStateRunning && f.session == session_) last_rx_ = hal_.millis();
  for (uint8_t p = 0; p < kOutputPorts; ++p) {
    if (m.port == 0xFF || m.port == p) counters_[p] = {0, 0, 0};
  }
  store_.save(hal_, counters_);
  hal_.note("counters_reset", m.port);
  on_counters(f);
}

void Board::on_layout_set(const Frame& f) {
  LayoutSet m;
  Reader r(f.payload, f.length);
  if (!parse(r, m) || m.op > 1) return bad_payload(f);
  // The limits of a running show never change under it.
  if (state_ == kStateRunning) return send_error(kErrSessionRunning, 0, f.seq, f.session);
  // Which ports are limited changes only for the host that identified the board
  // last, once: not for any program that can open the port, nor a late frame.
  if (!take_challenge(m.challenge)) return send_error(kErrBadChallenge, 0, f.seq, f.session);
  Layout next = m.layout;
  if (m.op == 1) {
    const Layout built = hal_.default_layout();
    next = layout_valid(built) ? built : kSafeLayout;
    layout_store_.clear();
    layout_source_ = kLayoutBuild;
  } else {
    if (!layout_valid(next)) return send_error(kErrConfigInvalid, 0xFF, f.seq, f.session);
    layout_store_.save(next);
    layout_source_ = kLayoutStored;
  }
  use_layout(next, hal_.millis());
  hal_.note("layout", layout_.free_mask);
  reply(kLayout, f, LayoutMsg{layout_source_, layout_});
}

void Board::use_layout(const Layout& next, uint32_t now) {
  for (uint8_t p = 0; p < kOutputPorts; ++p) {
    if (!is_limited(next, p)) continue;
    if (!is_limited(layout_, p)) {  // it just became limited and may be hot: held off as after a reset
      limiter_[p].reset(ceilings(next), now, boot_hold_ms(next));
      continue;
    }
    // It owes at least the rest it owed, rescaled if the new cool-down per on-time is longer.
    limiter_[p].set_limits(ceilings(next));
    if (next.window_ms != layout_.window_ms) {
      // Its duty window cannot be carried over to spans of another length: held
      // off as after a reset, and never for less than the rest it still owes.
      const uint32_t owed = limiter_[p].cool_left(), hold = boot_hold_ms(next);
      limiter_[p].reset(ceilings(next), now, owed > hold ? owed : hold);
    }
  }
  layout_ = next;
}

template <typename M>
void Board::reply(uint8_t type, const Frame& to, const M& m) {
  uint8_t payload[kMaxPayload];
  Writer w(payload, sizeof payload);
  put(w, m);
  send(type, to.seq, to.session, payload, w.size());
}

void Board::send(uint8_t type, uint16_t seq, uint32_t session, const uint8_t* payload, size_t n) {
  const size_t len = encode_frame(type, seq, session, payload, n, tx_);
  if (len == 0 || !hal_.serial_write(tx_, len)) ++tx_dropped_;
}

void Board::send_error(uint8_t code, uint8_t detail, uint16_t ref_seq, uint32_t session) {
  uint8_t payload[4];
  Writer w(payload, sizeof payload);
  put(w, ErrorMsg{code, detail, ref_seq});
  send(kError, ref_seq, session, payload, w.size());
}

void Board::enforce(uint32_t now) {
  const uint32_t dt = now - last_enforce_;
  last_enforce_ = now;
  for (uint8_t p = 0; p < kOutputPorts; ++p) {
    OutputCounters& c = counters_[p];
    if (driven_[p] > 0 && dt > 0) {
      c.on_ms += dt;
      unsaved_ = true;
    }
    uint16_t v = (state_ == kStateRunning && is_output(kind_[p])) ? requested_[p] : 0;
    const bool limited = is_limited(layout_, p);
    if (limited) {
      v = limiter_[p].decide(v, now);
      if (limiter_[p].hits() != seen_hits_[p]) {
        c.limit_hits += limiter_[p].hits() - seen_hits_[p];
        seen_hits_[p] = limiter_[p].hits();
        hal_.note("limit", p);
      }
    }
    const uint16_t level = drive(p, v);
    if (limited) limiter_[p].settle(level);  // a cut whose write failed is no rest yet
  }
  if (disabled_ && (failing_ & hal_.enable_covers()) == 0) {  // every switched port written as decided again
    disabled_ = !hal_.outputs_enable(true);
    hal_.note("outputs_enabled", 0);
  }
}

uint16_t Board::drive(uint8_t port, uint16_t value) {
  const uint32_t bit = uint32_t{1} << port;
  if (value == driven_[port] && !(failing_ & bit)) return value;
  if (!hal_.write_output(port, value)) {  // retried on every pass until it reaches the hardware
    if (!(failing_ & bit)) {
      ++output_faults_;
      hal_.note("output_fault", port);
    }
    failing_ |= bit;
    flags_ |= kFlagOutputFault;
    const bool switchable = hal_.enable_covers() & bit;
    if (!disabled_ && switchable && hal_.outputs_enable(false)) {
      disabled_ = true;
      hal_.note("outputs_disabled", port);
    }
    // The output kept its last level, unless the output-enable holds it off.
    return disabled_ && switchable ? 0 : driven_[port];
  }
  failing_ &= ~bit;
  if (driven_[port] == 0 && value > 0) ++counters_[port].activations;
  driven_[port] = value;
  return value;  // while the output-enable is off this overstates the level: the limiter then charges more, never less
}

void Board::sample(uint32_t now) {
  if (state_ == kStateUnconfigured) return;
  if (next_sample_ >= kPortCount) {
    if (now - sweep_start_ < sample_period_ms_) return;
    sweep_start_ = now;
    next_sample_ = kFirstAdcPort;
  }
  for (uint8_t budget = 4; budget > 0 && next_sample_ < kPortCount; ++next_sample_) {
    const uint8_t p = next_sample_;
    if (input_words(kind_[p]) == 0) continue;
    uint16_t w[3];
    if (hal_.read_input(p, kind_[p], w)) {
      for (uint8_t k = 0; k < input_words(kind_[p]); ++k) words_[word_at_[p] + k] = w[k];
    } else {
      flags_ |= kFlagSensorFault;
    }
    --budget;
  }
}

}  // namespace sculptor
