#include "wear_store.h"

#include "crc16.h"
#include "wire.h"

namespace sculptor {

namespace {

constexpr uint16_t kMagic = 0x5357;  // "WS"
constexpr uint8_t kSlotLayout = 1;  // the slot format

bool read_slot(Hal& hal, uint8_t slot, uint8_t* image, uint32_t* seq, OutputCounters* counters) {
  const size_t base = slot * WearStore::kSlotSize;
  for (size_t i = 0; i < WearStore::kSlotSize; ++i) image[i] = hal.storage_read(base + i);
  Reader r(image, WearStore::kSlotSize);
  if (r.u16() != kMagic || r.u8() != kSlotLayout || r.u8() != kOutputPorts) return false;
  *seq = r.u32();
  for (uint8_t p = 0; p < kOutputPorts; ++p) counters[p] = {r.u32(), r.u32(), r.u32()};
  const uint16_t crc = crc16(image, WearStore::kSlotSize - 2);
  return r.u16() == crc && r.done();
}

}  // namespace

bool WearStore::load(Hal& hal, OutputCounters* counters) {
  if (hal.storage_size() < 2 * kSlotSize) return false;
  OutputCounters found[2][kOutputPorts];
  uint32_t seq[2] = {0, 0};
  bool ok[2];
  for (uint8_t s = 0; s < 2; ++s) ok[s] = read_slot(hal, s, image_, &seq[s], found[s]);
  if (!ok[0] && !ok[1]) return false;
  const uint8_t newest = (ok[0] && ok[1]) ? (static_cast<int32_t>(seq[1] - seq[0]) > 0 ? 1 : 0) : (ok[1] ? 1 : 0);
  for (uint8_t p = 0; p < kOutputPorts; ++p) counters[p] = found[newest][p];
  seq_ = seq[newest];
  slot_ = static_cast<uint8_t>(newest ^ 1);
  return true;
}

void WearStore::save(Hal& hal, const OutputCounters* counters) {
  if (hal.storage_size() < 2 * kSlotSize) return;
  Writer w(image_, sizeof image_);
  w.u16(kMagic);
  w.u8(kSlotLayout);
  w.u8(kOutputPorts);
  w.u32(++seq_);
  for (uint8_t p = 0; p < kOutputPorts; ++p) {
    w.u32(counters[p].activations);
    w.u32(counters[p].on_ms);
    w.u32(counters[p].limit_hits);
  }
  w.u16(crc16(image_, kSlotSize - 2));
  writer_.start(image_, kSlotSize, slot_ * kSlotSize);
}

void WearStore::poll(Hal& hal) {
  if (writer_.poll(hal)) slot_ ^= 1;
}

}  // namespace sculptor
