/* rtai_sched.h — RTAI's task, timer and periodic API, emulated in user space by reflex (libreflex_rtai).
 * Guarantees RTAI's names, types and return conventions (RTIME is long long; counts are TSC ticks;
 * RTAI priority 0 is the highest); see rt/rtai/README.md for what differs from a kernel RTAI. */
#ifndef REFLEX_RTAI_SCHED_H
#define REFLEX_RTAI_SCHED_H

#include <sched.h>
#include <sys/mman.h>
#include <unistd.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef long long RTIME;

/* Opaque handle of a task: one per Linux thread that called rt_task_init*(). */
typedef struct rt_task_struct RT_TASK;

#define RT_SCHED_HIGHEST_PRIORITY 0
#define RT_SCHED_LOWEST_PRIORITY  0x3fffFfff
#define RT_SCHED_LINUX_PRIORITY   0x7fffFfff

/* RTAI's positive return codes (the "new error" scheme of RTAI 4/5: RTE_BASE 0x3FFFFF00).
 * A return value v is an error when v >= RTE_LOWERR (rt_is_reterr). */
#define RT_TMROVRN 1
#define RT_UNBLKD  2
#define RT_TIMOUT  3
#define RT_OBJREM  4
#define RT_OBJINV  5
#define RT_PERM    6
#define RT_DEADLOK 7
#define RTE_BASE    (0x3FFFFF00)
#define RTE_TMROVRN (RTE_BASE + RT_TMROVRN)
#define RTE_UNBLKD  (RTE_BASE + RT_UNBLKD)
#define RTE_TIMOUT  (RTE_BASE + RT_TIMOUT)
#define RTE_OBJREM  (RTE_BASE + RT_OBJREM)
#define RTE_OBJINV  (RTE_BASE + RT_OBJINV)
#define RTE_PERM    (RTE_BASE + RT_PERM)
#define RTE_DEADLOK (RTE_BASE + RT_DEADLOK)
#define RTE_LOWERR  (RTE_TMROVRN)
#define RTE_HIGERR  (RTE_BASE + 11)
#define rt_is_reterr(i) ((i) >= RTE_LOWERR)

/* reflex: calls that need a kernel RTAI (interrupt handlers, ...) return this and say so once on
 * stderr. It is -ENOSYS. */
#define REFLEX_RTAI_ENOSYS (-38)

/* reflex extension: what rt_task_wait_period() does after missed releases. */
#define RT_OVERRUN_CATCH_UP 0 /* RTAI: every missed release is returned, one call each (default) */
#define RT_OVERRUN_SKIP     1 /* Xenomai-like: jump to the newest passed release, drop the others */

/* ---- timer and time (all [rt-safe] unless noted) ---- */
void rt_set_oneshot_mode(void);        /* [init-only] counts are TSC ticks (the default) */
void rt_set_periodic_mode(void);       /* [init-only] periods are rounded to the start_rt_timer tick */
RTIME start_rt_timer(int period);      /* [init-only] returns the tick (periodic) or `period` (oneshot) */
void stop_rt_timer(void);              /* [init-only] */
int rt_is_hard_timer_running(void);
RTIME nano2count(RTIME nanosecs);
RTIME count2nano(RTIME counts);
RTIME rt_get_time(void);               /* counts (TSC ticks; CLOCK_MONOTONIC ns without invariant TSC) */
RTIME rt_get_time_ns(void);            /* CLOCK_MONOTONIC epoch, ns */
RTIME rt_get_cpu_time_ns(void);
RTIME rt_get_real_time(void);
RTIME rt_get_real_time_ns(void);
int rt_sleep(RTIME delay);             /* relative, counts; 0 */
int rt_sleep_until(RTIME time);        /* absolute, counts; 0 */
void rt_busy_sleep(int nanosecs);      /* spins, never yields the CPU */

/* ---- tasks ---- */
RT_TASK *rt_whoami(void);              /* the caller's task or NULL */
RT_TASK *rt_buddy(void);
int rt_task_delete(RT_TASK *task);     /* [non-rt] 0, or RTE_OBJINV */
int rt_get_prio(RT_TASK *task);
int rt_change_prio(RT_TASK *task, int priority);
int rt_task_yield_cpu(void);
void rt_task_yield(void);

/* ---- periodic ---- */
int rt_task_make_periodic(RT_TASK *task, RTIME start_time, RTIME period);            /* counts, absolute */
int rt_task_make_periodic_relative_ns(RT_TASK *task, RTIME start_delay, RTIME period); /* ns, relative */
int rt_task_wait_period(void);  /* 0, or RTE_TMROVRN when the release had already passed */
RTIME next_period(void);        /* counts of the caller's next release */
/* reflex extensions: missed releases as a count (Xenomai's overruns_r: releases that had already
 * passed when the call began, 0 when on time) and the overrun policy (RT_OVERRUN_*). */
int rt_task_wait_period_overruns(unsigned long *overruns_r);
int rt_task_set_overrun_policy(RT_TASK *task, int policy);

/* ---- accounting ---- */
/* exectime[0]: CPU time used since the task was made periodic, exectime[1]: when it was made
 * periodic, exectime[2]: now — all in counts (RTAI's layout). [non-rt] for tasks of other processes. */
void rt_get_exectime(RT_TASK *task, RTIME *exectime);

/* ---- needs a kernel: always REFLEX_RTAI_ENOSYS (message on stderr once) ---- */
int rt_request_irq(unsigned irq, int (*handler)(unsigned irq, void *cookie), void *cookie, int retmode);
int rt_release_irq(unsigned irq);
int rt_irq_wait(unsigned irq);
int rt_request_irq_task(unsigned irq, void *handler, int type, int affine2task);

#ifdef __cplusplus
}
#endif

#endif /* REFLEX_RTAI_SCHED_H */
