// FakeGpio: a GpioBackend with chips and lines in memory, for tests and for machines without a
// GPIO chip. Chips are found by name, label, path or number like libgpiod does; requesting a line
// twice is EBUSY with the owner named; every set() is logged (line, value, order) into a fixed
// array without allocating, and edges are injected with inject_edge().
#pragma once

#include <array>
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <map>
#include <mutex>
#include <string>
#include <vector>

#include "linux_side/hw/gpio_backend.hpp"

namespace reflex::hw {

class FakeGpio final : public GpioBackend {
 public:
  struct Chip {
    std::string name;   // "gpiochip0"
    std::string label;  // "fake-gpio"
    unsigned lines = 32;
  };
  struct Write {
    unsigned chip, line;
    bool value;
    std::uint64_t order;  // global order of writes across lines
  };
  static constexpr std::size_t kMaxWrites = 4096;

  explicit FakeGpio(std::vector<Chip> chips = {{"gpiochip0", "fake-gpio", 32}});

  Result<GpioLine> request_output(const std::string& chip, unsigned offset, bool active_low, bool initial,
                                  const std::string& consumer) override;
  Result<GpioLine> request_edges(const std::string& chip, unsigned offset, bool active_low, Edge edge,
                                 const std::string& consumer) override;
  int set(GpioLine line, bool value) noexcept override;
  EdgeWait wait_edge(GpioLine line, TimePoint deadline, TimePoint& when) noexcept override;
  void release_line(GpioLine line) noexcept override;

  /// Mark a line as used by someone else (a kernel driver, another process).
  void occupy(unsigned chip, unsigned line, std::string owner) { lines_[{chip, line}].consumer = std::move(owner); }
  /// Queue an edge on an input line (wakes a waiter).
  void inject_edge(unsigned chip, unsigned line, TimePoint when);
  /// Physical level of a line (after active-low).
  bool level(unsigned chip, unsigned line) const;
  std::size_t writes() const noexcept { return n_writes_.load(std::memory_order_acquire); }
  const Write& write(std::size_t i) const noexcept { return writes_[i]; }
  int fail_sets = 0;  // > 0: the next N set() calls fail with EIO

 private:
  struct Line {
    std::string consumer;  // empty: free
    bool output = false, active_low = false, level = false;
    std::deque<TimePoint> edges;
  };
  struct Key {
    unsigned chip, line;
    bool operator<(const Key& o) const { return chip != o.chip ? chip < o.chip : line < o.line; }
  };
  Result<unsigned> find_chip(const std::string& spec) const;
  Result<GpioLine> request(const std::string& chip, unsigned offset, bool active_low, bool output, bool initial,
                           const std::string& consumer);

  std::vector<Chip> chips_;
  mutable std::mutex mu_;  // guards lines_ (edge queues); set() on outputs needs no lock after request
  std::condition_variable cv_;
  std::map<Key, Line> lines_;
  std::array<Write, kMaxWrites> writes_{};
  std::atomic<std::size_t> n_writes_{0};
  std::atomic<std::size_t> n_claimed_{0};
};

}  // namespace reflex::hw
