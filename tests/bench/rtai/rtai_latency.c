/* rtai_latency — a latency measurement written the way RTAI's own latency test is (an LXRT
 * program: a periodic hard task that compares each release with the time it expected and sends
 * min/avg/max per second to a display through the mailbox LATMBX; the display, task LATCHK, stops it
 * with an rpc). It also keeps a 1-us histogram of the samples (a release that had already passed,
 * RTE_TMROVRN, is an overrun and no sample, as in RTAI's test) and prints it at the end in
 * cyclictest's -h format, so that run.sh compares its median with reflex-latency and cyclictest.
 *   rtai_latency [-p period_us] [-c cpu] [-P linux_fifo_prio] [-h buckets]
 * Written for reflex (own code, in the style of RTAI's testsuite/user/latency). */
#include <getopt.h>
#include <stdio.h>
#include <stdlib.h>

#include <rtai_mbx.h>
#include <rtai_msg.h>

struct sample {
	long long min, max;
	int avg, ovrn;
};

static volatile int end;
static void endme(int sig) { (void)sig; end = 1; }

int main(int argc, char *argv[])
{
	int period_us = 1000, cpu = 0, prio = 80, buckets = 5000, opt;
	while ((opt = getopt(argc, argv, "p:c:P:h:")) != -1) {
		switch (opt) {
		case 'p': period_us = atoi(optarg); break;
		case 'c': cpu = atoi(optarg); break;
		case 'P': prio = atoi(optarg); break;
		case 'h': buckets = atoi(optarg); break;
		default:
			fprintf(stderr, "usage: %s [-p period_us] [-c cpu] [-P prio] [-h buckets]\n", argv[0]);
			return 2;
		}
	}
	unsigned long *hist = calloc((size_t)buckets, sizeof *hist);
	unsigned long overflows = 0, total = 0, overruns = 0;
	long long worst = 0;
	signal(SIGINT, endme);
	signal(SIGTERM, endme);

	MBX *mbx = rt_mbx_init(nam2num("LATMBX"), 20 * sizeof(struct sample));
	if (!mbx) {
		printf("CANNOT CREATE MAILBOX\n");
		return 1;
	}
	/* RTAI priority 99 - p is Linux SCHED_FIFO priority p */
	RT_TASK *task = rt_task_init_schmod(nam2num("LATCAL"), 99 - prio, 0, 0, SCHED_FIFO, 1 << cpu);
	if (!task || !hist) {
		printf("CANNOT INIT MASTER TASK\n");
		return 1;
	}
	rt_set_oneshot_mode();
	const RTIME period = start_rt_timer((int)nano2count(period_us * 1000LL));
	mlockall(MCL_CURRENT | MCL_FUTURE);
	rt_make_hard_real_time();
	RTIME expected = rt_get_time() + 10 * period;
	rt_task_make_periodic(task, expected, period);
	const int per_report = 1000000 / period_us;
	while (!end) {
		struct sample s = { 1000000000, -1000000000, 0, 0 };
		long long sum = 0;
		for (int i = 0; i < per_report && !end; i++) {
			expected += period;
			if (rt_task_wait_period() == RTE_TMROVRN) {
				/* As RTAI's test: a release that had already passed (catching up after a
				 * stall) is an overrun, counted apart, not a latency sample. */
				s.ovrn++;
				overruns++;
				continue;
			}
			const long long lat = count2nano(rt_get_time() - expected);
			if (lat < s.min) s.min = lat;
			if (lat > s.max) s.max = lat;
			if (lat > worst) worst = lat;
			sum += lat;
			const long long us = lat / 1000;
			if (us >= 0 && us < buckets) hist[us]++;
			else overflows++;
			total++;
		}
		s.avg = (int)(sum / (per_report - s.ovrn > 0 ? per_report - s.ovrn : 1));
		rt_mbx_send_if(mbx, &s, sizeof s);
		RT_TASK *chk = rt_get_adr(nam2num("LATCHK"));
		unsigned long msg;
		if (chk && rt_receive_if(chk, &msg)) {
			rt_return(chk, msg);
			break;
		}
	}
	rt_make_soft_real_time();
	stop_rt_timer();
	rt_mbx_delete(mbx);
	rt_task_delete(task);
	printf("# rtai_latency: %lu samples, %lu overruns, period %d us\n", total, overruns, period_us);
	for (int i = 0; i < buckets; i++) printf("%06d %06lu\n", i, hist[i]);
	printf("# Total: %09lu\n# Histogram Overflows: %05lu\n# Max Latencies: %05lld\n", total, overflows, worst / 1000);
	free(hist);
	return 0;
}
