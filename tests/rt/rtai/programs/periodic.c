/* periodic — an LXRT program in the style of RTAI's testsuite latency: a hard periodic task that
 * expects each release one period after the previous one, starting one period after `start`.
 * Relies, as RTAI programs do, on rtai_lxrt.h for <stdio.h>, <stdlib.h> and <time.h>.
 * Exit 0 and "periodic ok" when no release came early and every period ran. */
#include <rtai_lxrt.h>

#define PERIOD_NS 1000000
#define LOOPS 50

int main(void)
{
	RT_TASK *task;
	RTIME period, expected, start;
	int i, early = 0, overruns = 0;
	long long worst = 0;
	time_t began = time(NULL);

	if (!(task = rt_task_init_schmod(nam2num("PERIOD"), 0, 0, 0, SCHED_FIFO, 0x1))) {
		printf("CANNOT INIT TASK\n");
		exit(1);
	}
	rt_set_oneshot_mode();
	period = start_rt_timer(nano2count(PERIOD_NS));
	mlockall(MCL_CURRENT | MCL_FUTURE);
	rt_make_hard_real_time();
	start = expected = rt_get_tscnt() + 5 * period;
	rt_task_make_periodic(task, start, period);
	if (rt_get_tscnt() < start) {
		early++;  /* RTAI: the caller making itself periodic waits until start */
	}
	for (i = 0; i < LOOPS; i++) {
		expected += period;
		if (rt_task_wait_period() == RTE_TMROVRN) {
			overruns++;
		} else {
			long long lat = count2nano(rt_get_tscnt() - expected);
			if (lat < 0) {
				early++;
			}
			if (lat > worst) {
				worst = lat;
			}
		}
	}
	rt_make_soft_real_time();
	stop_rt_timer();
	rt_task_delete(NULL);
	printf("periodic: %d releases, %d early, %d overruns, worst %lld ns, %ld s\n", LOOPS, early, overruns, worst,
	       (long)(time(NULL) - began));
	if (early) {
		return 1;
	}
	printf("periodic ok\n");
	return 0;
}
