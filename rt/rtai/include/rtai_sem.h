/* rtai_sem.h — RTAI semaphores (counting, binary, resource) over reflex: objects in shared memory,
 * waiters queued by RTAI priority (or FIFO), so tasks of different processes can share them by name. */
#ifndef REFLEX_RTAI_SEM_H
#define REFLEX_RTAI_SEM_H

#include <rtai_lxrt.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef struct rt_semaphore SEM;

#define CNT_SEM 2  /* counting */
#define BIN_SEM 1  /* binary: count never exceeds 1 */
#define RES_SEM 3  /* resource: owned, recursive, priority inheritance (see README) */
#define PRIO_Q  0  /* OR-ed into the type: wake in priority order (default) */
#define FIFO_Q  4  /* OR-ed into the type: wake in arrival order */
#define SEM_TIMOUT RTE_TIMOUT
#define SEM_ERR    RTE_OBJINV

/* [non-rt] A semaphore named `name` (0: unnamed) with initial `value`; NULL if the name is taken
 * or the registry is full. rt_sem_init is rt_typed_sem_init(name, value, CNT_SEM). */
SEM *rt_typed_sem_init(unsigned long name, int value, int type);
SEM *rt_sem_init(unsigned long name, int value);
/* [non-rt] 0; waiters return RTE_OBJREM. */
int rt_sem_delete(SEM *sem);
/* [rt-safe] 0, RTE_OBJINV, or RTE_PERM (resource semaphore signalled by a task that does not own it) */
int rt_sem_signal(SEM *sem);
int rt_sem_broadcast(SEM *sem);
int rt_sem_count(SEM *sem);
/* [rt-safe] On success the count of events already signalled (>= 0, < RTE_LOWERR); RTE_OBJREM if
 * deleted while waiting, RTE_OBJINV, RTE_DEADLOK. wait_if never blocks: it returns the count,
 * which is <= 0 when the semaphore was not taken. until: absolute counts; timed: relative counts;
 * both return RTE_TIMOUT on timeout (the count is restored). */
int rt_sem_wait(SEM *sem);
int rt_sem_wait_if(SEM *sem);
int rt_sem_wait_until(SEM *sem, RTIME time);
int rt_sem_wait_timed(SEM *sem, RTIME delay);

#ifdef __cplusplus
}
#endif

#endif /* REFLEX_RTAI_SEM_H */
