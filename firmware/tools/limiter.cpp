// Replays step sequences through SmaLimiter, for the Python twin
// (sculptor/safety/limiter.py) to be checked against the C++ arithmetic.
// stdin: lines "port MAX_ON MIN_COOL DUTY WINDOW HOLD NOW" (one limiter each,
// reset at NOW), then "step NOW R0 R1 ..." (one request per limiter).
// stdout: per step "A0 A1 ... | COOL0 COOL1 ... | HITS0 ..." (allowed values,
// cool-down left, hit counts).
#include <stdio.h>

#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "../core/sma_limiter.h"

using namespace sculptor;

int main() {
  std::vector<SmaLimiter> limiters;
  std::string line;
  while (std::getline(std::cin, line)) {
    std::istringstream in(line);
    std::string verb;
    in >> verb;
    if (verb == "port") {
      SmaLimits lim{};
      uint32_t hold = 0, now = 0;
      in >> lim.max_on_ms >> lim.min_cool_ms >> lim.duty_permille >> lim.window_ms >> hold >> now;
      limiters.emplace_back();
      limiters.back().reset(lim, now, hold);
    } else if (verb == "step") {
      uint32_t now = 0;
      in >> now;
      std::string allowed, cool, hits;
      for (SmaLimiter& l : limiters) {
        unsigned requested = 0;
        in >> requested;
        allowed += std::to_string(l.step(static_cast<uint16_t>(requested), now)) + " ";
        cool += std::to_string(l.cool_left()) + " ";
        hits += std::to_string(l.hits()) + " ";
      }
      printf("%s| %s| %s\n", allowed.c_str(), cool.c_str(), hits.c_str());
    } else if (!verb.empty()) {
      fprintf(stderr, "fw-limiter: unknown line %s\n", line.c_str());
      return 2;
    }
  }
  return 0;
}
