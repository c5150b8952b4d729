/* rtai_lxrt.h — RTAI LXRT (hard real time in user space) over reflex: a Linux thread becomes an
 * RTAI task with rt_task_init*() or rt_thread_init(); hard mode is SCHED_FIFO + mlockall + affinity +
 * a pre-faulted stack. Named objects (tasks, SEM, MBX, shm) live in one shared-memory registry,
 * visible to every process. Brings in what RTAI's header brings in (<stdio.h>, <stdlib.h>,
 * <string.h>, <signal.h>, <pthread.h>, <sched.h>, <sys/mman.h>, <unistd.h>, ...), so programs that
 * relied on it build unchanged. Return codes are RTAI's; rt/rtai/README.md lists what differs. */
#ifndef _RTAI_LXRT_H
#define _RTAI_LXRT_H

#include <rtai_sched.h>
#include <rtai_nam2num.h>
#include <linux/sched.h>

#include <sys/types.h>
#include <sys/mman.h>
#include <sched.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include <signal.h>
#include <pthread.h>

/* RTAI's LXRT service numbers (what rtai_lxrt() requests carry). */
#define YIELD                    0
#define SUSPEND                  1
#define RESUME                   2
#define MAKE_PERIODIC            3
#define WAIT_PERIOD              4
#define SLEEP                    5
#define SLEEP_UNTIL              6
#define START_TIMER              7
#define STOP_TIMER               8
#define GET_TIME                 9
#define COUNT2NANO              10
#define NANO2COUNT              11
#define BUSY_SLEEP              12
#define SET_PERIODIC_MODE       13
#define SET_ONESHOT_MODE        14
#define SIGNAL_HANDLER          15
#define TASK_USE_FPU            16
#define GET_TASK_INFO           17
#define HARD_TIMER_COUNT        18
#define GET_TIME_NS             19
#define GET_CPU_TIME_NS         20
#define SET_RUNNABLE_ON_CPUS    21
#define SET_RUNNABLE_ON_CPUID   22
#define GET_TIMER_CPU           23
#define START_RT_APIC_TIMERS    24
#define HARD_TIMER_COUNT_CPUID  25
#define COUNT2NANO_CPUID        26
#define NANO2COUNT_CPUID        27
#define GET_TIME_CPUID          28
#define GET_TIME_NS_CPUID       29
#define MAKE_PERIODIC_NS        30
#define SET_SCHED_POLICY        31
#define SET_RESUME_END          32
#define SPV_RMS                 33
#define WAKEUP_SLEEPING         34
#define CHANGE_TASK_PRIO        35
#define SET_RESUME_TIME         36
#define SET_PERIOD              37
#define HARD_TIMER_RUNNING      38
#define TYPED_SEM_INIT          39
#define SEM_DELETE              40
#define NAMED_SEM_INIT          41
#define NAMED_SEM_DELETE        42
#define SEM_SIGNAL              43
#define SEM_WAIT                44
#define SEM_WAIT_IF             45
#define SEM_WAIT_UNTIL          46
#define SEM_WAIT_TIMED          47
#define SEM_BROADCAST           48
#define SEM_WAIT_BARRIER        49
#define SEM_COUNT               50
#define COND_WAIT               51
#define COND_WAIT_UNTIL         52
#define COND_WAIT_TIMED         53
#define TYPED_MBX_INIT          75
#define MBX_DELETE              76
#define NAMED_MBX_INIT          77
#define NAMED_MBX_DELETE        78
#define MBX_SEND                79
#define MBX_SEND_WP             80
#define MBX_SEND_IF             81
#define MBX_SEND_UNTIL          82
#define MBX_SEND_TIMED          83
#define MBX_RECEIVE             84
#define MBX_RECEIVE_WP          85
#define MBX_RECEIVE_IF          86
#define MBX_RECEIVE_UNTIL       87
#define MBX_RECEIVE_TIMED       88
#define MBX_EVDRP               89
#define MBX_OVRWR_SEND          90
#define SENDMSG                 91
#define SEND_IF                 92
#define SEND_UNTIL              93
#define SEND_TIMED              94
#define RECEIVEMSG              95
#define RECEIVE_IF              96
#define RECEIVE_UNTIL           97
#define RECEIVE_TIMED           98
#define RPCMSG                  99
#define RPC_IF                 100
#define RPC_UNTIL              101
#define RPC_TIMED              102
#define EVDRP                  103
#define ISRPC                  104
#define RETURNMSG              105
#define RPCX                   106
#define RPCX_IF                107
#define RPCX_UNTIL             108
#define RPCX_TIMED             109
#define SENDX                  110
#define SENDX_IF               111
#define SENDX_UNTIL            112
#define SENDX_TIMED            113
#define RETURNX                114
#define RECEIVEX               115
#define RECEIVEX_IF            116
#define RECEIVEX_UNTIL         117
#define RECEIVEX_TIMED         118
#define EVDRPX                 119
#define NAMED_TASK_INIT        174
#define NAMED_TASK_INIT_CPUID  175
#define NAMED_TASK_DELETE      176
#define GET_ADR                177
#define GET_NAME               178
#define COND_SIGNAL            186
#define SHM_ALLOC              187
#define SHM_FREE               188
#define SHM_SIZE               189
#define HEAP_SET               190
#define HEAP_ALLOC             191
#define HEAP_FREE              192
#define HEAP_NAMED_ALLOC       193
#define HEAP_NAMED_FREE        194
#define MALLOC                 195
#define FREE                   196
#define NAMED_MALLOC           197
#define NAMED_FREE             198
#define SUSPEND_IF             199
#define SUSPEND_UNTIL          200
#define SUSPEND_TIMED          201
#define IRQ_WAIT               202
#define IRQ_WAIT_IF            203
#define IRQ_WAIT_UNTIL         204
#define IRQ_WAIT_TIMED         205
#define IRQ_SIGNAL             206
#define REQUEST_IRQ_TASK       207
#define RELEASE_IRQ_TASK       208
#define SCHED_LOCK             209
#define SCHED_UNLOCK           210
#define PEND_LINUX_IRQ         211
#define SET_LINUX_SYSCALL_MODE 212
#define REQUEST_RTC            214
#define RELEASE_RTC            215
#define RT_GETTID              216
#define SET_NETRPC_TIMEOUT     217
#define GET_REAL_TIME          218
#define GET_REAL_TIME_NS       219
#define SEM_RT_POLL            228
#define MAX_LXRT_FUN           231
#define LXRT_GET_ADR          1000
#define LXRT_GET_NAME         1001
#define LXRT_TASK_INIT        1002
#define LXRT_TASK_DELETE      1003
#define LXRT_SEM_INIT         1004
#define LXRT_SEM_DELETE       1005
#define LXRT_MBX_INIT         1006
#define LXRT_MBX_DELETE       1007
#define MAKE_SOFT_RT          1008
#define MAKE_HARD_RT          1009
#define PRINT_TO_SCREEN       1010
#define NONROOT_HRT           1011
#define RT_BUDDY              1012
#define HRT_USE_FPU           1013
#define USP_SIGHDL            1014
#define GET_USP_FLAGS         1015
#define SET_USP_FLAGS         1016
#define GET_USP_FLG_MSK       1017
#define SET_USP_FLG_MSK       1018
#define IS_HARD               1019
#define LINUX_SERVER          1020
#define ALLOC_REGISTER        1021
#define DELETE_DEREGISTER     1022
#define HARD_SOFT_TOGGLER     1023
#define PRINTK                1024
#define GET_EXECTIME          1025
#define GET_TIMEORIG          1026
#define LXRT_RWL_INIT         1027
#define LXRT_RWL_DELETE       1028
#define LXRT_SPL_INIT         1029
#define LXRT_SPL_DELETE       1030
#define KERNEL_CALIBRATOR     1031
#define GET_CPU_FREQ          1032
#define NEXT_PERIOD           1033

