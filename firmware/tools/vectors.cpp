// Checks the C++ core against the shared vectors in tests/vectors/: the same
// CRCs, COBS encodings, frames (decoded to the same canonical text and
// re-encoded to the same bytes) and rejects (for the same reason) as the
// Python codec. Usage: fw-vectors DIR; prints one line per case, exit 1 on any
// failure. fw-vectors --stream prints the decoder's counts for stdin's bytes.
#include <stdio.h>

#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "../core/cobs.h"
#include "../core/crc32.h"
#include "../core/frame.h"
#include "../core/messages.h"

using namespace sculptor;

namespace {

using Bytes = std::vector<uint8_t>;

Bytes unhex(const std::string& s) {
  Bytes out;
  if (s == "-") return out;
  for (size_t i = 0; i + 1 < s.size(); i += 2) out.push_back(static_cast<uint8_t>(std::stoul(s.substr(i, 2), nullptr, 16)));
  return out;
}

std::vector<std::vector<std::string>> rows(const std::string& path) {
  std::vector<std::vector<std::string>> out;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> cols;
    std::stringstream ss(line);
    std::string col;
    while (std::getline(ss, col, '\t')) cols.push_back(col);
    out.push_back(cols);
  }
  return out;
}

struct Text {
  std::string s;
  Text& f(const char* name, uint64_t v) {
    s += std::string(" ") + name + "=" + std::to_string(v);
    return *this;
  }
  Text& raw(const char* name, const std::string& v) {
    s += std::string(" ") + name + "=" + v;
    return *this;
  }
};

std::string join(const std::vector<uint64_t>& v) {
  std::string s;
  for (size_t i = 0; i < v.size(); ++i) s += (i ? "," : "") + std::to_string(v[i]);
  return s;
}

std::string words(const Words& w) { return join(std::vector<uint64_t>(w.w, w.w + w.n)); }

Text& layout_fields(Text& t, const Layout& l) {
  t.f("free_mask", l.free_mask).f("max_on_ms", l.max_on_ms).f("min_cool_ms", l.min_cool_ms);
  return t.f("duty_permille", l.duty_permille).f("window_ms", l.window_ms);
}

// Decodes a frame's payload, prints it as protocol.describe() does and re-serialises it.
bool describe(const Frame& fr, std::string* text, Bytes* payload) {
  static const char* const kNames[] = {"identify_req",   "identify",   "configure",  "configure_ack", "write",
                                       "inputs",         "heartbeat",  "heartbeat_ack", "counters_req", "counters",
                                       "counters_reset", "layout_req", "layout",     "layout_set",    "error"};
  static const uint8_t kTypes[] = {kIdentifyReq, kIdentify,      kConfigure, kConfigureAck, kWrite,     kInputs,
                                   kHeartbeat,   kHeartbeatAck,  kCountersReq, kCounters,   kCountersReset, kLayoutReq,
                                   kLayout,      kLayoutSet,     kError};
  Text t;
  for (size_t i = 0; i < sizeof kTypes; ++i) {
    if (kTypes[i] == fr.type) t.s = kNames[i];
  }
  t.f("v", fr.version).f("seq", fr.seq).f("session", fr.session);
  Reader r(fr.payload, fr.length);
  uint8_t buf[kMaxPayload];
  Writer w(buf, sizeof buf);
  bool ok = true;
  switch (fr.type) {
    case kIdentifyReq: case kHeartbeat: case kCountersReq: case kLayoutReq:
      ok = fr.length == 0;
      break;
    case kIdentify: {
      static Identify m;
      ok = parse(r, m);
      std::string ports;
      for (uint8_t i = 0; i < m.n_ports; ++i) ports += (i ? ";" : "") + join({m.ports[i].kinds, m.ports[i].bits});
      t.f("protocol_version", m.protocol_version).raw("firmware", join({m.fw_major, m.fw_minor, m.fw_patch}));
      t.f("capabilities", m.capabilities).f("reset_cause", m.reset_cause).raw("board_id", m.board_id).raw("ports", ports);
      t.f("challenge", m.challenge);
      put(w, m);
      break;
    }
    case kConfigure: {
      static Configure m;
      ok = parse(r, m);
      std::string ports;
      for (uint8_t i = 0; i < m.n; ++i) {
        const PortConfig& p = m.ports[i];
        ports += (i ? ";" : "") + join({p.port, p.kind, p.max_on_ms, p.min_cool_ms, p.duty_permille});
      }
      t.f("challenge", m.challenge).f("host_timeout_ms", m.host_timeout_ms).f("sample_period_ms", m.sample_period_ms);
      t.raw("ports", ports);
      put(w, m);
      break;
    }
    case kConfigureAck: {
      ConfigureAck m;
      ok = parse(r, m);
      t.f("n_outputs", m.n_outputs).f("n_input_words", m.n_input_words);
      put(w, m);
      break;
    }
    case kWrite: {
      static Write m;
      ok = parse(r, m);
      t.raw("values", words(m.values));
      put(w, m);
      break;
    }
    case kInputs: {
      static Inputs m;
      ok = parse(r, m);
      t.f("board_ms", m.board_ms).f("flags", m.flags).raw("words", words(m.words));
      put(w, m);
      break;
    }
    case kHeartbeatAck: {
      HeartbeatAck m;
      ok = parse(r, m);
      t.f("board_ms", m.board_ms).f("state", m.state);
      put(w, m);
      break;
    }
    case kCounters: {
      static Counters m;
      ok = parse(r, m);
      std::string acts;
      for (uint8_t i = 0; i < m.n; ++i) {
        const ActuatorCounters& a = m.actuators[i];
        acts += (i ? ";" : "") + join({a.port, a.kind, a.activations, a.on_ms, a.limit_hits, a.hold_ms});
      }
      t.f("uptime_ms", m.uptime_ms).f("frames_ok", m.frames_ok).f("frames_bad", m.frames_bad);
      t.f("host_timeouts", m.host_timeouts).f("tx_dropped", m.tx_dropped).f("output_faults", m.output_faults);
      t.raw("actuators", acts);
      put(w, m);
      break;
    }
    case kCountersReset: {
      CountersReset m;
      ok = parse(r, m);
      t.f("port", m.port);
      put(w, m);
      break;
    }
    case kLayout: {
      LayoutMsg m;
      ok = parse(r, m);
      layout_fields(t.f("source", m.source), m.layout);
      put(w, m);
      break;
    }
    case kLayoutSet: {
      LayoutSet m;
      ok = parse(r, m);
      layout_fields(t.f("op", m.op), m.layout).f("challenge", m.challenge);
      put(w, m);
      break;
    }
    case kError: {
      ErrorMsg m;
      ok = parse(r, m);
      t.f("code", m.code).f("detail", m.detail).f("ref_seq", m.ref_seq);
      put(w, m);
      break;
    }
    default:
      ok = false;
  }
  *text = t.s;
  payload->assign(buf, buf + w.size());
  return ok;
}

