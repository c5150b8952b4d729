/* rtai_mbx.h — RTAI mailboxes over reflex: byte-stream buffers in shared memory; one sender and one
 * receiver at a time (others queue by priority), so messages never interleave; works across
 * processes. Includes rtai_sem.h (SEM) as RTAI's does. Return codes are RTAI's (base/ipc/mbx). */
#ifndef _RTAI_MBX_H
#define _RTAI_MBX_H

#include <rtai_sem.h>
#include <rtai_lxrt.h>

#define RT_MBX_MAGIC 0x3f81aab  /* nam2num("rtmbx") */

struct rt_task_struct;
struct rt_mailbox;

typedef struct rt_mailbox {
	int opaque;
} MBX;

#ifdef __cplusplus
extern "C" {
#endif

/* [non-rt] A mailbox of `size` bytes named `name` (0: a unique name), its turns queued by `qtype`
 * (FIFO_Q, PRIO_Q or RES_Q). NULL if the name is taken or space ran out. rt_mbx_init uses FIFO_Q. */
struct rt_mailbox *rt_typed_mbx_init(unsigned long name, int size, int qtype);
struct rt_mailbox *rt_mbx_init(unsigned long name, int size);
/* [non-rt] 0 (blocked senders/receivers return RTE_OBJREM); -EFAULT for no mailbox. */
int rt_mbx_delete(struct rt_mailbox *mbx);
/* [non-rt] Shared by name across processes; the last rt_named_mbx_delete frees it. */
struct rt_mailbox *rt_typed_named_mbx_init(const char *name, int size, int qtype);
struct rt_mailbox *rt_named_mbx_init(const char *name, int size);
int rt_named_mbx_delete(struct rt_mailbox *mbx);

/* [rt-safe] The number of bytes NOT transferred (0 = all), or RTE_TIMOUT, RTE_UNBLKD (a signal),
 * RTE_OBJREM (deleted while waiting), RTE_OBJINV.
 * send/receive: block until everything is transferred.
 * _wp: transfer what can be transferred now. _if: all or nothing, never block.
 * _until: absolute counts; _timed: relative counts.
 * ovrwr_send: never blocks; overwrites the oldest bytes when there is no room.
 * evdrp: copy what is there without taking it out. */
int rt_mbx_send(struct rt_mailbox *mbx, void *msg, int msg_size);
int rt_mbx_send_wp(struct rt_mailbox *mbx, void *msg, int msg_size);
int rt_mbx_send_if(struct rt_mailbox *mbx, void *msg, int msg_size);
int rt_mbx_send_until(struct rt_mailbox *mbx, void *msg, int msg_size, RTIME time);
int rt_mbx_send_timed(struct rt_mailbox *mbx, void *msg, int msg_size, RTIME delay);
int rt_mbx_ovrwr_send(struct rt_mailbox *mbx, void *msg, int msg_size);
int rt_mbx_evdrp(struct rt_mailbox *mbx, void *msg, int msg_size);
int rt_mbx_receive(struct rt_mailbox *mbx, void *msg, int msg_size);
int rt_mbx_receive_wp(struct rt_mailbox *mbx, void *msg, int msg_size);
int rt_mbx_receive_if(struct rt_mailbox *mbx, void *msg, int msg_size);
int rt_mbx_receive_until(struct rt_mailbox *mbx, void *msg, int msg_size, RTIME time);
int rt_mbx_receive_timed(struct rt_mailbox *mbx, void *msg, int msg_size, RTIME delay);

#ifdef __cplusplus
}
#endif

#endif /* !_RTAI_MBX_H */
