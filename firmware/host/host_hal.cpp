#include "host_hal.h"

#include <errno.h>
#include <fcntl.h>
#include <poll.h>
#include <pthread.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <termios.h>
#include <time.h>
#include <unistd.h>

#include <random>
#include <sstream>
#include <vector>

#include "../core/protocol.h"

namespace sculptor {

namespace {

uint64_t cpu_ns(clockid_t clock) {
  timespec ts;
  clock_gettime(clock, &ts);
  return static_cast<uint64_t>(ts.tv_sec) * 1000000000u + static_cast<uint64_t>(ts.tv_nsec);
}

uint64_t now_ns() { return cpu_ns(CLOCK_MONOTONIC); }

const char* const kCauseNames[] = {"power-on", "pin", "watchdog", "software"};

}  // namespace

HostHal::HostHal(const HostOptions& opt) : opt_(opt), start_ns_(now_ns()) {
  fake_ms_ = opt.start_ms;
  for (uint8_t p = 0; p < kPortCount; ++p) input_ok_[p] = true;
  for (uint8_t p = kFirstAccPort; p < kPortCount; ++p) inputs_[p][2] = 256;  // 1 g on z, at rest
  fcntl(0, F_SETFL, fcntl(0, F_GETFL) | O_NONBLOCK);
  if (!opt_.store.empty()) store_ = open(opt_.store.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
}

uint8_t HostHal::storage_read(size_t addr) {
  uint8_t v = 0xFF;  // erased EEPROM
  if (store_ >= 0 && pread(store_, &v, 1, static_cast<off_t>(addr)) != 1) v = 0xFF;
  return v;
}

void HostHal::storage_write(size_t addr, uint8_t value) {
  if (store_ >= 0 && addr < kStoreSize && pwrite(store_, &value, 1, static_cast<off_t>(addr)) != 1) {
    note("storage_error", static_cast<uint32_t>(addr));
  }
}

HostHal::~HostHal() {
  stop_ = true;  // the watchdog thread reads this object: it must end before the object does
  if (watchdog_.joinable()) watchdog_.join();
  if (store_ >= 0) close(store_);
  if (master_ >= 0) close(master_);
}

bool HostHal::open_port() {
  master_ = opt_.fd >= 0 ? opt_.fd : posix_openpt(O_RDWR | O_NOCTTY);
  if (master_ < 0 || grantpt(master_) != 0 || unlockpt(master_) != 0) return false;
  const char* path = ptsname(master_);
  if (path == nullptr) return false;
  std::string name = path;
  // Raw mode is set once through the slave, which is then closed again: the
  // board does not hold its own port open, so only hosts appear as its users
  // (sculptor refuses a port another program holds). With no host, reads of
  // the master fail and writes are dropped, as on a Teensy without a host.
  const int slave = open(name.c_str(), O_RDWR | O_NOCTTY | O_CLOEXEC);
  if (slave < 0) return false;
  termios t;
  const bool raw = tcgetattr(slave, &t) == 0 && (cfmakeraw(&t), tcsetattr(slave, TCSANOW, &t) == 0);
  close(slave);
  if (!raw) return false;
  fcntl(master_, F_SETFL, fcntl(master_, F_GETFL) | O_NONBLOCK);
  line("ready pty=%s", name.c_str());
  return true;
}

uint32_t HostHal::clock_ms() const {
  return opt_.fake_clock ? fake_ms_.load() : static_cast<uint32_t>((now_ns() - start_ns_) / 1000000u);
}

uint32_t HostHal::millis() {
  const uint32_t ms = clock_ms();
  last_ms_ = ms;
  return ms;
}

size_t HostHal::serial_read(uint8_t* buf, size_t cap) {
  const ssize_t n = read(master_, buf, cap);
  return n > 0 ? static_cast<size_t>(n) : 0;
}

bool HostHal::serial_write(const uint8_t* buf, size_t n) {
  size_t done = 0;
  const uint64_t give_up = now_ns() + 5000000u;  // a host that does not read costs at most 5 ms
  while (done < n) {
    const ssize_t k = write(master_, buf + done, n - done);
    if (k > 0) {
      done += static_cast<size_t>(k);
      continue;
    }
    if (k < 0 && errno != EAGAIN && errno != EINTR) return false;
    if (now_ns() > give_up) return false;
    pollfd p{master_, POLLOUT, 0};
    poll(&p, 1, 1);
  }
  return true;
}

bool HostHal::write_output(uint8_t port, uint16_t value) {
  if (port >= kOutputPorts) return false;
  if (write_failures_[port] > 0) {  // a simulated I2C error: the pin keeps its level
    --write_failures_[port];
    return false;
  }
  outputs_[port] = value;
  if (enabled_ || port < kNativePwmPorts) print_output(port);
  return true;
}

bool HostHal::outputs_enable(bool on) {
  if (on == enabled_) return true;
  enabled_ = on;
  for (uint8_t p = kNativePwmPorts; p < kOutputPorts; ++p) {
    if (outputs_[p] != 0) print_output(p);  // the pin's level changes with the enable line
  }
  return true;
}

void HostHal::print_output(uint8_t port) {
  const uint16_t level = (enabled_ || port < kNativePwmPorts) ? outputs_[port] : 0;
  if (opt_.log_outputs) line("out %u %u %u", last_ms_.load(), port, level);
}

uint32_t HostHal::random32() {
  static std::random_device device;
  return device();
}

bool HostHal::read_input(uint8_t port, uint8_t kind, uint16_t* words) {
  if (port >= kPortCount || !input_ok_[port]) return false;
  for (uint8_t k = 0; k < input_words(kind); ++k) words[k] = inputs_[port][k];
  return true;
}

void HostHal::watchdog_begin(uint32_t timeout_ms) {
  watchdog_ms_ = timeout_ms;
  if (opt_.fake_clock) return;  // no time passes but what the test ticks: a hang is never timed
  pthread_getcpuclockid(pthread_self(), &loop_clock_);  // called from the main loop's thread
  watchdog_ = std::thread([this] { watchdog_loop(); });
}

void HostHal::watchdog_feed() { feeds_.fetch_add(1, std::memory_order_relaxed); }

void HostHal::watchdog_loop() {
  // A microcontroller's watchdog counts time its loop had to run. A shared
  // host may deschedule the loop's thread for longer than the timeout, so
  // this one counts the CPU time the loop thread spent without feeding (a
  // spinning hang), and, for a loop blocked in a system call, 10 timeouts of
  // this thread's own ticks without a feed.
  constexpr uint64_t kTickNs = 5000000;
  uint64_t seen = feeds_.load();
  uint64_t cpu_at_feed = cpu_ns(loop_clock_);
  uint64_t ticks = 0;
  while (!stop_) {
    struct timespec tick = {0, static_cast<long>(kTickNs)};
    nanosleep(&tick, nullptr);
    const uint64_t feeds = feeds_.load(std::memory_order_relaxed);
    const uint64_t cpu = cpu_ns(loop_clock_);
    if (feeds != seen) {
      seen = feeds;
      cpu_at_feed = cpu;
      ticks = 0;
      continue;
    }
    const uint64_t limit = static_cast<uint64_t>(watchdog_ms_.load()) * 1000000u;
    if (cpu - cpu_at_feed > limit || ++ticks * kTickNs > 10 * limit) reset();
  }
}

void HostHal::reset(const char* cause, uint32_t start_ms) {
  line("event %u %s %u", clock_ms(), strcmp(cause, "watchdog") == 0 ? "watchdog" : "reset", watchdog_ms_.load());
  // Re-execute on the same pty master, as a board reboots on the same USB port.
  const std::string fd = std::to_string(master_);
  std::vector<std::string> args = {opt_.self, "--id", opt_.id, "--fd", fd, "--reset-cause", cause};
  if (opt_.fake_clock) {
    args.push_back("--clock");
    args.push_back(std::to_string(start_ms));
  }
  if (!opt_.log_outputs) args.push_back("--quiet");
  if (!opt_.store.empty()) {
    args.push_back("--store");
    args.push_back(opt_.store);
  }
  const Layout& l = opt_.layout;
  args.push_back("--layout-mask");
  args.push_back(std::to_string(l.free_mask));
  args.push_back("--ceilings");
  args.push_back(std::to_string(l.max_on_ms) + "," + std::to_string(l.min_cool_ms) + "," +
                 std::to_string(l.duty_permille) + "," + std::to_string(l.window_ms));
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(&a[0]);
  argv.push_back(nullptr);
  execv(opt_.self.c_str(), argv.data());
  _exit(3);  // could not re-execute: a dead board is still a safe board
}

uint16_t HostHal::capabilities() {
  return kCapNativePwm | kCapPca9685 | kCapAdxl345 | kCapWatchdog | kCapSimulated | kCapSmaLimits | kCapOutputEnable;
}

void HostHal::note(const char* event, uint32_t detail) {
  if (strcmp(event, "boot") == 0 && detail < 4) return line("event %u boot %s", clock_ms(), kCauseNames[detail]);
  line("event %u %s %u", clock_ms(), event, detail);
}

void HostHal::wait(int timeout_ms) {
  pollfd fds[2] = {{0, POLLIN, 0}, {master_, POLLIN, 0}};
  const nfds_t first = stdin_open_ ? 0 : 1;
  if (poll(fds + first, 2 - first, timeout_ms) > 0 && (fds[1].revents & POLLHUP) && !(fds[1].revents & POLLIN)) {
    // no host has the port open: the master reports a hang-up at once, so wait on stdin alone
    if (stdin_open_) {
      poll(fds, 1, timeout_ms);
    } else {
      struct timespec pause = {0, timeout_ms * 1000000L};
      nanosleep(&pause, nullptr);
    }
  }
}

bool HostHal::commands() {
  if (stdin_open_) {
    char buf[512];
    ssize_t n;
    while ((n = read(0, buf, sizeof buf)) > 0) pending_.append(buf, static_cast<size_t>(n));
    if (n == 0) stdin_open_ = false;  // no controller: keep running as a board without one
  }
  size_t end;
  while ((end = pending_.find('\n')) != std::string::npos) {
    const std::string cmd = pending_.substr(0, end);
    pending_.erase(0, end + 1);
    command(cmd);
  }
  return !quit_;
}

void HostHal::command(const std::string& text) {
  std::istringstream in(text);
  std::string verb;
  in >> verb;
  if (verb == "quit") {
    quit_ = true;
  } else if (verb == "tick" && opt_.fake_clock) {
    unsigned n = 0;
    in >> n;
    ticks_ += n;
    ticked_ = true;
  } else if (verb == "reset") {  // a simulated reset: `reset CAUSE [MS]` (MS: the clock after it, fake clock only)
    std::string cause = "pin";
    unsigned start = 0;
    in >> cause >> start;
    const char* names[] = {"power-on", "pin", "watchdog", "software"};
    for (const char* name : names) {
      if (cause == name) reset(name, start);
    }
    line("event %u bad_command 0", clock_ms());
  } else if (verb == "hang") {
    hung_ = true;
  } else if (verb == "pins") {
    std::string s = "pins " + std::to_string(clock_ms());
    for (uint8_t p = 0; p < kOutputPorts; ++p) s += " " + std::to_string((enabled_ || p < kNativePwmPorts) ? outputs_[p] : 0);
    line("%s", s.c_str());
  } else if (verb == "outfail") {
    unsigned port = kOutputPorts, n = 0;
    in >> port >> n;
    if (port >= kOutputPorts) return line("event %u bad_command %u", clock_ms(), port);
    write_failures_[port] = n;
  } else if (verb == "in" || verb == "fail") {
    unsigned port = kPortCount;
    in >> port;
    if (port >= kPortCount) return line("event %u bad_command %u", clock_ms(), port);
    input_ok_[port] = verb == "in";
    for (unsigned k = 0, w; k < 3 && in >> w; ++k) inputs_[port][k] = static_cast<uint16_t>(w);
  } else if (!verb.empty()) {
    line("event %u bad_command 0", clock_ms());
  }
}

void HostHal::line(const char* fmt, ...) {
  char buf[512];
  va_list ap;
  va_start(ap, fmt);
  int n = vsnprintf(buf, sizeof buf - 1, fmt, ap);
  va_end(ap);
  if (n < 0) return;
  if (n > static_cast<int>(sizeof buf) - 2) n = sizeof buf - 2;
  buf[n++] = '\n';
  for (ssize_t done = 0; done < n;) {
    const ssize_t k = ::write(1, buf + done, static_cast<size_t>(n - done));
    if (k <= 0 && errno != EINTR) return;
    if (k > 0) done += k;
  }
}

}  // namespace sculptor
