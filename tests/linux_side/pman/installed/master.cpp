// A PMAN master in the manner of CAMBADA's pman-master-tester: create the process table (keys of
// pmandefs.h offset by $AGENT), load pman.conf, slave1 precedes slave2, tick periodically; then
// check from the table itself (CAMBADA's public PROC_TABLE_TYPE) that every release of slave2
// followed an epilogue of slave1, print each process's counts, and free the table.
// Usage: master pman.conf TICKS PERIOD_MS
#include <signal.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "pman.h"
#include "pmandefs.h"

static bool attached_all() {
  PROC_TYPE p;
  for (int r = PMAN_query(&p, 1); r == 0; r = PMAN_query(&p, 0))
    if (p.PROC_id == PMAN_NOPID) return false;
  return true;
}

int main(int argc, char* argv[]) {
  if (argc != 4) {
    std::fprintf(stderr, "USAGE: %s config-file ticks period-ms\n", argv[0]);
    return EXIT_FAILURE;
  }
  int pmanstat = PMAN_init(SHMEM_OCAM_PMAN_KEY, SEM_OCAM_PMAN_KEY, (void*)linux_sched_fifo, sizeof(int), PMAN_NEW);
  if (pmanstat != 0 && pmanstat != -3) {
    std::fprintf(stderr, "ERROR: PMAN_init failed (return code %d)\n", pmanstat);
    return 1;
  }
  FILE* f = std::fopen(argv[1], "r");
  if (!f) return 2;
  char line[256], pname[64];
  int pper, ppha, pddln, pprio;
  while (std::fgets(line, sizeof line, f))
    if (line[0] != '#' && std::sscanf(line, "%63s %d %d %d %d", pname, &pper, &ppha, &pddln, &pprio) == 5)
      if (PMAN_procadd(pname, PMAN_NOPID, pper, ppha, pddln, &pprio, sizeof(pprio)) != 0) return 3;
  std::fclose(f);
  if (PMAN_prec_add((char*)"slave1", (char*)"slave2") != 0) return 4;
  for (int i = 0; i < 1000 && !attached_all(); ++i) usleep(10000);
  if (!attached_all()) return 5;
  std::printf("master: all attached\n");
  std::fflush(stdout);
  const int ticks = std::atoi(argv[2]), period_us = std::atoi(argv[3]) * 1000;
  for (int t = 0; t < ticks; ++t) {
    PMAN_tick();
    usleep(static_cast<useconds_t>(period_us));
  }
  // slave2 is released only after slave1's epilogue of the same tick: check the trace.
  int s1 = -1, s2 = -1, done1 = 0, bad = 0;
  for (int i = 0; i < PROC_TABLE_SIZE; ++i) {
    if (std::strcmp(p_table->proc[i].PROC_name, "slave1") == 0) s1 = i;
    if (std::strcmp(p_table->proc[i].PROC_name, "slave2") == 0) s2 = i;
  }
  for (int k = p_table->evt_firstindex; k != p_table->evt_lastindex; k = (k + 1) % PMAN_TRACE_SIZE) {
    const PROC_TRACE_DATA& e = p_table->evt_trace[k];
    if (e.pindex == s1 && e.etype == 'E') ++done1;
    if (e.pindex == s2 && e.etype == 'R' && done1-- <= 0) ++bad;
  }
  PROC_TYPE p;
  for (int r = PMAN_query(&p, 1); r == 0; r = PMAN_query(&p, 0))
    std::printf("proc %s nact %u ndm %u\n", p.PROC_name, p.PROC_nact, p.PROC_ndm);
  std::printf("master: ticks %d, precedence violations %d\n", p_table->ticks, bad);
  PMAN_print();
  PMAN_close(PMAN_CLFREE);
  return bad == 0 ? 0 : 6;
}
