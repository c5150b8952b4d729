// SPSC ring benchmarks: reflex::SpscRing vs boost::lockfree::spsc_queue, same binary, same run,
// same nominal capacity (1024) and element (a 16-byte message). Producer/initiator on CPU 0, the
// peer thread on CPU 1. Throughput: items per second pushed and popped; round trip: one message
// to the peer and back (two queues), time per iteration. Real time, not CPU time.
// The ring_paired/* rows are the side-by-side comparison that holds on a busy machine: each
// iteration times one block of the reflex ring and one of boost's, back to back, in alternating
// order, and the row reports the median of the per-iteration speed ratios (boost time / reflex
// time: > 1 means reflex is faster) with its quartiles. A stall hits one block pair, not a side.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdlib>
#include <memory>
#include <thread>
#include <vector>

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

// ---- paired rows ----------------------------------------------------------------------------

double now_ns() noexcept {
  return std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// Per-iteration block times of both queues and the counters every paired row reports.
struct PairedSamples {
  std::vector<double> ours, boost;
  void report(benchmark::State& state, const char* unit) const {
    std::vector<double> ratio, o = ours, b = boost;
    for (std::size_t i = 0; i < ours.size(); ++i) ratio.push_back(boost[i] / ours[i]);
    auto at = [](std::vector<double>& v, double q) {
      std::sort(v.begin(), v.end());
      return v.empty() ? 0.0 : v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1))];
    };
    state.counters[std::string("reflex_") + unit] = at(o, 0.5);
    state.counters[std::string("boost_") + unit] = at(b, 0.5);
    state.counters["speedup_q25"] = at(ratio, 0.25);
    state.counters["speedup"] = at(ratio, 0.5);
    state.counters["speedup_q75"] = at(ratio, 0.75);
  }
};

// Which queue goes first in iteration r: alternate, so neither always runs on a warmed cache.
bool ours_first(std::int64_t r) noexcept { return r % 2 == 0; }

template <class Q>
double same_thread_block(Q& q, int n) {
  Msg m{1, 2}, out{};
  const double t0 = now_ns();
  for (int it = 0; it < n; ++it) {
    for (int i = 0; i < 16; ++i) benchmark::DoNotOptimize(q.push(m));
    for (int i = 0; i < 16; ++i) benchmark::DoNotOptimize(q.pop(out));
  }
  return (now_ns() - t0) / (n * 32.0);
}

void BM_PairedSameThread(benchmark::State& state) {
  auto ours = std::make_unique<OurQueue>();
  auto boost = std::make_unique<BoostQueue>();
  bench::pin_this_thread(bench::kMainCpu);
  PairedSamples s;
  std::int64_t r = 0;
  for (auto _ : state) {
    for (int k = 0; k < 2; ++k) {
      if ((k == 0) == ours_first(r)) s.ours.push_back(same_thread_block(*ours, 2000));
      else s.boost.push_back(same_thread_block(*boost, 2000));
    }
    ++r;
  }
  s.report(state, "ns_per_op");
}

constexpr int kPairedTrips = 2000;       // round trips per block
constexpr int kPairedItems = 100000;     // items per throughput block

// The peer of the paired cross-core rows: follows the same schedule as the main thread.
template <class F>
std::thread paired_peer(std::int64_t rounds, F&& serve) {
  return std::thread([rounds, serve] {
    bench::pin_this_thread(bench::kPeerCpu);
    for (std::int64_t r = 0; r < rounds; ++r)
      for (int k = 0; k < 2; ++k) serve((k == 0) == ours_first(r));
  });
}

template <class Q>
void echo_block(Q& ping, Q& pong) {
  Msg m{};
  for (int i = 0; i < kPairedTrips; ++i) {
    while (!ping.pop(m)) bench::relax();
    while (!pong.push(m)) bench::relax();
  }
}

template <class Q>
double trip_block(Q& ping, Q& pong, std::uint64_t& errors) {
  Msg back{};
  const double t0 = now_ns();
  for (int i = 0; i < kPairedTrips; ++i) {
    while (!ping.push(Msg{static_cast<std::uint64_t>(i), 7})) bench::relax();
    while (!pong.pop(back)) bench::relax();
    if (back.seq != static_cast<std::uint64_t>(i)) ++errors;
  }
  return (now_ns() - t0) / kPairedTrips;
}

