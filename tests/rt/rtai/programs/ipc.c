/* ipc — RTAI semaphores, condition variables, barriers, mailboxes and rt_poll with RTAI's return
 * codes (counts, bytes not transferred, RTE_TIMOUT, RTE_PERM), as LXRT programs check them.
 * Exit 0 and "ipc ok" on success (the first failed check is the exit code). */
#include <rtai_mbx.h>

static SEM *mutex;
static CND *cond;
static volatile int flag;

static void *waker(void *arg)
{
	(void)arg;
	rt_thread_init(0, 3, 0, SCHED_OTHER, 0xFF);
	rt_sem_wait(mutex);
	flag = 1;
	rt_cond_signal(cond);
	rt_sem_signal(mutex);
	rt_thread_delete(NULL);
	return NULL;
}

int main(void)
{
	SEM *s, *b;
	MBX *m, *n;
	char buf[16];
	long th;
	struct rt_poll_s polls[2];
	if (!rt_task_init_schmod(nam2num("IPC"), 5, 0, 0, SCHED_OTHER, 0xFF)) return 100;
	s = rt_typed_sem_init(nam2num("ISEM"), 2, CNT_SEM);
	b = rt_typed_sem_init(nam2num("IBIN"), 3, BIN_SEM | FIFO_Q);
	if (!s || !b || rt_sem_init(nam2num("ISEM"), 0)) return 1;       /* names are unique */
	if (rt_sem_wait(s) != 2 || rt_sem_wait_if(s) != 1 || rt_sem_wait_if(s) > 0) return 2;
	if (rt_sem_wait_timed(s, nano2count(1000000)) != RTE_TIMOUT) return 3;
	if (rt_sem_count(b) != 1 || rt_sem_signal(s) != 0) return 4;
	mutex = rt_typed_sem_init(0, RESEM_RECURS, RES_SEM);
	cond = rt_cond_init(0);
	if (rt_sem_wait(mutex) != 1 || rt_sem_wait(mutex) != 2) return 5;  /* recursive owner */
	th = rt_thread_create(waker, NULL, 0);
	while (!flag) {
		if (rt_cond_wait(cond, mutex) != 0) return 6;
	}
	rt_sem_signal(mutex);
	rt_sem_signal(mutex);
	rt_thread_join(th);
	m = rt_mbx_init(nam2num("IMBX"), 8);
	n = rt_typed_mbx_init(0, 8, PRIO_Q);
	if (rt_mbx_send(m, "abcdefgh", 8) != 0 || rt_mbx_send_if(m, "x", 1) != 1) return 7;
	if (rt_mbx_send_timed(m, "x", 1, nano2count(1000000)) != RTE_TIMOUT) return 8;
	if (rt_mbx_evdrp(m, buf, 4) != 0 || rt_mbx_receive_wp(m, buf, 16) != 8) return 9;
	if (rt_mbx_receive_timed(m, buf, 1, nano2count(1000000)) != RTE_TIMOUT) return 10;
	rt_mbx_ovrwr_send(n, "12345678", 8);
	rt_mbx_ovrwr_send(n, "90", 2);
	polls[0].what = m;
	polls[0].forwhat = RT_POLL_MBX_RECV;
	polls[1].what = n;
	polls[1].forwhat = RT_POLL_MBX_RECV;
	if (rt_poll(polls, 2, 1) != 1 || polls[1].what != NULL) return 11;
	if (rt_mbx_receive(n, buf, 8) != 0 || memcmp(buf, "34567890", 8) != 0) return 12;
	rt_mbx_delete(m);
	rt_mbx_delete(n);
	rt_cond_delete(cond);
	rt_sem_delete(mutex);
	rt_sem_delete(s);
	rt_sem_delete(b);
	rt_task_delete(NULL);
	printf("ipc ok\n");
	return 0;
}
