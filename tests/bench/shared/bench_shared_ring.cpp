// SPSC ring benchmarks: reflex::SpscRing vs boost::lockfree::spsc_queue, same binary, same run,
// same nominal capacity (1024) and element (a 16-byte message). Producer/initiator on CPU 0, the
// peer thread on CPU 1. Throughput: items per second pushed and popped; round trip: one message
// to the peer and back (two queues), time per iteration. Real time, not CPU time.
#include <benchmark/benchmark.h>

#include <atomic>
#include <cstdlib>
#include <memory>
#include <thread>

#include <boost/lockfree/spsc_queue.hpp>

#include "shared/spsc_ring.hpp"
#include "pin.hpp"

namespace {

using namespace reflex;

constexpr std::size_t kCapacity = 1024;

struct Msg {
  std::uint64_t seq;
  std::uint64_t payload;
};

// A common face for both queues.
class OurQueue {
 public:
  OurQueue()
      : mem_(std::aligned_alloc(64, SpscRing<Msg>::bytes_for(kCapacity))),
        prod_(*SpscRing<Msg>::create(mem_, SpscRing<Msg>::bytes_for(kCapacity), kCapacity)),
        cons_(*SpscRing<Msg>::attach(mem_, SpscRing<Msg>::bytes_for(kCapacity))) {}
  ~OurQueue() { std::free(mem_); }
  bool push(const Msg& m) noexcept { return prod_.try_push(m); }
  bool pop(Msg& m) noexcept { return cons_.try_pop(m); }

 private:
  void* mem_;
  SpscRing<Msg> prod_;  // producer's handle (its own cached tail)
  SpscRing<Msg> cons_;  // consumer's handle (its own cached head)
};

class BoostQueue {
 public:
  bool push(const Msg& m) noexcept { return q_.push(m); }
  bool pop(Msg& m) noexcept { return q_.pop(m); }

 private:
  boost::lockfree::spsc_queue<Msg, boost::lockfree::capacity<kCapacity>> q_;
};

template <class Q>
void BM_Throughput(benchmark::State& state) {
  auto q = std::make_unique<Q>();
  std::atomic<bool> ready{false};
  std::atomic<std::uint64_t> received{0}, errors{0};
  constexpr std::uint64_t kStop = ~0ull;
  std::thread consumer([&] {
    bench::pin_this_thread(bench::kPeerCpu);
    ready.store(true, std::memory_order_release);
    std::uint64_t expect = 0, n = 0;
    Msg m{};
    for (;;) {
      if (!q->pop(m)) {
        bench::relax();
        continue;
      }
      if (m.seq == kStop) break;
      if (m.seq != expect) errors.fetch_add(1, std::memory_order_relaxed);
      expect = m.seq + 1;
      ++n;
    }
    received.store(n, std::memory_order_release);
  });
  bench::pin_this_thread(bench::kMainCpu);
  while (!ready.load(std::memory_order_acquire)) bench::relax();
  std::uint64_t seq = 0;
  for (auto _ : state) {
    const Msg m{seq++, 42};
    while (!q->push(m)) bench::relax();
  }
  while (!q->push(Msg{kStop, 0})) bench::relax();
  consumer.join();
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
  state.counters["lost"] = static_cast<double>(seq - received.load());
  state.counters["order_errors"] = static_cast<double>(errors.load());
}

template <class Q>
void BM_RoundTrip(benchmark::State& state) {
  auto ping = std::make_unique<Q>();
  auto pong = std::make_unique<Q>();
  std::atomic<bool> ready{false};
  constexpr std::uint64_t kStop = ~0ull;
  std::thread echo([&] {
    bench::pin_this_thread(bench::kPeerCpu);
    ready.store(true, std::memory_order_release);
    Msg m{};
    for (;;) {
      if (!ping->pop(m)) {
        bench::relax();
        continue;
      }
      while (!pong->push(m)) bench::relax();
      if (m.seq == kStop) break;
    }
  });
  bench::pin_this_thread(bench::kMainCpu);
  while (!ready.load(std::memory_order_acquire)) bench::relax();
  std::uint64_t seq = 0, errors = 0;
  Msg back{};
  for (auto _ : state) {
    while (!ping->push(Msg{seq, 7})) bench::relax();
    while (!pong->pop(back)) bench::relax();
    if (back.seq != seq) ++errors;
    ++seq;
  }
  while (!ping->push(Msg{kStop, 0})) bench::relax();
  while (!pong->pop(back)) bench::relax();
  echo.join();
  state.counters["order_errors"] = static_cast<double>(errors);
}

// One thread pushes 16 then pops 16: the instruction cost of the queue alone, without the
// cross-core cache traffic and scheduling the two-thread benchmarks include (robust on a busy box).
template <class Q>
void BM_SameThread(benchmark::State& state) {
  auto q = std::make_unique<Q>();
  bench::pin_this_thread(bench::kMainCpu);
  Msg m{1, 2}, out{};
  for (auto _ : state) {
    for (int i = 0; i < 16; ++i) benchmark::DoNotOptimize(q->push(m));
    for (int i = 0; i < 16; ++i) benchmark::DoNotOptimize(q->pop(out));
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * 16));
}

BENCHMARK_TEMPLATE(BM_SameThread, OurQueue)->Name("ring_same_thread/reflex")->UseRealTime();
BENCHMARK_TEMPLATE(BM_SameThread, BoostQueue)->Name("ring_same_thread/boost")->UseRealTime();
BENCHMARK_TEMPLATE(BM_Throughput, OurQueue)->Name("ring_throughput/reflex")->UseRealTime()->MinTime(0.5);
BENCHMARK_TEMPLATE(BM_Throughput, BoostQueue)->Name("ring_throughput/boost")->UseRealTime()->MinTime(0.5);
BENCHMARK_TEMPLATE(BM_RoundTrip, OurQueue)->Name("ring_roundtrip/reflex")->UseRealTime()->MinTime(0.5);
BENCHMARK_TEMPLATE(BM_RoundTrip, BoostQueue)->Name("ring_roundtrip/boost")->UseRealTime()->MinTime(0.5);

}  // namespace

BENCHMARK_MAIN();
