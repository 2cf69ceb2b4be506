#include "board.h"

namespace sculptor {

namespace {

constexpr uint32_t kSaveEveryMs = 10u * 60u * 1000u;  // and whenever the host goes silent

bool in_range(uint32_t v, const Range& r) { return v == 0 || (v >= r.lo && v <= r.hi); }
uint32_t or_default(uint32_t v, const Range& r) { return v == 0 ? r.fallback : v; }

}  // namespace

void Board::begin() {
  for (uint8_t p = 0; p < kOutputPorts; ++p) hal_.write_output(p, 0);
  hal_.watchdog_begin(kWatchdogMs);
  const uint32_t now = hal_.millis();
  last_rx_ = last_enforce_ = sweep_start_ = saved_at_ = now;
  hal_.note("boot", hal_.reset_cause());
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
  if (state_ == kStateRunning && now - last_rx_ > host_timeout_ms_) {
    state_ = kStateSafe;
    ++host_timeouts_;
    flags_ |= kFlagTimedOut;
    hal_.note("safe", now - last_rx_);
    send_error(kErrHostTimeout, 0, kUnsolicitedSeq);
    unsaved_ = true;
    saved_at_ = now - kSaveEveryMs;  // the show may be over: save now
  }
  enforce(now);
  sample(now);
  if (unsaved_ && now - saved_at_ >= kSaveEveryMs) {
    store_.save(hal_, counters_);
    unsaved_ = false;
    saved_at_ = now;
  }
  store_.poll(hal_);
}

bool Board::busy() const { return next_sample_ < kPortCount || store_.busy(); }

void Board::handle(const Frame& f) {
  const bool empty = f.length == 0;
  switch (f.type) {
    case kIdentifyReq:
      if (!empty) break;
      last_rx_ = hal_.millis();
      return on_identify(f.seq);
    case kConfigure:
      return on_configure(f);
    case kWrite:
      return on_write(f);
    case kHeartbeat:
      if (!empty) break;
      last_rx_ = hal_.millis();
      return on_heartbeat(f.seq);
    case kCountersReq:
      if (!empty) break;
      last_rx_ = hal_.millis();
      return on_counters(f.seq);
    case kCountersReset:
      return on_counters_reset(f);
    default:  // a board -> host type: not a request the board serves
      return send_error(kErrUnknownType, f.type, f.seq);
  }
  decoder_.reject_payload();
  send_error(kErrBadPayload, f.type, f.seq);
}

void Board::on_rejected() {
  const Reject why = decoder_.reject();
  if (why == Reject::kUnknownType) return send_error(kErrUnknownType, decoder_.frame().type, decoder_.frame().seq);
  if (why == Reject::kVersion) return send_error(kErrVersionMismatch, kProtocolVersion, decoder_.frame().seq);
  send_error(kErrBadFrame, static_cast<uint8_t>(why), kUnsolicitedSeq);
}

void Board::on_identify(uint16_t seq) {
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
  reply(kIdentify, seq, m);
}

void Board::on_configure(const Frame& f) {
  Configure c;
  Reader r(f.payload, f.length);
  if (!parse(r, c)) {
    decoder_.reject_payload();
    return send_error(kErrBadPayload, f.type, f.seq);
  }
  const uint32_t now = hal_.millis();
  last_rx_ = now;
  uint8_t bad = 0;
  if (!validate(c, &bad)) return send_error(kErrConfigInvalid, bad, f.seq);
  apply(c, now);
  reply(kConfigureAck, f.seq, ConfigureAck{n_outputs_, n_input_words_});
}

bool Board::validate(const Configure& c, uint8_t* bad) const {
  *bad = 0xFF;
  if (!in_range(c.host_timeout_ms, kHostTimeoutMs) || !in_range(c.sample_period_ms, kSamplePeriodMs)) return false;
  uint64_t seen = 0;
  for (uint8_t i = 0; i < c.n; ++i) {
    const PortConfig& p = c.ports[i];
    *bad = i;
    if (p.kind != kNone && !port_supports(p.port, p.kind)) return false;
    if (p.port < 32 && (hal_.sma_ports() >> p.port & 1) && p.kind != kSma) return false;
    if (p.port < kPortCount && (seen >> p.port & 1)) return false;
    if (p.port < kPortCount) seen |= uint64_t{1} << p.port;
    if (p.kind == kSma && !(in_range(p.max_on_ms, kSmaMaxOnMs) && in_range(p.min_cool_ms, kSmaMinCoolMs) &&
                            in_range(p.duty_permille, kSmaDutyPermille) &&
                            in_range(p.duty_window_ms, kSmaDutyWindowMs))) {
      return false;
    }
  }
  return true;
}

void Board::apply(const Configure& c, uint32_t now) {
  all_safe();
  for (uint8_t p = 0; p < kPortCount; ++p) kind_[p] = kNone;
  host_timeout_ms_ = or_default(c.host_timeout_ms, kHostTimeoutMs);
  sample_period_ms_ = or_default(c.sample_period_ms, kSamplePeriodMs);
  for (uint8_t i = 0; i < c.n; ++i) {
    const PortConfig& p = c.ports[i];
    if (p.kind == kNone) continue;
    kind_[p.port] = p.kind;
    if (p.kind == kSma) {
      limiter_[p.port].configure({or_default(p.max_on_ms, kSmaMaxOnMs), or_default(p.min_cool_ms, kSmaMinCoolMs),
                              or_default(p.duty_permille, kSmaDutyPermille),
                              or_default(p.duty_window_ms, kSmaDutyWindowMs)},
                             now);
    }
  }
  n_outputs_ = n_input_words_ = 0;
  for (uint8_t p = 0; p < kPortCount; ++p) {
    if (is_output(kind_[p])) ++n_outputs_;
    word_at_[p] = n_input_words_;
    n_input_words_ = static_cast<uint8_t>(n_input_words_ + input_words(kind_[p]));
  }
  for (uint16_t& w : words_) w = 0;
  state_ = kStateRunning;
  flags_ = 0;
  last_rx_ = now;
  sweep_start_ = now;
  next_sample_ = kFirstAdcPort;
}

void Board::on_write(const Frame& f) {
  Write m;
  Reader r(f.payload, f.length);
  if (!parse(r, m)) {
    decoder_.reject_payload();
    return send_error(kErrBadPayload, f.type, f.seq);
  }
  const uint32_t now = hal_.millis();
  last_rx_ = now;
  if (state_ == kStateUnconfigured) return send_error(kErrNotConfigured, 0, f.seq);
  if (m.values.n != n_outputs_) return send_error(kErrWriteCount, n_outputs_, f.seq);
  for (uint8_t i = 0; i < m.values.n; ++i) {
    if (m.values.w[i] > kMaxValue) return send_error(kErrValueRange, i, f.seq);
  }
  uint8_t i = 0;
  for (uint8_t p = 0; p < kOutputPorts; ++p) {
    if (is_output(kind_[p])) requested_[p] = m.values.w[i++];
  }
  state_ = kStateRunning;
  enforce(now);
  Inputs in;
  in.board_ms = now;
  in.flags = flags_;
  for (uint8_t p = 0; p < kOutputPorts; ++p) {
    if (kind_[p] == kSma && limiter_[p].limited()) in.flags |= kFlagLimited;
  }
  in.words.n = n_input_words_;
  for (uint8_t k = 0; k < n_input_words_; ++k) in.words.w[k] = words_[k];
  flags_ = 0;
  reply(kInputs, f.seq, in);
}

void Board::on_heartbeat(uint16_t seq) { reply(kHeartbeatAck, seq, HeartbeatAck{hal_.millis(), state_}); }

void Board::on_counters(uint16_t seq) {
  Counters m;
  m.uptime_ms = hal_.millis();
  m.frames_ok = decoder_.stats.ok;
  m.frames_bad = decoder_.stats.rejected();
  m.host_timeouts = host_timeouts_;
  m.tx_dropped = tx_dropped_;
  m.n = 0;
  for (uint8_t p = 0; p < kOutputPorts; ++p) {
    const OutputCounters& c = counters_[p];
    if (!is_output(kind_[p]) && c.activations == 0 && c.on_ms == 0 && c.limit_hits == 0) continue;
    m.actuators[m.n++] = {p, kind_[p], c.activations, c.on_ms, c.limit_hits};
  }
  reply(kCounters, seq, m);
}

void Board::on_counters_reset(const Frame& f) {
  CountersReset m;
  Reader r(f.payload, f.length);
  if (!parse(r, m)) {
    decoder_.reject_payload();
    return send_error(kErrBadPayload, f.type, f.seq);
  }
  last_rx_ = hal_.millis();
  if (m.port >= kOutputPorts && m.port != 0xFF) return send_error(kErrValueRange, m.port, f.seq);
  for (uint8_t p = 0; p < kOutputPorts; ++p) {
    if (m.port == 0xFF || m.port == p) counters_[p] = {0, 0, 0};
  }
  store_.save(hal_, counters_);
  hal_.note("counters_reset", m.port);
  on_counters(f.seq);
}

template <typename M>
void Board::reply(uint8_t type, uint16_t seq, const M& m) {
  uint8_t payload[kMaxPayload];
  Writer w(payload, sizeof payload);
  put(w, m);
  send(type, seq, payload, w.size());
}

void Board::send(uint8_t type, uint16_t seq, const uint8_t* payload, size_t n) {
  const size_t len = encode_frame(type, seq, payload, n, tx_);
  if (len == 0 || !hal_.serial_write(tx_, len)) ++tx_dropped_;
}

void Board::send_error(uint8_t code, uint8_t detail, uint16_t ref_seq) {
  reply(kError, ref_seq, ErrorMsg{code, detail, ref_seq});
}

void Board::all_safe() {
  for (uint8_t p = 0; p < kOutputPorts; ++p) {
    requested_[p] = 0;
    drive(p, 0);
  }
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
    if (kind_[p] == kSma) {
      v = limiter_[p].step(v, now);
      if (limiter_[p].hits() != seen_hits_[p]) {
        c.limit_hits += limiter_[p].hits() - seen_hits_[p];
        seen_hits_[p] = limiter_[p].hits();
        hal_.note("limit", p);
      }
    }
    drive(p, v);
  }
}

void Board::drive(uint8_t port, uint16_t value) {
  if (value == driven_[port]) return;
  if (driven_[port] == 0) ++counters_[port].activations;
  driven_[port] = value;
  hal_.write_output(port, value);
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
