// LatestCell benchmarks: read with a writer hammering the cell from the other core, and write with
// a reader polling it from the other core; 64-byte and 4 KiB payloads. Benchmark thread on CPU 0,
// the peer on CPU 1; real time. "retries" counts seqlock retries per read (torn attempts).
#include <benchmark/benchmark.h>

#include <atomic>
#include <cstring>
#include <thread>

#include "shared/latest_cell.hpp"
#include "pin.hpp"

namespace {

using namespace reflex;

template <std::size_t N>
struct Payload {
  std::uint64_t w[N / 8];
};

// Peer thread that runs `fn` on CPU 1 until stopped.
class Peer {
 public:
  template <class Fn>
  explicit Peer(Fn fn) : t_([this, fn] {
    bench::pin_this_thread(bench::kPeerCpu);
    started_.store(true, std::memory_order_release);
    while (!stop_.load(std::memory_order_relaxed)) fn();
  }) {
    while (!started_.load(std::memory_order_acquire)) bench::relax();
  }
  ~Peer() {
    stop_.store(true, std::memory_order_relaxed);
    t_.join();
  }

 private:
  std::atomic<bool> stop_{false}, started_{false};
  std::thread t_;
};

template <std::size_t N>
void BM_ReadWithWriter(benchmark::State& state) {
  using P = Payload<N>;
  LocalLatestCell<P> local;
  auto& cell = local.cell();
  const bool with_peer = state.range(0) != 0;
  std::uint64_t c = 0;
  P w{};
  std::unique_ptr<Peer> peer;
  if (with_peer)
    peer = std::make_unique<Peer>([&] {
      ++c;
      for (auto& x : w.w) x = c;
      cell.write(w);
    });
  bench::pin_this_thread(bench::kMainCpu);
  P r{};
  std::uint64_t retries = 0;
  for (auto _ : state) {
    while (!cell.try_read(r)) {
      ++retries;
      bench::relax();
    }
    benchmark::DoNotOptimize(r);
  }
  peer.reset();
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * N));
  state.counters["retries_per_read"] =
      benchmark::Counter(static_cast<double>(retries) / static_cast<double>(state.iterations()));
}

template <std::size_t N>
void BM_WriteWithReader(benchmark::State& state) {
  using P = Payload<N>;
  LocalLatestCell<P> local;
  auto& cell = local.cell();
  const bool with_peer = state.range(0) != 0;
  std::unique_ptr<Peer> peer;
  if (with_peer)
    peer = std::make_unique<Peer>([&] {
      P r{};
      if (cell.try_read(r)) benchmark::DoNotOptimize(r);
    });
  bench::pin_this_thread(bench::kMainCpu);
  P w{};
  std::uint64_t c = 0;
  for (auto _ : state) {
    ++c;
    w.w[0] = c;
    cell.write(w);
  }
  peer.reset();
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * N));
}

// Arg 0: alone (reference), 1: with the concurrent peer on the other core.
BENCHMARK_TEMPLATE(BM_ReadWithWriter, 64)->Name("cell_read/64B")->ArgName("writer")->Arg(0)->Arg(1)->UseRealTime();
BENCHMARK_TEMPLATE(BM_ReadWithWriter, 4096)->Name("cell_read/4KiB")->ArgName("writer")->Arg(0)->Arg(1)->UseRealTime();
BENCHMARK_TEMPLATE(BM_WriteWithReader, 64)->Name("cell_write/64B")->ArgName("reader")->Arg(0)->Arg(1)->UseRealTime();
BENCHMARK_TEMPLATE(BM_WriteWithReader, 4096)->Name("cell_write/4KiB")->ArgName("reader")->Arg(0)->Arg(1)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