void BM_PairedRoundTrip(benchmark::State& state) {
  OurQueue* ours = new OurQueue[2];
  BoostQueue* boost = new BoostQueue[2];
  std::thread peer = paired_peer(state.max_iterations, [ours, boost](bool o) {
    if (o) echo_block(ours[0], ours[1]);
    else echo_block(boost[0], boost[1]);
  });
  bench::pin_this_thread(bench::kMainCpu);
  PairedSamples s;
  std::uint64_t errors = 0;
  std::int64_t r = 0;
  for (auto _ : state) {
    for (int k = 0; k < 2; ++k) {
      if ((k == 0) == ours_first(r)) s.ours.push_back(trip_block(ours[0], ours[1], errors));
      else s.boost.push_back(trip_block(boost[0], boost[1], errors));
    }
    ++r;
  }
  peer.join();
  delete[] ours;
  delete[] boost;
  s.report(state, "ns_per_trip");
  state.counters["order_errors"] = static_cast<double>(errors);
}

template <class Q>
void drain_block(Q& q, std::atomic<std::int64_t>& done, std::atomic<std::uint64_t>& errors) {
  Msg m{};
  for (int i = 0; i < kPairedItems; ++i) {
    while (!q.pop(m)) bench::relax();
    if (m.seq != static_cast<std::uint64_t>(i)) errors.fetch_add(1, std::memory_order_relaxed);
  }
  done.fetch_add(1, std::memory_order_release);
}

// Time to push a block and see the consumer finish it, per item.
template <class Q>
double fill_block(Q& q, std::atomic<std::int64_t>& done, std::int64_t& blocks) {
  const double t0 = now_ns();
  for (int i = 0; i < kPairedItems; ++i)
    while (!q.push(Msg{static_cast<std::uint64_t>(i), 42})) bench::relax();
  ++blocks;
  while (done.load(std::memory_order_acquire) < blocks) bench::relax();
  return (now_ns() - t0) / kPairedItems;
}

void BM_PairedThroughput(benchmark::State& state) {
  auto ours = std::make_unique<OurQueue>();
  auto boost = std::make_unique<BoostQueue>();
  std::atomic<std::int64_t> done{0};
  std::atomic<std::uint64_t> errors{0};
  std::thread peer = paired_peer(state.max_iterations, [&ours, &boost, &done, &errors](bool o) {
    if (o) drain_block(*ours, done, errors);
    else drain_block(*boost, done, errors);
  });
  bench::pin_this_thread(bench::kMainCpu);
  PairedSamples s;
  std::int64_t r = 0, blocks = 0;
  for (auto _ : state) {
    for (int k = 0; k < 2; ++k) {
      if ((k == 0) == ours_first(r)) s.ours.push_back(fill_block(*ours, done, blocks));
      else s.boost.push_back(fill_block(*boost, done, blocks));
    }
    ++r;
  }
  peer.join();
  s.report(state, "ns_per_item");
  state.counters["order_errors"] = static_cast<double>(errors.load());
}

BENCHMARK_TEMPLATE(BM_SameThread, OurQueue)->Name("ring_same_thread/reflex")->UseRealTime();
BENCHMARK_TEMPLATE(BM_SameThread, BoostQueue)->Name("ring_same_thread/boost")->UseRealTime();
BENCHMARK_TEMPLATE(BM_Throughput, OurQueue)->Name("ring_throughput/reflex")->UseRealTime()->MinTime(0.5);
BENCHMARK_TEMPLATE(BM_Throughput, BoostQueue)->Name("ring_throughput/boost")->UseRealTime()->MinTime(0.5);
BENCHMARK_TEMPLATE(BM_RoundTrip, OurQueue)->Name("ring_roundtrip/reflex")->UseRealTime()->MinTime(0.5);
BENCHMARK_TEMPLATE(BM_RoundTrip, BoostQueue)->Name("ring_roundtrip/boost")->UseRealTime()->MinTime(0.5);
// A fixed number of block pairs: the peer thread follows the same schedule.
BENCHMARK(BM_PairedSameThread)->Name("ring_paired/same_thread")->Iterations(200)->UseRealTime();
BENCHMARK(BM_PairedRoundTrip)->Name("ring_paired/roundtrip")->Iterations(200)->UseRealTime();
BENCHMARK(BM_PairedThroughput)->Name("ring_paired/throughput")->Iterations(200)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
