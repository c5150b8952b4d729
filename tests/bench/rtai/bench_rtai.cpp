// Benchmarks of the RTAI emulation's hot calls (its own registry namespace, removed at exit).
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <atomic>
#include <cstdlib>
#include <semaphore>
#include <string>
#include <thread>

#include "rtai_lxrt.h"
#include "rtai_mbx.h"
#include "rtai_msg.h"
#include "rtai_sem.h"

namespace {

void BM_rt_get_time(benchmark::State& st) {
  for (auto _ : st) benchmark::DoNotOptimize(rt_get_time());
}
BENCHMARK(BM_rt_get_time);

void BM_sem_signal_wait_uncontended(benchmark::State& st) {
  SEM* s = rt_sem_init(0, 0);
  for (auto _ : st) {
    rt_sem_signal(s);
    benchmark::DoNotOptimize(rt_sem_wait(s));
  }
  rt_sem_delete(s);
}
BENCHMARK(BM_sem_signal_wait_uncontended);

void BM_mbx_send_receive_64B(benchmark::State& st) {
  MBX* m = rt_mbx_init(0, 256);
  char buf[64] = {};
  for (auto _ : st) {
    rt_mbx_send_if(m, buf, 64);
    benchmark::DoNotOptimize(rt_mbx_receive_if(m, buf, 64));
  }
  rt_mbx_delete(m);
}
BENCHMARK(BM_mbx_send_receive_64B);

// One round trip = two blocking hand-overs between two threads.
void BM_sem_pingpong(benchmark::State& st) {
  SEM* ping = rt_sem_init(0, 0);
  SEM* pong = rt_sem_init(0, 0);
  std::atomic<bool> stop{false};
  std::thread partner([&] {
    rt_task_init_schmod(0, 10, 0, 0, SCHED_OTHER, 0xFF);
    while (true) {
      rt_sem_wait(ping);
      if (stop.load()) break;
      rt_sem_signal(pong);
    }
    rt_task_delete(rt_whoami());
  });
  rt_task_init_schmod(0, 10, 0, 0, SCHED_OTHER, 0xFF);
  for (auto _ : st) {
    rt_sem_signal(ping);
    rt_sem_wait(pong);
  }
  stop.store(true);
  rt_sem_signal(ping);
  partner.join();
  rt_task_delete(rt_whoami());
  rt_sem_delete(ping);
  rt_sem_delete(pong);
}
BENCHMARK(BM_sem_pingpong)->UseRealTime();

void BM_std_binary_semaphore_pingpong(benchmark::State& st) {
  std::binary_semaphore ping{0}, pong{0};
  std::atomic<bool> stop{false};
  std::thread partner([&] {
    while (true) {
      ping.acquire();
      if (stop.load()) break;
      pong.release();
    }
  });
  for (auto _ : st) {
    ping.release();
    pong.acquire();
  }
  stop.store(true);
  ping.release();
  partner.join();
}
BENCHMARK(BM_std_binary_semaphore_pingpong)->UseRealTime();

void BM_rpc_roundtrip(benchmark::State& st) {
  std::atomic<RT_TASK*> server{nullptr};
  std::thread srv([&] {
    server.store(rt_task_init_schmod(0, 10, 0, 0, SCHED_OTHER, 0xFF));
    unsigned long v = 0;
    while (RT_TASK* from = rt_receive(nullptr, &v)) {
      rt_return(from, v + 1);
      if (v == ~0ul) break;
    }
    rt_task_delete(rt_whoami());
  });
  while (!server.load()) std::this_thread::yield();
  rt_task_init_schmod(0, 10, 0, 0, SCHED_OTHER, 0xFF);
  unsigned long r = 0;
  for (auto _ : st) rt_rpc(server.load(), 1, &r);
  rt_rpc(server.load(), ~0ul, &r);
  srv.join();
  rt_task_delete(rt_whoami());
}
BENCHMARK(BM_rpc_roundtrip)->UseRealTime();

}  // namespace

int main(int argc, char** argv) {
  const std::string ns = "reflex-rtai-bench-" + std::to_string(::getpid());
  ::setenv("REFLEX_RTAI_NAMESPACE", ns.c_str(), 1);
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  reflex_rtai_unlink();
  return 0;
}
