/* rtai_types.h — RTAI's basic types and queueing/semaphore constants (RTIME is long long, counts). */
#ifndef _RTAI_TYPES_H
#define _RTAI_TYPES_H

#include <rtai_config.h>

#define PRIO_Q    0  /* OR-ed into a semaphore/mailbox type: wake in priority order (default) */
#define FIFO_Q    4  /* wake in arrival order */
#define RES_Q     3  /* mailbox turns are resource semaphores (priority inheritance) */

#define BIN_SEM   1  /* binary: the count never exceeds 1 */
#define CNT_SEM   2  /* counting */
#define RES_SEM   3  /* resource: owned, priority inheritance; the init value is its RESEM_* type */

#define RESEM_RECURS   1  /* the owner may wait again (nested), signalling as often */
#define RESEM_BINSEM   0  /* a nested wait by the owner blocks, anyone may signal (a binary semaphore) */
#define RESEM_CHEKWT  -1  /* a nested wait by the owner returns RTE_DEADLOK */

#define RT_SCHED_FIFO  0
#define RT_SCHED_RR    1

struct pt_regs;
struct rt_task_struct;

typedef long long RTIME;

typedef int (*RT_TRAP_HANDLER)(int, int, struct pt_regs *, void *);

struct rt_times {
	int linux_tick;
	int periodic_tick;
	RTIME tick_time;
	RTIME linux_time;
	RTIME intr_time;
};

#endif /* _RTAI_TYPES_H */