// Feeds wire bytes; returns the reject reason name or "frame" (then *out is set).
std::string feed(FrameDecoder& dec, const Bytes& wire, Frame* out, std::string* text, Bytes* payload) {
  std::string result = "nothing";
  for (uint8_t b : wire) {
    const FrameDecoder::Result r = dec.push(b);
    if (r == FrameDecoder::kRejected) result = reject_name(dec.reject());
    if (r == FrameDecoder::kFrame) {
      *out = dec.frame();
      if (!describe(*out, text, payload)) {
        dec.reject_payload();
        result = reject_name(dec.reject());
      } else {
        result = "frame";
      }
    }
  }
  return result;
}

int failures = 0;

void report(bool ok, const std::string& file, const std::string& name, const std::string& why) {
  printf("%s %s %s%s%s\n", ok ? "ok" : "FAIL", file.c_str(), name.c_str(), ok ? "" : ": ", ok ? "" : why.c_str());
  failures += !ok;
}

}  // namespace

// Decodes a byte stream from stdin and prints the decoder's counts, for
// differential tests against the Python decoder.
int stream_stats() {
  FrameDecoder dec;
  Frame fr{};
  std::string text;
  Bytes payload;
  Bytes data;
  for (int c; (c = getchar()) != EOF;) data.push_back(static_cast<uint8_t>(c));
  feed(dec, data, &fr, &text, &payload);
  const DecoderStats& s = dec.stats;
  printf("ok %u cobs %u crc %u length %u unknown_type %u oversize %u version %u\n", s.ok, s.cobs, s.crc, s.length,
         s.unknown_type, s.oversize, s.version);
  return 0;
}

int main(int argc, char** argv) {
  if (argc == 2 && std::string(argv[1]) == "--stream") return stream_stats();
  if (argc != 2) {
    fprintf(stderr, "usage: fw-vectors DIR (tests/vectors) | fw-vectors --stream < BYTES\n");
    return 2;
  }
  const std::string dir = argv[1];
  for (const auto& row : rows(dir + "/crc.txt")) {
    const Bytes d = unhex(row[0]);
    const unsigned long got = crc32(d.data(), d.size());
    report(got == std::stoul(row[1], nullptr, 16), "crc", row[0].substr(0, 16), "got " + std::to_string(got));
  }
  for (const auto& row : rows(dir + "/cobs.txt")) {
    const Bytes d = unhex(row[0]), want = unhex(row[1]);
    Bytes enc(d.size() + d.size() / 254 + 2), dec(want.size() + 1);
    enc.resize(cobs_encode(d.data(), d.size(), enc.data()));
    size_t n = 0;
    const bool ok = cobs_decode(want.data(), want.size(), dec.data(), dec.size(), &n);
    dec.resize(n);
    report(enc == want && ok && dec == d, "cobs", row[0].substr(0, 16), "mismatch");
  }
  for (const auto& row : rows(dir + "/frames.txt")) {
    FrameDecoder dec;
    Frame fr{};
    std::string text;
    Bytes payload;
    const Bytes wire = unhex(row[2]);
    const std::string got = feed(dec, wire, &fr, &text, &payload);
    Bytes again(kMaxEncoded + 1);
    again.resize(encode_frame(fr.type, fr.seq, fr.session, payload.data(), payload.size(), again.data(), fr.version));
    report(got == "frame" && text == row[1] && again == wire, "frames", row[0], got + " | " + text);
  }
  for (const auto& row : rows(dir + "/bad_frames.txt")) {
    FrameDecoder dec;
    Frame fr{};
    std::string text;
    Bytes payload;
    const std::string got = feed(dec, unhex(row[2]), &fr, &text, &payload);
    report(got == row[1] && dec.stats.ok == 0 && dec.stats.rejected() == 1, "bad_frames", row[0], "got " + got);
  }
  return failures ? 1 : 0;
}
