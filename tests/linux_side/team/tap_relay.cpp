// tap-relay: an impaired Ethernet hub in user space (this kernel has no netem). It creates one
// TAP device per member (the test moves each into that member's network namespace), and forwards
// every frame read from one TAP to the others — to the one that owns the destination MAC once
// learnt, else to all — after a fixed delay (+ uniform jitter), dropping IPv4 UDP frames with
// the given probability independently per destination (ARP and the rest are delayed, never
// dropped, so the namespaces come up). It logs every IPv4 UDP frame it reads (when, from which
// TAP, to which address and port, how long) for the test to find each member's bursts.
//   tap-relay --tap NAME... --delay-ms 20 [--jitter-ms 0] [--loss 0.1] [--seed 1] --log FILE
//             --ready FILE [--duration-s 120] [--rt-priority 50]
// With --rt-priority it runs SCHED_FIFO: it stands for a link, which does not stall when this
// shared VM is loaded (a warning, not a failure, where that is not permitted).
// Writes FILE given by --ready once every TAP exists; exits on SIGTERM or after --duration-s.
#include <fcntl.h>
#include <linux/if.h>
#include <linux/if_tun.h>
#include <poll.h>
#include <sched.h>
#include <sys/ioctl.h>
#include <unistd.h>

#include <CLI/CLI.hpp>

#include <array>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <map>
#include <queue>
#include <random>
#include <string>
#include <vector>

namespace {
volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }

using Clock = std::chrono::steady_clock;

int open_tap(const std::string& name) {
  const int fd = open("/dev/net/tun", O_RDWR | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) return -1;
  ifreq ifr{};
  ifr.ifr_flags = IFF_TAP | IFF_NO_PI;
  std::snprintf(ifr.ifr_name, IFNAMSIZ, "%s", name.c_str());
  if (ioctl(fd, TUNSETIFF, &ifr) < 0) {
    close(fd);
    return -1;
  }
  return fd;
}

struct Pending {
  Clock::time_point at;
  std::uint64_t order;
  int out;
  std::vector<std::uint8_t> frame;
  bool operator>(const Pending& o) const { return at != o.at ? at > o.at : order > o.order; }
};

