/* threads — LXRT threads the way RTAI's preempt and switches tests make them: rt_thread_create
 * (RTAI's 16 KiB stack), rt_thread_init, hard real time, a barrier, suspend/resume, join.
 * pthread_t, printf and exit come from RTAI's headers. Exit 0 and "threads ok" on success. */
#include <rtai_sem.h>

#define NTHREADS 3
#define ROUNDS 100

static SEM *barrier;
static RT_TASK *tasks[NTHREADS];
static volatile int ready[NTHREADS], runs[NTHREADS], end;

static void *worker(void *arg)
{
	int me = *(int *)arg;
	if (!(tasks[me] = rt_thread_init(nam2num("WORK0") + me, 1 + me, 0, SCHED_FIFO, 0x1))) {
		printf("CANNOT INIT WORKER %d\n", me);
		exit(1);
	}
	mlockall(MCL_CURRENT | MCL_FUTURE);
	rt_make_hard_real_time();
	rt_sem_wait_barrier(barrier);
	ready[me] = 1;
	while (!end) {
		rt_task_suspend(tasks[me]);
		runs[me]++;
	}
	rt_sem_wait_barrier(barrier);
	rt_make_soft_real_time();
	rt_thread_delete(tasks[me]);
	return NULL;
}

int main(void)
{
	static int indx[NTHREADS];
	pthread_t threads[NTHREADS];
	RT_TASK *main_task;
	int i, k, ok = 1;

	if (!(main_task = rt_thread_init(nam2num("TMAIN"), 10, 0, SCHED_FIFO, 0x1))) {
		printf("CANNOT INIT MAIN TASK\n");
		exit(1);
	}
	barrier = rt_sem_init(nam2num("TBARR"), NTHREADS + 1);
	for (i = 0; i < NTHREADS; i++) {
		indx[i] = i;
		if (!(threads[i] = rt_thread_create(worker, &indx[i], 0))) {
			printf("CANNOT CREATE THREAD %d\n", i);
			exit(1);
		}
	}
	rt_sem_wait_barrier(barrier);
	for (i = 0; i < NTHREADS; i++) {
		while (!ready[i]) {
			rt_sleep(nano2count(1000000));
		}
	}
	for (k = 0; k < ROUNDS; k++) {
		for (i = 0; i < NTHREADS; i++) {
			rt_task_resume(tasks[i]);
		}
		rt_sleep(nano2count(100000));
	}
	end = 1;
	for (i = 0; i < NTHREADS; i++) {
		rt_task_resume(tasks[i]);
	}
	rt_sem_wait_barrier(barrier);
	for (i = 0; i < NTHREADS; i++) {
		rt_thread_join(threads[i]);
		ok &= runs[i] >= ROUNDS / 2;
		printf("worker %d ran %d times\n", i, runs[i]);
	}
	rt_sem_delete(barrier);
	rt_thread_delete(main_task);
	if (!ok) {
		return 1;
	}
	printf("threads ok\n");
	return 0;
}
