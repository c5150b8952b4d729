/* Uses both installed C APIs the way an RTAI/CAMBADA agent does: a periodic RTAI task that writes
 * an RTDB item and reads it back. Prints "consumer ok <n>" and exits 0 on success. */
#include <rtai_lxrt.h>
#include <rtai_sem.h>
#include <rtdb.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

int main(void) {
  char conf[512];
  snprintf(conf, sizeof conf, "%s/rtdb.conf", REFLEX_CONF_DIR);
  setenv("REFLEX_RTDB_CONF", conf, 0);
  if (DB_init() != 0) {
    fprintf(stderr, "DB_init: %s\n", DB_error());
    return 1;
  }
  RT_TASK *task = rt_task_init_schmod(nam2num("CONSUM"), 0, 0, 0, 0, 0);
  if (!task) {
    fprintf(stderr, "rt_task_init_schmod failed\n");
    return 2;
  }
  SEM *sem = rt_typed_sem_init(nam2num("CSEM"), 1, BIN_SEM);
  if (!sem || rt_sem_wait(sem) < 0 || rt_sem_signal(sem) < 0) {
    fprintf(stderr, "semaphore failed\n");
    return 3;
  }
  rt_set_oneshot_mode();
  start_rt_timer(0);
  const RTIME period = nano2count(1000000); /* 1 ms */
  rt_task_make_periodic(task, rt_get_time() + period, period);
  int loops = 0;
  for (int i = 0; i < 5; ++i) {
    rt_task_wait_period();
    ++loops;
  }
  /* Item 1 (OBSTACLES_FR in the installed rtdb.conf, written by robot agents), then read back. */
  unsigned char item[4096];
  memset(item, 0x5a, sizeof item);
  const int me = Whoami();
  const int put = DB_put(1, item);
  memset(item, 0, sizeof item);
  const int age = DB_get(me, 1, item);
  rt_sem_delete(sem);
  rt_task_delete(task);
  stop_rt_timer();
  DB_free();
  /* DB_put returns the item's size (as CAMBADA's does), -1 on error */
  if (me < 0 || put < 0 || age < 0 || item[0] != 0x5a) {
    fprintf(stderr, "rtdb: whoami %d put %d age %d byte %d: %s\n", me, put, age, item[0], DB_error());
    return 4;
  }
  printf("consumer ok %d\n", loops);
  return 0;
}