bool is_udp4(const std::uint8_t* f, std::size_t n) {
  return n >= 14 + 20 + 8 && f[12] == 0x08 && f[13] == 0x00 && (f[14] >> 4) == 4 && f[14 + 9] == 17;
}
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"tap-relay: a delaying, lossy Ethernet hub over TAP devices (netem in user space)"};
  std::vector<std::string> taps;
  double delay_ms = 20, jitter_ms = 0, loss = 0, duration_s = 120;
  unsigned seed = 1;
  int rt_priority = 0;
  std::string log_path, ready;
  app.add_option("--tap", taps, "TAP device to create (one per member)")->required();
  app.add_option("--delay-ms", delay_ms, "one-way delay");
  app.add_option("--jitter-ms", jitter_ms, "+ uniform 0..jitter");
  app.add_option("--loss", loss, "drop probability of an IPv4 UDP frame, per destination");
  app.add_option("--seed", seed);
  app.add_option("--log", log_path, "log of the UDP frames read")->required();
  app.add_option("--ready", ready, "file written once the TAPs exist")->required();
  app.add_option("--duration-s", duration_s, "exit after this long");
  app.add_option("--rt-priority", rt_priority, "SCHED_FIFO priority (0: normal scheduling)");
  CLI11_PARSE(app, argc, argv);

  if (rt_priority > 0) {
    sched_param sp{};
    sp.sched_priority = rt_priority;
    if (sched_setscheduler(0, SCHED_FIFO, &sp) != 0)
      std::fprintf(stderr, "tap-relay: SCHED_FIFO %d: %s (running at normal priority)\n", rt_priority, std::strerror(errno));
  }
  std::vector<int> fds;
  for (const auto& t : taps) {
    const int fd = open_tap(t);
    if (fd < 0) {
      std::fprintf(stderr, "tap-relay: cannot create TAP %s: %s\n", t.c_str(), std::strerror(errno));
      return 1;
    }
    fds.push_back(fd);
  }
  std::FILE* log = std::fopen(log_path.c_str(), "w");
  if (!log) return std::fprintf(stderr, "tap-relay: %s: %s\n", log_path.c_str(), std::strerror(errno)), 1;
  std::signal(SIGTERM, on_signal);
  std::signal(SIGINT, on_signal);
  if (std::FILE* r = std::fopen(ready.c_str(), "w")) std::fclose(r);

  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  std::priority_queue<Pending, std::vector<Pending>, std::greater<>> queue;
  std::map<std::array<std::uint8_t, 6>, int> owner;  // learnt: MAC -> TAP index
  std::uint64_t order = 0, dropped = 0, forwarded = 0;
  const Clock::time_point start = Clock::now();
  const Clock::time_point end = start + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(duration_s));
  std::vector<pollfd> pfd(fds.size());
  for (std::size_t i = 0; i < fds.size(); ++i) pfd[i] = {fds[i], POLLIN, 0};
  std::vector<std::uint8_t> buf(65536);
  while (!g_stop && Clock::now() < end) {
    // Release what is due, then sleep until the next release or a frame.
    Clock::time_point now = Clock::now();
    while (!queue.empty() && queue.top().at <= now) {
      const auto& p = queue.top();
      if (write(fds[static_cast<std::size_t>(p.out)], p.frame.data(), p.frame.size()) > 0) ++forwarded;
      queue.pop();
    }
    int timeout_ms = 50;
    if (!queue.empty())
      timeout_ms = static_cast<int>(std::chrono::ceil<std::chrono::milliseconds>(queue.top().at - now).count());
    timespec ts{timeout_ms / 1000, (timeout_ms % 1000) * 1000000L};
    if (!queue.empty()) {  // sub-millisecond precision for the next release
      const auto ns = std::chrono::duration_cast<std::chrono::nanoseconds>(queue.top().at - now).count();
      ts = {static_cast<time_t>(ns / 1000000000), static_cast<long>(ns % 1000000000)};
    }
    if (ppoll(pfd.data(), pfd.size(), &ts, nullptr) <= 0) continue;
    now = Clock::now();
    for (std::size_t i = 0; i < fds.size(); ++i) {
      if (!(pfd[i].revents & POLLIN)) continue;
      for (;;) {
        const ssize_t n = read(fds[i], buf.data(), buf.size());
        if (n <= 0) break;
        const auto len = static_cast<std::size_t>(n);
        if (len < 14) continue;
        std::array<std::uint8_t, 6> src{}, dst{};
        std::memcpy(dst.data(), buf.data(), 6);
        std::memcpy(src.data(), buf.data() + 6, 6);
        owner[src] = static_cast<int>(i);
        const bool udp = is_udp4(buf.data(), len);
        if (udp) {
          const std::uint8_t* ip = buf.data() + 14;
          const std::size_t ihl = static_cast<std::size_t>(ip[0] & 0x0f) * 4;
          const unsigned dport = len >= 14 + ihl + 4 ? (ip[ihl + 2] << 8 | ip[ihl + 3]) : 0;
          std::fprintf(log, "%lld %zu %u.%u.%u.%u %u %zu\n",
                       static_cast<long long>(std::chrono::duration_cast<std::chrono::nanoseconds>(now - start).count()), i, ip[16], ip[17],
                       ip[18], ip[19], dport, len);
        }
        const bool multicast = dst[0] & 1;
        const auto known = owner.find(dst);
        for (std::size_t j = 0; j < fds.size(); ++j) {
          if (j == i || (!multicast && known != owner.end() && known->second != static_cast<int>(j))) continue;
          if (udp && u(rng) < loss) {
            ++dropped;
            continue;
          }
          const auto d = std::chrono::duration<double, std::milli>(delay_ms + jitter_ms * u(rng));
          queue.push({now + std::chrono::duration_cast<Clock::duration>(d), order++, static_cast<int>(j),
                      std::vector<std::uint8_t>(buf.begin(), buf.begin() + n)});
        }
      }
    }
  }
  std::fprintf(log, "# forwarded %llu dropped %llu\n", static_cast<unsigned long long>(forwarded), static_cast<unsigned long long>(dropped));
  std::fclose(log);
  return 0;
}
