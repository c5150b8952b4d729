/* rtai_config.h — the configuration an RTAI program can test, as reflex's user-space RTAI provides
 * it: the new error scheme (RTE_BASE 0x3FFFFF00, RTAI's x86 default), rt_poll, TSC counts. */
#ifndef _RTAI_CONFIG_H
#define _RTAI_CONFIG_H

#define REFLEX_RTAI 1               /* this is reflex's user-space RTAI, not a kernel RTAI */
#define CONFIG_RTAI_USE_NEWERR 1
#define CONFIG_RTAI_RT_POLL 1
#define CONFIG_RTAI_TSC 1           /* counts are TSC ticks (ns when the TSC is not invariant) */
#define CONFIG_RTAI_LXRT_INLINE 0   /* calls are library functions, not inlined system calls */
#ifndef CONFIG_MMU
#define CONFIG_MMU 1
#endif

#endif /* _RTAI_CONFIG_H */
