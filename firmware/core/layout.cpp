#include "layout.h"

#include "crc32.h"
#include "wire.h"

namespace sculptor {

namespace {

constexpr uint16_t kMagic = 0x594C;  // "LY"
constexpr uint8_t kVersion = 1;

bool within(uint32_t v, const Bound& b) { return v >= b.lo && v <= b.hi; }

}  // namespace

bool layout_valid(const Layout& l) {
  const uint32_t outputs = (uint32_t{1} << kOutputPorts) - 1;
  return (l.free_mask & ~outputs) == 0 && within(l.max_on_ms, kMaxOnMsBound) && within(l.min_cool_ms, kMinCoolMsBound) &&
         within(l.duty_permille, kDutyPermilleBound) && within(l.window_ms, kWindowMsBound) &&
         l.min_cool_ms >= kMinCoolRatio * l.max_on_ms;
}

LayoutSource LayoutStore::load(Hal& hal, Layout* layout) {
  if (hal.storage_size() < kBase + kSize) return kLayoutBuild;
  bool erased = true;
  for (size_t i = 0; i < kSize; ++i) {
    image_[i] = hal.storage_read(kBase + i);
    erased = erased && image_[i] == 0xFF;
  }
  if (erased) return kLayoutBuild;  // never written, or erased by LAYOUT_SET op 1
  Reader r(image_, kSize);
  if (r.u16() != kMagic || r.u8() != kVersion) return kLayoutDamaged;
  r.u8();  // reserved
  Layout l{};
  l.free_mask = r.u32();
  l.max_on_ms = r.u16();
  l.min_cool_ms = r.u16();
  l.duty_permille = r.u16();
  l.window_ms = r.u16();
  if (r.u32() != crc32(image_, kSize - 4) || !r.done() || !layout_valid(l)) return kLayoutDamaged;
  *layout = l;
  return kLayoutStored;
}

void LayoutStore::save(const Layout& layout) {
  Writer w(image_, sizeof image_);
  w.u16(kMagic);
  w.u8(kVersion);
  w.u8(0);
  w.u32(layout.free_mask);
  w.u16(layout.max_on_ms);
  w.u16(layout.min_cool_ms);
  w.u16(layout.duty_permille);
  w.u16(layout.window_ms);
  w.u32(crc32(image_, kSize - 4));
  writer_.start(image_, kSize, kBase);
}

void LayoutStore::clear() {
  for (uint8_t& b : image_) b = 0xFF;  // erased EEPROM: no layout (a clear cut short reads as damaged)
  writer_.start(image_, kSize, kBase);
}

}  // namespace sculptor
