// Message payloads of docs/protocol.md as plain structs, with one parse and
// one put per type. parse() is true only when the payload fits the layout
// exactly (check 8); put() writes through a bounds-checked Writer.
#pragma once
#include <stdint.h>

#include "layout.h"
#include "protocol.h"
#include "wire.h"

namespace sculptor {

constexpr uint8_t kMaxEntries = 64;  // ports, configure entries, counter entries
constexpr uint8_t kMaxWords = 128;   // values of a write, words of an inputs reply

struct PortInfo {
  uint8_t kinds, bits;
};

struct Identify {
  uint8_t protocol_version, fw_major, fw_minor, fw_patch;
  uint16_t capabilities;
  uint8_t reset_cause;
  uint8_t id_len;
  char board_id[kMaxBoardId + 1];
  uint8_t n_ports;
  PortInfo ports[kMaxEntries];
  uint32_t challenge;  // the next CONFIGURE must carry it (single use)
};

// SMA limits of a port: 0 = the board's ceiling. A host may only tighten them.
struct PortConfig {
  uint8_t port, kind;
  uint16_t max_on_ms;
  uint32_t min_cool_ms;
  uint16_t duty_permille;
};

struct Configure {
  uint32_t challenge;
  uint16_t host_timeout_ms, sample_period_ms;
  uint8_t n;
  PortConfig ports[kMaxEntries];
};

struct ConfigureAck {
  uint8_t n_outputs, n_input_words;
};

struct Words {
  uint8_t n;
  uint16_t w[kMaxWords];
};

struct Write {
  Words values;
};

struct Inputs {
  uint32_t board_ms;
  uint8_t flags;
  Words words;
};

struct HeartbeatAck {
  uint32_t board_ms;
  uint8_t state;
};

struct ActuatorCounters {
  uint8_t port, kind;
  uint32_t activations, on_ms, limit_hits;
  uint32_t hold_ms;  // cool-down left before a limited port may be driven (0: free to drive)
};

struct Counters {
  uint32_t uptime_ms, frames_ok, frames_bad, host_timeouts, tx_dropped, output_faults;
  uint8_t n;
  ActuatorCounters actuators[kMaxEntries];
};

struct CountersReset {
  uint8_t port;  // 0xFF: every output port
};

// Which output ports are free of SMA limits, and the ceilings of the others (layout.h).
struct LayoutMsg {
  uint8_t source;  // LayoutSource: the build default, stored, or the stored one damaged
  Layout layout;
};

struct LayoutSet {
  uint8_t op;  // 0 store this layout, 1 erase the stored one (back to the build default)
  Layout layout;
  uint32_t challenge;  // the board's latest IDENTIFY's, as a CONFIGURE's (single use)
};

struct ErrorMsg {
  uint8_t code, detail;
  uint16_t ref_seq;
};

bool parse(Reader& r, Identify& m);
bool parse(Reader& r, Configure& m);
bool parse(Reader& r, ConfigureAck& m);
bool parse(Reader& r, Write& m);
bool parse(Reader& r, Inputs& m);
bool parse(Reader& r, HeartbeatAck& m);
bool parse(Reader& r, Counters& m);
bool parse(Reader& r, CountersReset& m);
bool parse(Reader& r, LayoutMsg& m);
bool parse(Reader& r, LayoutSet& m);
bool parse(Reader& r, ErrorMsg& m);

void put(Writer& w, const Identify& m);
void put(Writer& w, const Configure& m);
void put(Writer& w, const ConfigureAck& m);
void put(Writer& w, const Write& m);
void put(Writer& w, const Inputs& m);
void put(Writer& w, const HeartbeatAck& m);
void put(Writer& w, const Counters& m);
void put(Writer& w, const CountersReset& m);
void put(Writer& w, const LayoutMsg& m);
void put(Writer& w, const LayoutSet& m);
void put(Writer& w, const ErrorMsg& m);

}  // namespace sculptor
