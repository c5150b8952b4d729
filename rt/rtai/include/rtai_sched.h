/* rtai_sched.h — RTAI's scheduler types and constants, emulated in user space by reflex
 * (libreflex_rtai): task states, RTAI's return codes (new error scheme, RTE_BASE 0x3FFFFF00), the
 * opaque RT_TASK. Like RTAI's header it brings in <sys/time.h>, <time.h> and <errno.h>; the calls
 * themselves are declared by rtai_lxrt.h. See rt/rtai/README.md for what differs from kernel RTAI. */
#ifndef _RTAI_SCHED_H
#define _RTAI_SCHED_H

#include <rtai.h>
#include <sys/time.h>
#include <time.h>
#include <errno.h>
#include <rtai_types.h>

#define RT_SCHED_UP   1
#define RT_SCHED_SMP  2
#define RT_SCHED_MUP  3

#define RT_SCHED_HIGHEST_PRIORITY  0
#define RT_SCHED_LOWEST_PRIORITY   0x3fffFfff
#define RT_SCHED_LINUX_PRIORITY    0x7fffFfff

#define RT_RESEM_SUSPDEL  (-0x7fffFfff)

#define RT_SCHED_READY        1
#define RT_SCHED_SUSPENDED    2
#define RT_SCHED_DELAYED      4
#define RT_SCHED_SEMAPHORE    8
#define RT_SCHED_SEND        16
#define RT_SCHED_RECEIVE     32
#define RT_SCHED_RPC         64
#define RT_SCHED_RETURN     128
#define RT_SCHED_MBXSUSP    256
#define RT_SCHED_SFTRDY     512
#define RT_SCHED_POLL      1024
#define RT_SCHED_SIGSUSP    (1 << 15)

/* RTAI's errors. A call returning an int count reports an error as a value v >= RTE_LOWERR
 * (rt_is_reterr); calls returning RT_TASK * report it as (RT_TASK *)RTE_xxx. */
#define RT_RWLINV     (11)
#define RT_CHGPORTERR (10)
#define RT_CHGPORTOK  (9)
#define RT_NETIMOUT   (8)
#define RT_DEADLOK    (7)
#define RT_PERM       (6)
#define RT_OBJINV     (5)
#define RT_OBJREM     (4)
#define RT_TIMOUT     (3)
#define RT_UNBLKD     (2)
#define RT_TMROVRN    (1)
#define RTP_RWLINV     ((void *)RT_RWLINV)
#define RTP_CHGPORTERR ((void *)RT_CHGPORTERR)
#define RTP_CHGPORTOK  ((void *)RT_CHGPORTOK)
#define RTP_NETIMOUT   ((void *)RT_NETIMOUT)
#define RTP_DEADLOK    ((void *)RT_DEADLOK)
#define RTP_PERM       ((void *)RT_PERM)
#define RTP_OBJINV     ((void *)RT_OBJINV)
#define RTP_OBJREM     ((void *)RT_OBJREM)
#define RTP_TIMOUT     ((void *)RT_TIMOUT)
#define RTP_UNBLKD     ((void *)RT_UNBLKD)
#define RTP_TMROVRN    ((void *)RT_TMROVRN)
#define RTP_HIGERR     (RTP_RWLINV)
#define RTP_LOWERR     (RTP_TMROVRN)
#define RTE_BASE       (0x3FFFFF00)
#define RTE_RWLINV     (RTE_BASE + RT_RWLINV)
#define RTE_CHGPORTERR (RTE_BASE + RT_CHGPORTERR)
#define RTE_CHGPORTOK  (RTE_BASE + RT_CHGPORTOK)
#define RTE_NETIMOUT   (RTE_BASE + RT_NETIMOUT)
#define RTE_DEADLOK    (RTE_BASE + RT_DEADLOK)
#define RTE_PERM       (RTE_BASE + RT_PERM)
#define RTE_OBJINV     (RTE_BASE + RT_OBJINV)
#define RTE_OBJREM     (RTE_BASE + RT_OBJREM)
#define RTE_TIMOUT     (RTE_BASE + RT_TIMOUT)
#define RTE_UNBLKD     (RTE_BASE + RT_UNBLKD)
#define RTE_TMROVRN    (RTE_BASE + RT_TMROVRN)
#define RTE_HIGERR     (RTE_RWLINV)
#define RTE_LOWERR     (RTE_TMROVRN)

#define RT_EINTR      (RTE_UNBLKD)

#define rt_is_reterr(i)  ((i) >= RTE_LOWERR)

#define RT_IRQ_TASK         0
#define RT_IRQ_TASKLET      1
#define RT_IRQ_TASK_ERR     0x7FFFFFFF

/* reflex: what calls that need a kernel RTAI return (and say once on stderr): -ENOSYS. */
#define REFLEX_RTAI_ENOSYS (-ENOSYS)

/* reflex extension: what rt_task_wait_period() does after missed releases. */
#define RT_OVERRUN_CATCH_UP 0 /* RTAI: every missed release is returned, one call each (default) */
#define RT_OVERRUN_SKIP     1 /* Xenomai-like: jump to the newest passed release, drop the others */

struct rt_task_struct;

typedef struct rt_task_info {
	RTIME period; long base_priority, priority;
} RT_TASK_INFO;

/* Opaque handles: addresses in the caller's mapping of the shared registry (never dereference). */
typedef struct rt_task_struct {
	int opaque;
} RT_TASK;

typedef struct QueueBlock {
	int opaque;
} QBLK;

typedef struct QueueHook {
	int opaque;
} QHOOK;

#endif /* !_RTAI_SCHED_H */
