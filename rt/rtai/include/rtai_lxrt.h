/* rtai_lxrt.h — RTAI LXRT (user-space hard real time) API over reflex: a Linux thread becomes an
 * RTAI task with rt_task_init*(); hard mode is SCHED_FIFO + mlockall + affinity + pre-faulted stack.
 * Named objects (tasks, SEM, MBX, shm) live in one shared-memory registry, visible to every process. */
#ifndef REFLEX_RTAI_LXRT_H
#define REFLEX_RTAI_LXRT_H

#include <rtai_sched.h>

#ifdef __cplusplus
extern "C" {
#endif

#define MAX_NAM2NUM 4096000003UL /* nam2num("$$$$$$") + 2 */

/* RTAI's 6-character names: letters (case-insensitive), digits, '_', '@', '.', anything else is '$';
 * base 40, plus 2. num2nam needs a 7-byte buffer. [rt-safe] */
unsigned long nam2num(const char *name);
void num2nam(unsigned long num, char *name);

/* [init-only] The calling thread becomes task `name` (0: a unique name is made up) with RTAI
 * priority `priority` (0 highest; Linux SCHED_FIFO/RR priority = 99 - priority, clamped to 1..99),
 * Linux policy `policy` (SCHED_FIFO, SCHED_RR or SCHED_OTHER), CPUs `cpus_allowed` (bit mask; bits of
 * absent CPUs are ignored) and memory locked. Without privileges it continues best-effort with a
 * message naming the fix, or returns NULL when REFLEX_RT_STRICT=1. NULL also if the name is taken. */
RT_TASK *rt_task_init_schmod(unsigned long name, int priority, int stack_size, int max_msg_size, int policy,
                             int cpus_allowed);
/* rt_task_init_schmod(name, priority, stack_size, max_msg_size, SCHED_FIFO, 0xFF) */
RT_TASK *rt_task_init(unsigned long name, int priority, int stack_size, int max_msg_size);

/* [init-only] Caller to hard real time: SCHED_FIFO at its priority, affinity, mlockall, stack
 * pre-faulted. Best-effort without privileges; exits the process when REFLEX_RT_STRICT=1. */
void rt_make_hard_real_time(void);
/* [init-only] Back to the policy given at rt_task_init_schmod. */
void rt_make_soft_real_time(void);
int rt_is_hard_real_time(RT_TASK *task);
/* Kept for source compatibility: privileges come from root / CAP_SYS_NICE / RLIMIT_RTPRIO here. */
void rt_allow_nonroot_hrt(void);

/* [non-rt] Named-object registry: address of the object (task, SEM, MBX or shm) called `name` in
 * this process, or NULL; and the name of an object (rt_get_name(NULL) makes up a unique name). */
void *rt_get_adr(unsigned long name);
unsigned long rt_get_name(void *adr);

/* reflex extensions. The registry lives in the shm region /<namespace> (env REFLEX_RTAI_NAMESPACE,
 * default "reflex-rtai"); reflex_rtai_unlink() removes it and the namespace's shm objects
 * (for tests and clean-up tools; mappings already made stay valid). */
const char *reflex_rtai_namespace(void);
int reflex_rtai_unlink(void);

#ifdef __cplusplus
}
#endif

#endif /* REFLEX_RTAI_LXRT_H */
