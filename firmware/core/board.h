// The protocol core: reads frames from the HAL's serial port, answers them,
// drives outputs through the safety limits, samples inputs on a schedule and
// feeds the watchdog. The same source runs on the Teensy and on the host.
//
// A host drives the outputs only inside a session: IDENTIFY hands out a
// single-use challenge, a CONFIGURE that carries it starts a session under
// the frame header's session number, and only that session's frames count as
// "host alive". Host silence ends the session (safe state); a new one needs a
// new IDENTIFY and CONFIGURE, so late frames of an old link never re-drive.
#pragma once
#include <stdint.h>

#include "frame.h"
#include "hal.h"
#include "layout.h"
#include "messages.h"
#include "portmap.h"
#include "sma_limiter.h"
#include "wear_store.h"

namespace sculptor {

class Board {
 public:
  explicit Board(Hal& hal) : hal_(hal) {}
  // Safe state first, then the watchdog and the layout; never waits for a host.
  void begin();
  // One pass of the main loop; call it as often as possible.
  void poll();
  BoardState state() const { return state_; }
  // The session whose frames drive the outputs (meaningful while running).
  uint32_t session() const { return session_; }
  const Layout& layout() const { return layout_; }
  // True while an input sweep or a storage write is running (the loop should not sleep).
  bool busy() const;
  const DecoderStats& link_stats() const { return decoder_.stats; }

 private:
  void handle(const Frame& f);
  void on_rejected();
  void on_identify(const Frame& f);
  void on_configure(const Frame& f);
  void on_write(const Frame& f);
  void on_counters(const Frame& f);
  void on_counters_reset(const Frame& f);
  void on_layout_set(const Frame& f);
  bool take_challenge(uint32_t challenge);
  bool validate(const Configure& c, uint8_t* bad) const;
  void apply(const Configure& c, uint32_t session, uint32_t now);
  void use_layout(const Layout& next, uint32_t now);
  void end_session(uint32_t now);
  template <typename M>
  void reply(uint8_t type, const Frame& to, const M& m);
  void send(uint8_t type, uint16_t seq, uint32_t session, const uint8_t* payload, size_t n);
  void send_error(uint8_t code, uint8_t detail, uint16_t ref_seq, uint32_t session);
  void bad_payload(const Frame& f);
  void enforce(uint32_t now);
  uint16_t drive(uint8_t port, uint16_t value);
  void sample(uint32_t now);

  Hal& hal_;
  FrameDecoder decoder_;
  BoardState state_ = kStateUnconfigured;
  uint32_t session_ = 0;
  uint32_t challenge_ = 0;
  bool challenge_open_ = false;
  uint32_t host_timeout_ms_ = kHostTimeoutMs.fallback;
  uint32_t sample_period_ms_ = kSamplePeriodMs.fallback;
  uint32_t last_rx_ = 0;
  uint32_t last_enforce_ = 0;
  uint32_t host_timeouts_ = 0;
  uint32_t tx_dropped_ = 0;
  uint32_t output_faults_ = 0;
  uint8_t flags_ = 0;  // latched InputFlag bits reported by the next INPUTS

  Layout layout_ = kSafeLayout;
  uint8_t layout_source_ = kLayoutBuild;  // LayoutSource
  LayoutStore layout_store_;
  uint8_t kind_[kPortCount] = {};
  uint8_t n_outputs_ = 0;
  uint8_t n_input_words_ = 0;
  uint16_t requested_[kOutputPorts] = {};
  uint16_t driven_[kOutputPorts] = {};
  uint32_t failing_ = 0;  // bit p: the last write of port p did not reach the hardware
  bool disabled_ = false;  // the output-enable switched its ports off after a failed write
  SmaLimiter limiter_[kOutputPorts];
  OutputCounters counters_[kOutputPorts] = {};
  uint32_t seen_hits_[kOutputPorts] = {};  // limiter hits already counted
  WearStore store_;
  uint32_t saved_at_ = 0;
  bool unsaved_ = false;

  uint16_t words_[kMaxInputWords] = {};
  uint8_t word_at_[kPortCount] = {};  // first word of each input port
  uint32_t sweep_start_ = 0;
  uint8_t next_sample_ = kPortCount;  // port the running sweep reads next

  uint8_t tx_[kMaxEncoded + 1];
};

}  // namespace sculptor