/* rt_set_usp_flags: the task goes soft at its next wait (see README). */
#define FORCE_SOFT 0x80000000

#define GT_NR_SYSCALLS  (1 << 11)
#define ENCODE_LXRT_REQ(dynx, srq, lsize)  (((dynx) << 24) | ((srq) << 12) | GT_NR_SYSCALLS | (lsize))
#define SRQ(x)        (((x) >> 12) & 0xFFF)
#define LXRT_NARG(x)  ((x) & (GT_NR_SYSCALLS - 1))
#define INDX(x)       (((x) >> 24) & 0xF)

#define LINUX_SYSCALL_GET_MODE       0
#define SYNC_LINUX_SYSCALL           1
#define ASYNC_LINUX_SYSCALL          2
#define LINUX_SYSCALL_CANCELED       3
#define LINUX_SYSCALL_GET_CALLBACK   ((void *)4)

#define NSYSCALL_ARGS     7
#define NSYSCALL_PACARGS  6

struct linux_syscall { long args[NSYSCALL_ARGS], mode; void (*cbfun)(long, long); int id; long pacargs[NSYSCALL_PACARGS]; long retval; };
struct linux_syscalls_list { int in, out, nr, id, mode; void (*cbfun)(long, long); void *serv; struct linux_syscall *syscall; RT_TASK *task; };

