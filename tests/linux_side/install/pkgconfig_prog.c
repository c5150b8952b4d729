/* An RTAI user-space program as it was written for RTAI: built with
 * `cc prog.c $(pkg-config --cflags --libs reflex-rtai)` against an installed reflex. */
#include <rtai_lxrt.h>
#include <rtai_mbx.h>
#include <stdio.h>

int main(void) {
  RT_TASK *t = rt_task_init(nam2num("PKGC"), 0, 0, 0);
  MBX *m = rt_mbx_init(nam2num("PKGMBX"), 64);
  if (!t || !m) return 1;
  int v = 42, got = 0;
  if (rt_mbx_send(m, &v, sizeof v) != 0 || rt_mbx_receive(m, &got, sizeof got) != 0 || got != 42) return 2;
  rt_mbx_delete(m);
  rt_task_delete(t);
  printf("pkg-config ok %d\n", got);
  return 0;
}
