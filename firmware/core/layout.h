// The board's own layout: which output ports are free of SMA limits and the
// ceilings of all the others (docs/firmware.md, "SMA limits"). It comes from
// the firmware's build (HAL::default_layout, e.g. -DSCULPTOR_FREE_PORTS) or,
// once `sculptor layout write` has stored one, from the board's storage. The
// host's CONFIGURE never changes it: a host may only tighten the limits.
#pragma once
#include <stddef.h>
#include <stdint.h>

#include "ceilings.h"
#include "hal.h"
#include "portmap.h"
#include "slot_writer.h"
#include "sma_limiter.h"

namespace sculptor {

struct Layout {
  uint32_t free_mask;  // bit p: output port p carries no SMA wire and is not limited
  uint16_t max_on_ms, min_cool_ms, duty_permille, window_ms;
};

// Every output port limited, the default ceilings: what a board is without a layout.
constexpr Layout kSafeLayout{0, kDefaultMaxOnMs, kDefaultMinCoolMs, kDefaultDutyPermille, kDefaultWindowMs};

// Within the firmware's bounds (ceilings.h), free ports only among the outputs.
bool layout_valid(const Layout& l);
inline bool is_limited(const Layout& l, uint8_t port) { return port < kOutputPorts && !(l.free_mask >> port & 1); }
inline SmaLimits ceilings(const Layout& l) { return {l.max_on_ms, l.min_cool_ms, l.duty_permille, l.window_ms}; }
// How long every limited port stays off after a reset: it may have been hot.
inline uint32_t boot_hold_ms(const Layout& l) { return l.min_cool_ms > l.window_ms ? l.min_cool_ms : l.window_ms; }

// Where the board's layout came from (LAYOUT's source byte).
enum LayoutSource : uint8_t {
  kLayoutBuild = 0,    // the firmware's build default: nothing stored
  kLayoutStored = 1,   // stored by `sculptor layout write`
  kLayoutDamaged = 2,  // the stored slot fails its check (a write cut short): kSafeLayout until rewritten
};

// The stored layout: one CRC-32 checked slot at byte 1024 of the storage. A
// power cut during a write leaves a slot that fails its check; the board then
// cannot know which ports the lost layout limited, so it limits every one
// (kSafeLayout) instead of falling back to a build default that may free some.
class LayoutStore {
 public:
  static constexpr size_t kBase = 1024;
  static constexpr size_t kSize = 20;
  // kLayoutStored with *layout set, kLayoutBuild for an erased slot, else kLayoutDamaged.
  LayoutSource load(Hal& hal, Layout* layout);
  void save(const Layout& layout);
  // Erases the stored layout (the board uses its build default from the next boot).
  void clear();
  void poll(Hal& hal) { writer_.poll(hal); }
  bool busy() const { return writer_.busy(); }

 private:
  uint8_t image_[kSize] = {};
  SlotWriter writer_;
};

}  // namespace sculptor