/* The raw LXRT entry and what RTAI's inline wrappers are written with; here rtai_lxrt() only
 * answers -ENOSYS in .i[LOW] (the services are library calls), kept so such wrappers compile. */
#define RTAI_PROTO(type, name, arglist)  static inline type name arglist
#define RTAI_PROTO_ALWAYS_INLINE(type, name, arglist)  static inline type name arglist
#define LOW  0
union rtai_lxrt_t { RTIME rt; long i[2]; void *v[2]; };
#define BIDX   0
#define SIZARG sizeof(arg)
#define RTAI_SYSCALL_NR  0x70000000

#define RT_THREAD_STACK_MIN  (16 * 1024)
#define VSNPRINTF_BUF_SIZE 256

#ifdef __cplusplus
extern "C" {
#endif

union rtai_lxrt_t rtai_lxrt(short int dynx, short int lsize, int srq, void *arg);

/* RTAI gives tasks port I/O: rtai_iopl() is iopl(3) (needs root or CAP_SYS_RAWIO). */
int reflex_rtai_iopl(void);
#define rtai_iopl()  ((void)reflex_rtai_iopl())

/* [non-rt] Named-object registry: address of the object (task, SEM, MBX or shm) called `name`
 * in this process, or NULL; and the name of an object (rt_get_name(NULL) makes up a unique name). */
void *rt_get_adr(unsigned long name);
unsigned long rt_get_name(void *adr);

/* ---- tasks ---- */

/* [init-only] The calling thread becomes task `name` (0: a unique name is made up) with RTAI
 * priority `priority` (0 highest; Linux SCHED_FIFO/RR priority = 99 - priority, clamped to 1..99),
 * Linux policy `policy` (SCHED_FIFO, SCHED_RR or SCHED_OTHER), CPUs `cpus_allowed` (bit mask; bits
 * of absent CPUs are ignored), memory locked and port I/O allowed (iopl). Without privileges it
 * continues best-effort with a message naming the fix, or returns NULL when REFLEX_RT_STRICT=1.
 * NULL if the name is taken; a thread that already is a task gets its task back. */
RT_TASK *rt_task_init_schmod(unsigned long name, int priority, int stack_size, int max_msg_size, int policy,
                             int cpus_allowed);
RT_TASK *rt_task_init(unsigned long name, int priority, int stack_size, int max_msg_size);
RT_TASK *rt_thread_init(unsigned long name, int priority, int max_msg_size, int policy, int cpus_allowed);
/* [non-rt] A pthread running fun(args) on a stack of max(stack_size, 16 KiB); 0 on failure. */
long rt_thread_create(void *fun, void *args, int stack_size);
int rt_thread_join(long thread);
/* [non-rt] Delete the caller's task (task NULL or the caller's): 0; -EPERM for another thread's
 * task (RTAI LXRT); -EINVAL for no task. A task also ends with its thread (or process). */
int rt_task_delete(RT_TASK *task);
int rt_thread_delete(RT_TASK *task);  /* back to soft, then rt_task_delete */

RT_TASK *rt_whoami(void);              /* the caller's task or NULL */
RT_TASK *rt_agent(void);
RT_TASK *rt_buddy(void);
RT_TASK *rt_lxrt_whoami(void);
int rt_gettid(void);
pid_t rt_get_linux_tid(RT_TASK *task);
int rt_get_prio(RT_TASK *task);
int rt_get_inher_prio(RT_TASK *task);
int rt_get_priorities(RT_TASK *task, int *priority, int *base_priority);
int rt_task_get_info(RT_TASK *task, RT_TASK_INFO *task_info);
int rt_change_prio(RT_TASK *task, int priority);
void rt_set_sched_policy(RT_TASK *task, int policy, int rr_quantum_ns);
void rt_set_runnable_on_cpus(RT_TASK *task, unsigned long cpu_mask);
void rt_set_runnable_on_cpuid(RT_TASK *task, unsigned int cpuid);
int rt_task_yield(void);
int rt_task_yield_cpu(void);
int rt_task_use_fpu(RT_TASK *task, int use_fpu_flag);
int rt_buddy_task_use_fpu(RT_TASK *task, int use_fpu_flag);
void rt_linux_use_fpu(int use_fpu_flag);

/* [init-only] Caller to hard real time: SCHED_FIFO at its priority, affinity, mlockall, and as much
 * of its stack pre-faulted as it has (at most 64 KiB). Best-effort without privileges; exits the
 * process when REFLEX_RT_STRICT=1. */
void rt_make_hard_real_time(void);
void rt_make_soft_real_time(void);  /* back to the policy given at init */
int rt_is_hard_real_time(RT_TASK *task);
RT_TASK *rt_force_task_soft(int pid); /* the task of Linux pid/tid `pid` made soft at once; NULL: no task */
#define rt_is_soft_real_time(rt_task) (!rt_is_hard_real_time((rt_task)))
void rt_allow_nonroot_hrt(void);    /* kept for source compatibility: privileges come from root / CAP_SYS_NICE */
/* [init-only] Touch `incr` bytes of stack and lock memory (RTAI has it as a macro). */
void rt_grow_and_lock_stack(int incr);

/* Suspension (RTAI: a depth count; a resume before the suspend cancels it). Suspending another task
 * takes effect at its next rt_task_wait_period / rt_sleep. suspend returns the depth (RTE_UNBLKD if
 * a signal ended it), _until/_timed RTE_TIMOUT on timeout and RTE_TMROVRN for a passed time. */
int rt_task_suspend(RT_TASK *task);
int rt_task_suspend_if(RT_TASK *task);
int rt_task_suspend_until(RT_TASK *task, RTIME time);
int rt_task_suspend_timed(RT_TASK *task, RTIME delay);
int rt_task_resume(RT_TASK *task);
/* Make a blocked task return RTE_UNBLKD from its wait (any wait, whatever the mask). */
int rt_task_masked_unblock(RT_TASK *task, unsigned long mask);
#define rt_task_wakeup_sleeping(task)  rt_task_masked_unblock(task, RT_SCHED_DELAYED)

unsigned long rt_get_usp_flags(RT_TASK *rt_task);
unsigned long rt_get_usp_flags_mask(RT_TASK *rt_task);
void rt_set_usp_flags(RT_TASK *rt_task, unsigned long flags);
void rt_set_usp_flags_mask(unsigned long flags_mask);

/* ---- timer and time (all [rt-safe] unless noted) ---- */
void rt_set_oneshot_mode(void);        /* [init-only] counts are TSC ticks (the default) */
void rt_set_periodic_mode(void);       /* [init-only] periods are rounded to the start_rt_timer tick */
RTIME start_rt_timer(int period);      /* [init-only] returns the tick (periodic) or `period` (oneshot) */
void stop_rt_timer(void);              /* [init-only] */
int rt_is_hard_timer_running(void);
int rt_hard_timer_tick(void);
int rt_hard_timer_tick_cpuid(int cpuid);
int rt_get_timer_cpu(void);
RTIME nano2count(RTIME nanos);
RTIME count2nano(RTIME count);
RTIME nano2count_cpuid(RTIME nanos, unsigned int cpuid);
RTIME count2nano_cpuid(RTIME count, unsigned int cpuid);
/* One time base: counts are TSC ticks (CLOCK_MONOTONIC ns without invariant TSC); the _ns calls
 * are count2nano of the counts, so nano2count(rt_get_time_ns() + x) is x from now. */
RTIME rt_get_time(void);
RTIME rt_get_tscnt(void);
RTIME rt_get_time_cpuid(unsigned int cpuid);
RTIME rt_get_time_ns(void);
RTIME rt_get_time_ns_cpuid(unsigned int cpuid);
RTIME rt_get_cpu_time_ns(void);
RTIME rt_get_real_time(void);          /* CLOCK_REALTIME, counts */
RTIME rt_get_real_time_ns(void);
unsigned int rt_get_cpu_freq(void);    /* counts per second */
void rt_gettimeorig(RTIME time_orig[]);
/* 0; RTE_TMROVRN at once if the time has passed; RTE_UNBLKD if a signal or
 * rt_task_masked_unblock ended the sleep early. */
int rt_sleep(RTIME delay);
int rt_sleep_until(RTIME time);
void rt_busy_sleep(int ns);            /* spins, never yields the CPU */

/* ---- periodic (RTAI semantics) ----
 * rt_task_make_periodic(task, start, period): NULL is the caller; the caller making itself
 * periodic waits until `start`. Each rt_task_wait_period() then adds one period to the release and
 * waits for it (the first returns at start + period): 0, RTE_UNBLKD (a signal), or RTE_TMROVRN at
 * once when the release had already passed (one call per missed release). next_period() is the
 * release the next wait will wait for. Counts; _relative_ns takes a delay and period in ns. */
int rt_task_make_periodic(RT_TASK *task, RTIME start_time, RTIME period);
int rt_task_make_periodic_relative_ns(RT_TASK *task, RTIME start_delay, RTIME period);
int rt_task_wait_period(void);
RTIME next_period(void);
RTIME rt_task_next_period(void);
int rt_set_period(RT_TASK *rt_task, RTIME new_period);
int rt_set_resume_time(RT_TASK *rt_task, RTIME new_resume_time);
/* reflex extensions: missed releases as a count (Xenomai's overruns_r: releases already passed
 * when the call began, 0 when on time) and the overrun policy (RT_OVERRUN_*). */
int rt_task_wait_period_overruns(unsigned long *overruns_r);
int rt_task_set_overrun_policy(RT_TASK *task, int policy);

/* exectime[0]: CPU time the task used since it started, exectime[1]: when it started,
 * exectime[2]: now — all in counts (RTAI's layout). [non-rt] for tasks of other processes. */
void rt_get_exectime(RT_TASK *task, RTIME *exectime);

/* rt_printk / rtai_print_to_screen: formatted into 256 bytes as in RTAI, written to stderr in one
 * write (RTAI: the kernel log). [rt-safe] */
int rt_printk(const char *format, ...) __attribute__((format(printf, 1, 2)));
int rtai_print_to_screen(const char *format, ...) __attribute__((format(printf, 1, 2)));

/* The scheduler lock: the caller runs at the highest RTAI priority until unlocked (RTAI also keeps
 * other RTAI tasks of its CPU off; Linux tasks of other policies may still run). */
void rt_sched_lock(void);
void rt_sched_unlock(void);

/* The Linux syscall server: not needed (a reflex hard task makes Linux calls itself); creating one
 * returns a non-NULL handle, syscalls always run synchronously. */
int rt_set_linux_syscall_mode(int mode, void (*cbfun)(long, long));
void *rt_create_linux_syscall_server(RT_TASK *task, int mode, void (*cbfun)(long, long), int nr_bufd_async_calls);
void rt_destroy_linux_syscall_server(RT_TASK *task);
#define rt_sync_async_linux_syscall_server_create(task, mode, cbfun, nr_calls) \
	rt_create_linux_syscall_server(task, mode, cbfun, nr_calls)
#define rt_linux_syscall_server_create(task) \
	rt_sync_async_linux_syscall_server_create(task, SYNC_LINUX_SYSCALL, NULL, 1)

/* ---- needs a kernel RTAI: -ENOSYS (void calls do nothing), with a message on stderr once ---- */
int rt_request_irq(unsigned irq, int (*handler)(unsigned irq, void *cookie), void *cookie, int retmode);
int rt_release_irq(unsigned irq);
int rt_irq_wait(unsigned irq);
int rt_irq_wait_if(unsigned irq);
int rt_irq_wait_until(unsigned irq, RTIME time);
int rt_irq_wait_timed(unsigned irq, RTIME delay);
int rt_irq_signal(unsigned irq);
int rt_request_irq_task(unsigned irq, void *handler, int type, int affine2task);
int rt_release_irq_task(unsigned irq);
void rt_pend_linux_irq(unsigned irq);
void rt_request_rtc(int rtc_freq, void *handler);
void rt_release_rtc(void);
struct apic_timer_setup_data;
void start_rt_apic_timers(struct apic_timer_setup_data *setup_mode, unsigned int rcvr_jiffies_cpuid);
void rt_spv_RMS(int cpuid);
void rt_task_set_resume_end_times(RTIME resume, RTIME end);
int rt_task_signal_handler(RT_TASK *task, void (*handler)(void));  /* 0 for a NULL handler */
int rt_usp_signal_handler(void (*handler)(void));
int rt_get_linux_signal(RT_TASK *task);
int rt_get_errno(RT_TASK *task);
int rt_set_linux_signal_handler(RT_TASK *task, void (*handler)(int sig));
void rt_boom(void);
void rt_mmgr_stats(void);
void rt_stomp(void);
RT_TASK *ftask_init(unsigned long name, int priority);
RTIME start_ftimer(long period, long ftick_freq);
RTIME stop_ftimer(void);
int kernel_calibrator(int period, int loops, int Latency);

/* RTAI's conversions between ns and TSC counts at a given frequency. */
static inline RTIME nanos2tscnts(RTIME nanos, unsigned int cpu_freq)
{
	return (RTIME)((long double)nanos * ((long double)cpu_freq / 1000000000.0L));
}

static inline RTIME tscnts2nanos(RTIME tscnts, unsigned int cpu_freq)
{
	return (RTIME)((long double)tscnts * (1000000000.0L / (long double)cpu_freq));
}

/* reflex extensions. The registry lives in the shm region /<namespace> (env REFLEX_RTAI_NAMESPACE,
 * default "reflex-rtai"); reflex_rtai_unlink() removes it and the namespace's shm objects (for tests
 * and clean-up tools; mappings already made stay valid). */
const char *reflex_rtai_namespace(void);
int reflex_rtai_unlink(void);

#ifdef __cplusplus
}
#endif

#endif /* !_RTAI_LXRT_H */
