/* rtai_msg.h — RTAI intertask messages (send/receive/rpc/return of an unsigned long) over reflex;
 * synchronous, senders queued by priority at the receiver; tasks may be in different processes. */
#ifndef REFLEX_RTAI_MSG_H
#define REFLEX_RTAI_MSG_H

#include <rtai_lxrt.h>

#ifdef __cplusplus
extern "C" {
#endif

/* [rt-safe] All return the partner task on success, NULL on failure (timeout, not waiting for
 * _if calls, invalid or deleted task). A calling thread without a task gets an implicit one.
 * rt_send: blocks until `task` receives. rt_send_if: only if `task` is already receiving.
 * rt_receive(task, &msg): from `task`, or from anyone when task is NULL.
 * rt_rpc: send, then block until the receiver calls rt_return(sender, result). */
RT_TASK *rt_send(RT_TASK *task, unsigned long msg);
RT_TASK *rt_send_if(RT_TASK *task, unsigned long msg);
RT_TASK *rt_send_until(RT_TASK *task, unsigned long msg, RTIME time);
RT_TASK *rt_send_timed(RT_TASK *task, unsigned long msg, RTIME delay);
RT_TASK *rt_receive(RT_TASK *task, unsigned long *msg);
RT_TASK *rt_receive_if(RT_TASK *task, unsigned long *msg);
RT_TASK *rt_receive_until(RT_TASK *task, unsigned long *msg, RTIME time);
RT_TASK *rt_receive_timed(RT_TASK *task, unsigned long *msg, RTIME delay);
RT_TASK *rt_rpc(RT_TASK *task, unsigned long to_do, unsigned long *result);
RT_TASK *rt_rpc_if(RT_TASK *task, unsigned long to_do, unsigned long *result);
RT_TASK *rt_rpc_timed(RT_TASK *task, unsigned long to_do, unsigned long *result, RTIME delay);
RT_TASK *rt_return(RT_TASK *task, unsigned long result);
/* nonzero if `task` is blocked in an rt_rpc to the caller, waiting for rt_return */
int rt_isrpc(RT_TASK *task);

#ifdef __cplusplus
}
#endif

#endif /* REFLEX_RTAI_MSG_H */
