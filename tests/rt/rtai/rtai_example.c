/* An RTAI user-space (LXRT) program, written exactly as for RTAI: only the library it links
 * differs. A periodic hard real-time task posts a counter through a mailbox and a semaphore,
 * then cleans up. Exit code 0 when every period ran. */
#include <stdio.h>
#include <stdlib.h>

#include <rtai_lxrt.h>
#include <rtai_mbx.h>
#include <rtai_sem.h>

#define TICK_PERIOD 2000000 /* ns */
#define LOOPS 25

int main(void)
{
	RT_TASK *task;
	SEM *sem;
	MBX *mbx;
	RTIME period, t0;
	int i, overruns = 0, received = 0;
	long value;

	rt_allow_nonroot_hrt();
	task = rt_task_init_schmod(nam2num("EXMPL"), 0, 0, 0, SCHED_FIFO, 0x1);
	if (!task) {
		fprintf(stderr, "cannot init task EXMPL\n");
		return 1;
	}
	sem = rt_typed_sem_init(nam2num("EXSEM"), 0, CNT_SEM);
	mbx = rt_mbx_init(nam2num("EXMBX"), LOOPS * sizeof(long));
	if (!sem || !mbx) {
		fprintf(stderr, "cannot init sem/mbx\n");
		return 1;
	}

	rt_set_oneshot_mode();
	start_rt_timer(0);
	period = nano2count(TICK_PERIOD);
	mlockall(MCL_CURRENT | MCL_FUTURE);
	rt_make_hard_real_time();

	t0 = rt_get_time() + period;
	rt_task_make_periodic(task, t0, period);
	for (i = 0; i < LOOPS; i++) {
		if (rt_task_wait_period() == RTE_TMROVRN) {
			overruns++;
		}
		value = i;
		rt_mbx_send_if(mbx, &value, sizeof(value));
		rt_sem_signal(sem);
	}
	rt_make_soft_real_time();

	while (rt_sem_wait_if(sem) > 0 && rt_mbx_receive_if(mbx, &value, sizeof(value)) == 0) {
		if (value != received) {
			fprintf(stderr, "mailbox order broken: got %ld, expected %d\n", value, received);
			return 1;
		}
		received++;
	}

	printf("EXMPL: %d periods of %lld ns (%d overruns), %d messages, elapsed %lld ns\n", LOOPS,
	       count2nano(period), overruns, received, count2nano(rt_get_time() - t0));

	rt_mbx_delete(mbx);
	rt_sem_delete(sem);
	stop_rt_timer();
	rt_task_delete(task);
	return received == LOOPS ? 0 : 1;
}
