/* rtai_mbx.h — RTAI mailboxes over reflex: byte-stream buffers in shared memory; one sender and one
 * receiver at a time (others queue by priority), so messages never interleave; works across processes. */
#ifndef REFLEX_RTAI_MBX_H
#define REFLEX_RTAI_MBX_H

#include <rtai_lxrt.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef struct rt_mailbox MBX;

/* [non-rt] A mailbox of `size` bytes named `name`; NULL if the name is taken or space ran out. */
MBX *rt_mbx_init(unsigned long name, int size);
/* [non-rt] 0; blocked senders/receivers return with their bytes not transferred. */
int rt_mbx_delete(MBX *mbx);

/* [rt-safe] All return the number of bytes NOT sent/received (0 = all), or RTE_OBJINV.
 * send/receive: block until everything is transferred.
 * _wp: transfer what can be transferred now. _if: all or nothing, never block.
 * _until: absolute counts; _timed: relative counts; partial on timeout.
 * ovrwr_send: never blocks; overwrites the oldest bytes when there is no room. */
int rt_mbx_send(MBX *mbx, void *msg, int msg_size);
int rt_mbx_send_wp(MBX *mbx, void *msg, int msg_size);
int rt_mbx_send_if(MBX *mbx, void *msg, int msg_size);
int rt_mbx_send_until(MBX *mbx, void *msg, int msg_size, RTIME time);
int rt_mbx_send_timed(MBX *mbx, void *msg, int msg_size, RTIME delay);
int rt_mbx_ovrwr_send(MBX *mbx, void *msg, int msg_size);
int rt_mbx_receive(MBX *mbx, void *msg, int msg_size);
int rt_mbx_receive_wp(MBX *mbx, void *msg, int msg_size);
int rt_mbx_receive_if(MBX *mbx, void *msg, int msg_size);
int rt_mbx_receive_until(MBX *mbx, void *msg, int msg_size, RTIME time);
int rt_mbx_receive_timed(MBX *mbx, void *msg, int msg_size, RTIME delay);

#ifdef __cplusplus
}
#endif

#endif /* REFLEX_RTAI_MBX_H */
