// RTDB hot calls: DB_put / DB_get (CAMBADA C API) and the typed C++ put/get, for a 64-byte and a
// 4 KiB item, uncontended, plus DB_get of the 64-byte item while another thread keeps writing it.
// Target (issue 2): a 64-byte DB_get under 100 ns.
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <thread>

#include "linux_side/rtdb/include/rtdb.h"
#include "linux_side/rtdb/rtdb.hpp"

namespace rtdb = reflex::rtdb;

namespace {

struct Item64 {
  std::array<std::uint64_t, 8> w;
};
struct Item4k {
  std::array<std::uint64_t, 512> w;
};

// The C API reads its config from a file: a generated table (CAMBADA's rtdb.ini format) whose sizes
// need no registry entry.
constexpr const char* kTable =
    "## item 0 ITEM64 Item64\n## item 1 ITEM4K Item4k\n"
    "# 0 me\n0 64 50 s\n1 4096 50 s\n# 1 mate\n0 64 50 s\n1 4096 50 s\n";
constexpr int ITEM64 = 0, ITEM4K = 1;

struct Env {
  std::string table, region;
  Env() {
    table = "/tmp/reflex-bench-rtdb-" + std::to_string(::getpid()) + ".ini";
    region = "reflex.rtdb.bench." + std::to_string(::getpid());
    std::ofstream(table) << kTable;
    ::setenv("REFLEX_RTDB_CONF", table.c_str(), 1);
    ::setenv("REFLEX_RTDB_NAME", region.c_str(), 1);
    ::setenv("AGENT", "me", 1);
    (void)rtdb::Rtdb::remove(region);
    if (DB_init() != 0) std::abort();
  }
  ~Env() {
    DB_free();
    (void)rtdb::Rtdb::remove(region);
    std::remove(table.c_str());
  }
};

Env& env() {
  static Env e;
  return e;
}

rtdb::Rtdb& cxx() {
  static rtdb::Rtdb db = [] {
    env();
    auto d = rtdb::Rtdb::open();
    if (!d) std::abort();
    return std::move(*d);
  }();
  return db;
}

template <class T>
void BM_DB_put(benchmark::State& st, int id) {
  env();
  T v{};
  for (auto _ : st) {
    v.w[0]++;
    benchmark::DoNotOptimize(DB_put(id, &v));
  }
}

template <class T>
void BM_DB_get(benchmark::State& st, int id) {
  env();
  T v{};
  DB_put(id, &v);
  for (auto _ : st) {
    benchmark::DoNotOptimize(DB_get(Whoami(), id, &v));
    benchmark::ClobberMemory();
  }
}

template <class T>
void BM_cxx_put(benchmark::State& st, int id) {
  auto& db = cxx();
  T v{};
  for (auto _ : st) {
    v.w[0]++;
    benchmark::DoNotOptimize(db.put(id, v));
  }
}

template <class T>
void BM_cxx_get(benchmark::State& st, int id) {
  auto& db = cxx();
  T v{};
  (void)db.put(id, v);
  for (auto _ : st) {
    auto r = db.get<T>(db.self(), id);
    benchmark::DoNotOptimize(r);
  }
}

// DB_get of the 64-byte item while a second thread writes it as fast as it can (readers retry
// only when a write overlaps; the writer never waits).
void BM_DB_get_64_with_writer(benchmark::State& st) {
  env();
  std::atomic<bool> stop{false};
  std::thread w([&] {
    Item64 v{};
    while (!stop.load(std::memory_order_relaxed)) {
      v.w[0]++;
      DB_put(ITEM64, &v);
    }
  });
  Item64 v{};
  long failed = 0;
  for (auto _ : st) {
    if (DB_get(Whoami(), ITEM64, &v) < 0) ++failed;
    benchmark::ClobberMemory();
  }
  stop = true;
  w.join();
  st.counters["failed"] = static_cast<double>(failed);
}

void BM_DB_put_64B(benchmark::State& st) { BM_DB_put<Item64>(st, ITEM64); }
BENCHMARK(BM_DB_put_64B);
void BM_DB_put_4KiB(benchmark::State& st) { BM_DB_put<Item4k>(st, ITEM4K); }
BENCHMARK(BM_DB_put_4KiB);
void BM_DB_get_64B(benchmark::State& st) { BM_DB_get<Item64>(st, ITEM64); }
BENCHMARK(BM_DB_get_64B);
void BM_DB_get_4KiB(benchmark::State& st) { BM_DB_get<Item4k>(st, ITEM4K); }
BENCHMARK(BM_DB_get_4KiB);
void BM_cxx_put_64B(benchmark::State& st) { BM_cxx_put<Item64>(st, ITEM64); }
BENCHMARK(BM_cxx_put_64B);
void BM_cxx_put_4KiB(benchmark::State& st) { BM_cxx_put<Item4k>(st, ITEM4K); }
BENCHMARK(BM_cxx_put_4KiB);
void BM_cxx_get_64B(benchmark::State& st) { BM_cxx_get<Item64>(st, ITEM64); }
BENCHMARK(BM_cxx_get_64B);
void BM_cxx_get_4KiB(benchmark::State& st) { BM_cxx_get<Item4k>(st, ITEM4K); }
BENCHMARK(BM_cxx_get_4KiB);
}  // namespace

BENCHMARK(BM_DB_get_64_with_writer)->UseRealTime();

BENCHMARK_MAIN();
