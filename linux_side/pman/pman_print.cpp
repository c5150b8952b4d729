// PMAN_print, PMAN_print_prec and PMAN_trace_save (include/pman.h): the table for people (80
// columns), its precedences, and the trace file in CAMBADA's format ("<unix time>-trace.txt":
// "PName, PInd, EVT, sec, usec" lines).
#include <cstdio>
#include <cstring>
#include <ctime>

#include "linux_side/pman/include/pman.h"
#include "linux_side/pman/pman_layout.hpp"

namespace {

namespace P = reflex::pman;

const char* status_name(int s) {
  switch (s) {
    case PROC_S_EMPTY: return "empty";
    case PROC_S_ACTIV: return "due";
    case PROC_S_READY: return "running";
    case PROC_S_IDLE: return "idle";
    case PROC_S_PEND: return "waiting";
  }
  return "?";
}

// The table's lock (as pman.cpp's Guard; printing is not on any hot path).
struct Lock {
  pthread_mutex_t* m;
  explicit Lock(PROC_TABLE_TYPE* t) : m(&P::layout_of(t)->ext.lock) {
    if (::pthread_mutex_lock(m) == EOWNERDEAD) ::pthread_mutex_consistent(m);
  }
  ~Lock() { ::pthread_mutex_unlock(m); }
  Lock(const Lock&) = delete;
  Lock& operator=(const Lock&) = delete;
};

}  // namespace

extern "C" {

int PMAN_print(void) {
  if (!p_table) return -1;
  Lock l(p_table);
  const auto& e = P::layout_of(p_table)->ext;
  std::printf("\nPMAN table 0x%x: %d processes, tick %llu\n", static_cast<unsigned>(e.shm_key), p_table->nprocs,
              static_cast<unsigned long long>(e.ticks));
  std::printf("%3s %-14s %7s %4s %4s %8s %4s %-7s %6s %5s %5s\n", "idx", "name", "pid", "per", "ph", "ddln_us", "qos",
              "status", "#act", "#dm", "#over");
  for (int i = 0; i < PROC_TABLE_SIZE; ++i) {
    const auto& p = p_table->proc[i];
    if (!p.PROC_name[0]) continue;
    int prio = 0;
    std::memcpy(&prio, P::layout_of(p_table)->qos[i], sizeof prio);
    std::printf("%3d %-14.14s %7d %4d %4d %8d %4d %-7s %6u %5u %5u\n", i, p.PROC_name, static_cast<int>(p.PROC_id),
                p.PROC_period, p.PROC_phase, p.PROC_deadline, e.qos_size >= sizeof(int) ? prio : 0, status_name(p.PROC_status),
                p.PROC_nact, p.PROC_ndm, e.proc[i].overruns);
  }
  std::printf("(%d free entries)\n", PROC_TABLE_SIZE - p_table->nprocs);
  return 0;
}

int PMAN_print_prec(void) {
  if (!p_table) return -1;
  Lock l(p_table);
  std::printf("\n%3s %-14s %-28s %-14s %-7s %s\n", "idx", "name", "waits for", "successors", "status", "met");
  for (int i = 0; i < PROC_TABLE_SIZE; ++i) {
    const auto& p = p_table->proc[i];
    if (!p.PROC_name[0]) continue;
    char preds[64] = "", succ[64] = "";
    for (const auto& n : p.PROC_pred_name)
      if (n[0]) std::snprintf(preds + std::strlen(preds), sizeof preds - std::strlen(preds), "%s%.12s", preds[0] ? "," : "", n);
    for (int s : p.PROC_succ_index)
      if (s >= 0 && s < PROC_TABLE_SIZE)
        std::snprintf(succ + std::strlen(succ), sizeof succ - std::strlen(succ), "%s%d", succ[0] ? "," : "", s);
    std::printf("%3d %-14.14s %-28.28s %-14.14s %-7s %lx/%lx\n", i, p.PROC_name, preds[0] ? preds : "-", succ[0] ? succ : "-",
                status_name(p.PROC_status), p.PROC_pred_met, p.PROC_pred_mask);
  }
  return 0;
}

int PMAN_trace_save(void) {
  if (!p_table) return -1;
  Lock l(p_table);
  int first = p_table->evt_firstindex, last = p_table->evt_lastindex;
  if (first < 0 || first >= PMAN_TRACE_SIZE || last < 0 || last >= PMAN_TRACE_SIZE) first = last = 0;
  if (first == last) return -2;
  char fname[64];
  std::snprintf(fname, sizeof fname, "%ld-trace.txt", static_cast<long>(std::time(nullptr)));
  FILE* f = std::fopen(fname, "w");
  if (!f) {
    std::fprintf(stderr, "PMAN_trace_save: cannot create %s: %s\n", fname, std::strerror(errno));
    return -3;
  }
  std::fprintf(f, "\n    PName , PInd,EVT,      Instant\n");
  for (int i = first; i != last; i = (i + 1) % PMAN_TRACE_SIZE) {
    const auto& ev = p_table->evt_trace[i];
    const char* name = ev.pindex >= 0 && ev.pindex < PROC_TABLE_SIZE ? p_table->proc[ev.pindex].PROC_name : "?";
    std::fprintf(f, "%10s,%5d, %c ,%5ld,%5ld\n", name, ev.pindex, static_cast<char>(ev.etype), static_cast<long>(ev.etime.tv_sec),
                 static_cast<long>(ev.etime.tv_usec));
  }
  std::fclose(f);
  p_table->evt_firstindex = p_table->evt_lastindex = 0;
  return 0;
}

}  // extern "C"
