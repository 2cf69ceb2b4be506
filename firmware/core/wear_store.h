// Maintenance counters that survive power cycles, so technicians can replace
// SMA wires by their wear. Two slots in the HAL's storage (EEPROM on the
// Teensy), each with a sequence number and a CRC-16; a save goes to the older
// slot one byte per main-loop pass (slot_writer.h), so a power cut mid-save
// leaves the other slot intact. Bytes 0..595 of the storage.
#pragma once
#include <stddef.h>
#include <stdint.h>

#include "hal.h"
#include "portmap.h"
#include "slot_writer.h"

namespace sculptor {

struct OutputCounters {
  uint32_t activations, on_ms, limit_hits;
};

class WearStore {
 public:
  static constexpr size_t kSlotSize = 8 + kOutputPorts * 12 + 2;

  // Loads the newest valid slot into counters; false if there is none.
  bool load(Hal& hal, OutputCounters* counters);
  // Queues a save of counters (replacing one still being written).
  void save(Hal& hal, const OutputCounters* counters);
  // Writes at most one byte of a queued save.
  void poll(Hal& hal);
  bool busy() const { return writer_.busy(); }

 private:
  uint8_t image_[kSlotSize] = {};
  SlotWriter writer_;
  uint32_t seq_ = 0;
  uint8_t slot_ = 0;  // where the next (or running) save goes
};

}  // namespace sculptor
