/* A PMAN slave in the manner of CAMBADA's pman-slave-tester, in C: attach to the table, wait for
 * the activation signal, work, report which tick released it, signal the epilogue; SIGINT ends
 * it. Usage: pman_test_slave KEY NAME WORK_MS [MAX_ACTIVATIONS]. Prints "attached NAME" and then
 * "NAME TICK" per activation on stdout. */
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>
#include <unistd.h>

#include "pman.h"

static void sleep_ms(int ms) {
  struct timespec ts;
  ts.tv_sec = ms / 1000;
  ts.tv_nsec = (long)(ms % 1000) * 1000000L;
  while (nanosleep(&ts, &ts) != 0) {
  }
}

int main(int argc, char **argv) {
  sigset_t set;
  key_t key;
  int work_ms, max, n, tries = 0, sig = 0;
  if (argc < 4) return 64;
  key = (key_t)strtol(argv[1], NULL, 0);
  work_ms = atoi(argv[3]);
  max = argc > 4 ? atoi(argv[4]) : 1000000;
  /* Block the activation signal before announcing the pid: none may be lost. */
  sigemptyset(&set);
  sigaddset(&set, PMAN_ACTIVATE_SIG);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  sigprocmask(SIG_BLOCK, &set, NULL);
  while (PMAN_init2(key, key, NULL, 0, PMAN_ATTACH) < 0) { /* the master may not be up yet */
    PMAN_close(PMAN_CLFREE);                                 /* as CAMBADA's slaves do: harmless */
    if (++tries > 1000) return 2;
    sleep_ms(10);
  }
  if (PMAN_attach(argv[2], getpid()) != 0) return 3;
  printf("attached %s\n", argv[2]);
  fflush(stdout);
  for (n = 0; n < max; ++n) {
    if (sigwait(&set, &sig) != 0 || sig != PMAN_ACTIVATE_SIG) break;
    printf("%s %d\n", argv[2], p_table->ticks - 1);
    fflush(stdout);
    if (work_ms > 0) sleep_ms(work_ms);
    if (PMAN_epilogue(argv[2]) != 0) return 4;
  }
  PMAN_close(PMAN_CLLEAVE);
  return 0;
}
