// Host build of the firmware: the protocol core on a pseudo-terminal with
// simulated pins, for tests and benchmarks (docs/firmware.md, "Host build").
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>
#ifdef __linux__
#include <signal.h>
#include <sys/prctl.h>
#endif

#include "../core/board.h"
#include "host_hal.h"

namespace {

constexpr uint32_t kStallMs = 20;

int usage(const char* why) {
  fprintf(stderr,
          "sculptor-fw: %s\n"
          "usage: sculptor-fw [--id NAME] [--quiet] [--free-ports P,P-Q...] [--ceilings ON,COOL,DUTY,WINDOW] [--cold-wires]\n"
          "                   [--store FILE] [--clock MS] [--fd N] [--reset-cause power-on|pin|watchdog|software]\n",
          why);
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  sculptor::HostOptions opt;
  char self[4096];
  const ssize_t n = readlink("/proc/self/exe", self, sizeof self - 1);
  opt.self = n > 0 ? std::string(self, static_cast<size_t>(n)) : std::string(argv[0]);
  for (int i = 1; i < argc; ++i) {
    const char* a = argv[i];
    const bool has_value = i + 1 < argc;
    if (strcmp(a, "--quiet") == 0) {
      opt.log_outputs = false;
    } else if (strcmp(a, "--cold-wires") == 0) {
      opt.cold_wires = true;
    } else if (strcmp(a, "--id") == 0 && has_value) {
      opt.id = argv[++i];
    } else if (strcmp(a, "--free-ports") == 0 && has_value) {  // as -DSCULPTOR_FREE_PORTS on a Teensy
      for (char* tok = strtok(argv[++i], ","); tok != nullptr; tok = strtok(nullptr, ",")) {
        char* end = nullptr;
        const long first = strtol(tok, &end, 10);
        const long last = *end == '-' ? strtol(end + 1, &end, 10) : first;
        if (*end != '\0' || first < 0 || last < first || last >= sculptor::kOutputPorts) {
          return usage("--free-ports: output ports 0-23, e.g. 0-7,12");
        }
        for (long port = first; port <= last; ++port) opt.layout.free_mask |= 1u << port;
      }
    } else if (strcmp(a, "--layout-mask") == 0 && has_value) {  // used by the simulated watchdog reset
      opt.layout.free_mask = static_cast<uint32_t>(strtoul(argv[++i], nullptr, 10));
    } else if (strcmp(a, "--ceilings") == 0 && has_value) {  // the build's ceilings (a Teensy build has the defaults)
      unsigned long v[4] = {};
      char end = 0;
      if (sscanf(argv[++i], "%lu,%lu,%lu,%lu%c", &v[0], &v[1], &v[2], &v[3], &end) != 4) {
        return usage("--ceilings ON,COOL,DUTY,WINDOW: four whole numbers, e.g. 2000,8000,200,20000");
      }
      for (const unsigned long x : v) {
        if (x > UINT16_MAX) return usage("--ceilings: outside the firmware's bounds (core/ceilings.h)");
      }
      opt.layout.max_on_ms = static_cast<uint16_t>(v[0]);
      opt.layout.min_cool_ms = static_cast<uint16_t>(v[1]);
      opt.layout.duty_permille = static_cast<uint16_t>(v[2]);
      opt.layout.window_ms = static_cast<uint16_t>(v[3]);
    } else if (strcmp(a, "--store") == 0 && has_value) {
      opt.store = argv[++i];
    } else if (strcmp(a, "--clock") == 0 && has_value) {
      opt.fake_clock = true;
      opt.start_ms = static_cast<uint32_t>(strtoul(argv[++i], nullptr, 10));
    } else if (strcmp(a, "--fd") == 0 && has_value) {
      opt.fd = atoi(argv[++i]);
    } else if (strcmp(a, "--reset-cause") == 0 && has_value) {
      const char* c = argv[++i];
      const char* names[] = {"power-on", "pin", "watchdog", "software"};
      for (uint8_t k = 0; k < 4; ++k) {
        if (strcmp(c, names[k]) == 0) opt.reset_cause = k;
      }
    } else {
      return usage(a);
    }
  }
  if (opt.id.size() > sculptor::kMaxBoardId) return usage("--id: at most 32 characters");
  if (!sculptor::layout_valid(opt.layout)) return usage("--ceilings: outside the firmware's bounds (core/ceilings.h)");
#ifdef __linux__
  prctl(PR_SET_PDEATHSIG, SIGTERM);  // no orphaned boards after a crashed test
#endif
  sculptor::HostHal hal(opt);
  if (!hal.open_port()) {
    perror("sculptor-fw: cannot open a pseudo-terminal");
    return 1;
  }
  sculptor::Board board(hal);
  board.begin();
  uint32_t last = hal.millis();
  while (hal.commands()) {
    if (opt.fake_clock) {  // the loop serves frames at once; time passes only when the test ticks it
      board.poll();
      if (const int64_t ticks = hal.take_ticks(); ticks >= 0) {
        for (int64_t ms = 0; ms < ticks; ++ms) {
          hal.advance();
          board.poll();
          board.poll();
        }
        hal.ticked();
      }
      if (!board.busy()) hal.wait(1);
      continue;
    }
    if (hal.hung()) {  // simulated hang: the loop spins, nothing feeds the watchdog
      for (volatile uint32_t spin = 0; spin < 1000000u; spin = spin + 1) {
      }
      continue;
    }
    // A shared host may deschedule the firmware; tests must tell such stalls
    // (which a microcontroller does not have) from a limit that failed.
    const uint32_t now = hal.millis();
    if (now - last > kStallMs) hal.note("stall", now - last);
    last = now;
    board.poll();
    if (!board.busy()) hal.wait(1);
  }
  return 0;
}
