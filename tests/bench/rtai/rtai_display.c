/* rtai_display — the display of rtai_latency, written the way RTAI's latency display is: task
 * LATCHK reads the samples from LATMBX and prints RTAI's RTH/RTD lines; after `seconds` (default 10)
 * or Ctrl-C it stops the measurement with an rpc to LATCAL.
 *   rtai_display [seconds]
 * Written for reflex (own code, in the style of RTAI's testsuite/user/latency). */
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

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
	const int seconds = argc > 1 ? atoi(argv[1]) : 10;
	signal(SIGINT, endme);
	signal(SIGTERM, endme);
	setlinebuf(stdout);
	RT_TASK *task = rt_task_init(nam2num("LATCHK"), 20, 0, 0);
	if (!task) {
		printf("CANNOT INIT DISPLAY TASK\n");
		return 1;
	}
	MBX *mbx = NULL;
	for (int i = 0; i < 100 && !(mbx = rt_get_adr(nam2num("LATMBX"))); i++) rt_sleep(nano2count(20000000));
	if (!mbx) {
		printf("CANNOT FIND MAILBOX\n");
		return 1;
	}
	printf("reflex RTAI latency (all data in nanoseconds)\n");
	long long min = 1000000000, max = -1000000000;
	const time_t stop = time(NULL) + seconds;
	for (int n = 0; !end && time(NULL) < stop; n++) {
		struct sample s;
		if (n % 21 == 0)
			printf("RTH|%11s|%11s|%11s|%11s|%11s|%11s\n", "lat min", "ovl min", "lat avg", "lat max", "ovl max", "overruns");
		const int rc = rt_mbx_receive_timed(mbx, &s, sizeof s, nano2count(3000000000LL));
		if (rc) {
			printf("no sample (%s)\n", rc == RTE_TIMOUT ? "timeout" : rc == RTE_UNBLKD ? "interrupted" : "mailbox gone");
			if (rc != RTE_TIMOUT) break;
			continue;
		}
		if (s.min < min) min = s.min;
		if (s.max > max) max = s.max;
		printf("RTD|%11lld|%11lld|%11d|%11lld|%11lld|%11d\n", s.min, min, s.avg, s.max, max, s.ovrn);
	}
	RT_TASK *cal = rt_get_adr(nam2num("LATCAL"));
	unsigned long msg = 0;
	if (cal) rt_rpc_timed(cal, msg, &msg, nano2count(5000000000LL));
	rt_task_delete(task);
	return 0;
}
