// A PMAN slave in the manner of CAMBADA's pman-slave-tester and agent: attach (retrying while the
// master is not up), wait for PMAN_ACTIVATE_SIG with sigsuspend as CAMBADA's agent does, work, then
// PMAN_epilogue; SIGINT (PMAN_close(PMAN_CLFREE) of the master) ends it. Usage: slave NAME WORK_MS
#include <signal.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>

#include "pman.h"
#include "pmandefs.h"

static volatile sig_atomic_t activated = 0, running = 1;

static void handler(int sig) {
  if (sig == PMAN_ACTIVATE_SIG) activated = 1;
  else running = 0;
}

int main(int argc, char* argv[]) {
  if (argc != 3) return 64;
  char* pname = argv[1];
  const int work_ms = std::atoi(argv[2]);
  sigset_t mask, waitmask;
  sigemptyset(&mask);
  sigaddset(&mask, PMAN_ACTIVATE_SIG);
  sigaddset(&mask, SIGINT);
  sigprocmask(SIG_BLOCK, &mask, &waitmask);
  struct sigaction sa = {};
  sa.sa_handler = handler;
  sigemptyset(&sa.sa_mask);
  sigaction(PMAN_ACTIVATE_SIG, &sa, NULL);
  sigaction(SIGINT, &sa, NULL);
  int pmanstat = -1;
  for (int tries = 0; pmanstat < 0; ++tries) {
    if ((pmanstat = PMAN_init(SHMEM_OCAM_PMAN_KEY, SEM_OCAM_PMAN_KEY, NULL, 0, PMAN_ATTACH)) < 0) {
      PMAN_close(PMAN_CLFREE);
      if (tries > 500) return 2;
      usleep(10000);
    }
  }
  if ((pmanstat = PMAN_attach(pname, getpid())) < 0) {
    std::fprintf(stderr, "PMAN slave : [%s]: PMAN_attach failed (return code %d)\n", pname, pmanstat);
    return 3;
  }
  int n = 0;
  while (running) {
    while (!activated && running) sigsuspend(&waitmask);
    if (!running) break;
    activated = 0;
    std::printf("%s %d\n", pname, p_table->ticks - 1);
    std::fflush(stdout);
    usleep(static_cast<useconds_t>(work_ms) * 1000);
    PMAN_epilogue(pname);
    ++n;
  }
  PMAN_close(PMAN_CLLEAVE);
  std::fprintf(stderr, "%s: %d activations\n", pname, n);
  return 0;
}
