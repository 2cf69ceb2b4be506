#include "messages.h"

namespace sculptor {

namespace {

bool parse_words(Reader& r, Words& m) {
  m.n = r.u8();
  if (m.n > kMaxWords) return false;
  for (uint8_t i = 0; i < m.n; ++i) m.w[i] = r.u16();
  return r.ok();
}

void put_words(Writer& w, const Words& m) {
  w.u8(m.n);
  for (uint8_t i = 0; i < m.n; ++i) w.u16(m.w[i]);
}

void read_layout(Reader& r, Layout& l) {
  l.free_mask = r.u32();
  l.max_on_ms = r.u16();
  l.min_cool_ms = r.u16();
  l.duty_permille = r.u16();
  l.window_ms = r.u16();
}

void write_layout(Writer& w, const Layout& l) {
  w.u32(l.free_mask);
  w.u16(l.max_on_ms);
  w.u16(l.min_cool_ms);
  w.u16(l.duty_permille);
  w.u16(l.window_ms);
}

}  // namespace

bool parse(Reader& r, Identify& m) {
  m.protocol_version = r.u8();
  m.fw_major = r.u8();
  m.fw_minor = r.u8();
  m.fw_patch = r.u8();
  m.capabilities = r.u16();
  m.reset_cause = r.u8();
  m.id_len = r.u8();
  if (m.id_len > kMaxBoardId) return false;
  const uint8_t* id = r.bytes(m.id_len);
  if (id == nullptr) return false;
  for (uint8_t i = 0; i < m.id_len; ++i) {
    if (id[i] < 0x20 || id[i] > 0x7E) return false;
    m.board_id[i] = static_cast<char>(id[i]);
  }
  m.board_id[m.id_len] = '\0';
  m.n_ports = r.u8();
  if (m.n_ports > kMaxEntries) return false;
  for (uint8_t i = 0; i < m.n_ports; ++i) {
    m.ports[i].kinds = r.u8();
    m.ports[i].bits = r.u8();
  }
  m.challenge = r.u32();
  return r.done();
}

bool parse(Reader& r, Configure& m) {
  m.challenge = r.u32();
  m.host_timeout_ms = r.u16();
  m.sample_period_ms = r.u16();
  m.n = r.u8();
  if (m.n > kMaxEntries) return false;
  for (uint8_t i = 0; i < m.n; ++i) {
    PortConfig& p = m.ports[i];
    p.port = r.u8();
    p.kind = r.u8();
    p.max_on_ms = r.u16();
    p.min_cool_ms = r.u32();
    p.duty_permille = r.u16();
  }
  return r.done();
}

bool parse(Reader& r, ConfigureAck& m) {
  m.n_outputs = r.u8();
  m.n_input_words = r.u8();
  return r.done();
}

bool parse(Reader& r, Write& m) { return parse_words(r, m.values) && r.done(); }

bool parse(Reader& r, Inputs& m) {
  m.board_ms = r.u32();
  m.flags = r.u8();
  return parse_words(r, m.words) && r.done();
}

bool parse(Reader& r, HeartbeatAck& m) {
  m.board_ms = r.u32();
  m.state = r.u8();
  return r.done();
}

bool parse(Reader& r, Counters& m) {
  m.uptime_ms = r.u32();
  m.frames_ok = r.u32();
  m.frames_bad = r.u32();
  m.host_timeouts = r.u32();
  m.tx_dropped = r.u32();
  m.output_faults = r.u32();
  m.n = r.u8();
  if (m.n > kMaxEntries) return false;
  for (uint8_t i = 0; i < m.n; ++i) {
    ActuatorCounters& a = m.actuators[i];
    a.port = r.u8();
    a.kind = r.u8();
    a.activations = r.u32();
    a.on_ms = r.u32();
    a.limit_hits = r.u32();
    a.hold_ms = r.u32();
  }
  return r.done();
}

bool parse(Reader& r, CountersReset& m) {
  m.port = r.u8();
  return r.done();
}

bool parse(Reader& r, LayoutMsg& m) {
  m.source = r.u8();
  read_layout(r, m.layout);
  return r.done();
}

bool parse(Reader& r, LayoutSet& m) {
  m.op = r.u8();
  read_layout(r, m.layout);
  m.challenge = r.u32();
  return r.done();
}

bool parse(Reader& r, ErrorMsg& m) {
  m.code = r.u8();
  m.detail = r.u8();
  m.ref_seq = r.u16();
  return r.done();
}

void put(Writer& w, const Identify& m) {
  w.u8(m.protocol_version);
  w.u8(m.fw_major);
  w.u8(m.fw_minor);
  w.u8(m.fw_patch);
  w.u16(m.capabilities);
  w.u8(m.reset_cause);
  w.u8(m.id_len);
  w.bytes(reinterpret_cast<const uint8_t*>(m.board_id), m.id_len);
  w.u8(m.n_ports);
  for (uint8_t i = 0; i < m.n_ports; ++i) {
    w.u8(m.ports[i].kinds);
    w.u8(m.ports[i].bits);
  }
  w.u32(m.challenge);
}

void put(Writer& w, const Configure& m) {
  w.u32(m.challenge);
  w.u16(m.host_timeout_ms);
  w.u16(m.sample_period_ms);
  w.u8(m.n);
  for (uint8_t i = 0; i < m.n; ++i) {
    const PortConfig& p = m.ports[i];
    w.u8(p.port);
    w.u8(p.kind);
    w.u16(p.max_on_ms);
    w.u32(p.min_cool_ms);
    w.u16(p.duty_permille);
  }
}

void put(Writer& w, const ConfigureAck& m) {
  w.u8(m.n_outputs);
  w.u8(m.n_input_words);
}

void put(Writer& w, const Write& m) { put_words(w, m.values); }

void put(Writer& w, const Inputs& m) {
  w.u32(m.board_ms);
  w.u8(m.flags);
  put_words(w, m.words);
}

void put(Writer& w, const HeartbeatAck& m) {
  w.u32(m.board_ms);
  w.u8(m.state);
}

void put(Writer& w, const Counters& m) {
  w.u32(m.uptime_ms);
  w.u32(m.frames_ok);
  w.u32(m.frames_bad);
  w.u32(m.host_timeouts);
  w.u32(m.tx_dropped);
  w.u32(m.output_faults);
  w.u8(m.n);
  for (uint8_t i = 0; i < m.n; ++i) {
    const ActuatorCounters& a = m.actuators[i];
    w.u8(a.port);
    w.u8(a.kind);
    w.u32(a.activations);
    w.u32(a.on_ms);
    w.u32(a.limit_hits);
    w.u32(a.hold_ms);
  }
}

void put(Writer& w, const CountersReset& m) { w.u8(m.port); }

void put(Writer& w, const LayoutMsg& m) {
  w.u8(m.source);
  write_layout(w, m.layout);
}

void put(Writer& w, const LayoutSet& m) {
  w.u8(m.op);
  write_layout(w, m.layout);
  w.u32(m.challenge);
}

void put(Writer& w, const ErrorMsg& m) {
  w.u8(m.code);
  w.u8(m.detail);
  w.u16(m.ref_seq);
}

}  // namespace sculptor
