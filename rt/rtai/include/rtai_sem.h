/* rtai_sem.h — RTAI semaphores (counting, binary, resource), barriers, condition variables and
 * rt_poll over reflex: objects in shared memory, waiters queued by RTAI priority (or FIFO), so
 * tasks of different processes share them by name. Return codes are RTAI's (base/ipc/sem). */
#ifndef _RTAI_SEM_H
#define _RTAI_SEM_H

#include <rtai_types.h>
#include <rtai_nam2num.h>
#include <rtai_sched.h>
#include <rtai_lxrt.h>

#define RT_SEM_MAGIC 0x3f83ebb  /* nam2num("rtsem") */

#define SEM_ERR     (RTE_OBJINV)
#define SEM_TIMOUT  (RTE_TIMOUT)

struct rt_poll_s { void *what; unsigned long forwhat; };

/* what rt_poll waits for ("forwhat"; 0 is not used) */
#define RT_POLL_NOT_TO_USE    0
#define RT_POLL_MBX_RECV      1
#define RT_POLL_MBX_SEND      2
#define RT_POLL_SEM_WAIT_ALL  3
#define RT_POLL_SEM_WAIT_ONE  4

typedef struct rt_semaphore {
	int opaque;
} SEM;

typedef SEM CND;

#ifdef __cplusplus
extern "C" {
#endif

/* [non-rt] A semaphore named `name` (0: a unique name is made up) of `type` (CNT_SEM, BIN_SEM or
 * RES_SEM, optionally | FIFO_Q) and initial `value` (for RES_SEM its RESEM_* kind). NULL if the name
 * is taken. rt_sem_init is rt_typed_sem_init(name, value, CNT_SEM). */
SEM *rt_typed_sem_init(unsigned long name, int value, int type);
SEM *rt_sem_init(unsigned long name, int value);
/* [non-rt] 0; waiters return RTE_OBJREM; -EFAULT for no semaphore (RTAI LXRT). */
int rt_sem_delete(SEM *sem);
/* [non-rt] Named semaphores are shared: the first call creates, later calls (any process) get the
 * same one and count a use; rt_named_sem_delete frees it with the last use (returns the uses left). */
SEM *rt_typed_named_sem_init(const char *name, int value, int type);
SEM *rt_named_sem_init(const char *name, int value);
int rt_named_sem_delete(SEM *sem);

/* [rt-safe] 0, RTE_OBJINV, or RTE_PERM (a resource semaphore signalled by a task that does not own it) */
int rt_sem_signal(SEM *sem);
int rt_sem_broadcast(SEM *sem);  /* wakes every waiter, count set to 0 */
int rt_sem_count(SEM *sem);
/* [rt-safe] On success the count (taken at once: the count before; after blocking: the count when
 * released, possibly <= 0); errors >= RTE_LOWERR: RTE_OBJREM (deleted while waiting), RTE_UNBLKD (a
 * signal or rt_task_masked_unblock), RTE_TIMOUT, RTE_OBJINV, RTE_DEADLOK. wait_if never blocks: it
 * returns the count, which is <= 0 when the semaphore was not taken. until: absolute counts;
 * timed: relative counts. */
int rt_sem_wait(SEM *sem);
int rt_sem_wait_if(SEM *sem);
int rt_sem_wait_until(SEM *sem, RTIME time);
int rt_sem_wait_timed(SEM *sem, RTIME delay);
/* [rt-safe] A barrier for the count given at init: -1 for the tasks that waited, 0 for the one
 * that completed it (and released them). */
int rt_sem_wait_barrier(SEM *sem);

/* Condition variables: `mutex` must be a resource semaphore the caller owns (else RTE_PERM); it is
 * released while waiting and taken back before returning. 0, RTE_TIMOUT, RTE_UNBLKD, RTE_OBJREM. */
#define rt_cond_init(name)                 rt_typed_sem_init(name, 0, BIN_SEM)
#define rt_cond_delete(cnd)                rt_sem_delete(cnd)
#define rt_cond_destroy(cnd)               rt_sem_delete(cnd)
#define rt_cond_broadcast(cnd)             rt_sem_broadcast(cnd)
#define rt_cond_timedwait(cnd, mtx, time)  rt_cond_wait_until(cnd, mtx, time)
int rt_cond_signal(CND *cnd);
int rt_cond_wait(CND *cnd, SEM *mutex);
int rt_cond_wait_until(CND *cnd, SEM *mutex, RTIME time);
int rt_cond_wait_timed(CND *cnd, SEM *mutex, RTIME delay);

/* [rt-safe] Wait until one of `nr` mailboxes can be received from / sent to (RT_POLL_MBX_*) or
 * semaphores waited on (RT_POLL_SEM_*). timeout: 0 for ever, 1 only poll, < 0 relative, > 1
 * absolute (counts). Returns how many are ready; their `what` is set to NULL ((void *)RTE_OBJREM
 * for a deleted object); else RTE_TIMOUT, RTE_UNBLKD, 0 (timeout 1, nothing ready). */
int rt_poll(struct rt_poll_s *pdsa, unsigned long nr, RTIME timeout);

#ifdef __cplusplus
}
#endif

#endif /* !_RTAI_SEM_H */
