/* rtai_msg.h — RTAI intertask messages over reflex: send/receive/rpc/return of an unsigned long and
 * the extended sendx/rpcx/receivex/returnx of buffers; synchronous, senders queued by priority at
 * the receiver; tasks may be in different processes. Return codes are RTAI's (base/ipc/msg). */
#ifndef _RTAI_MSG_H
#define _RTAI_MSG_H

#include <rtai_types.h>
#include <rtai_lxrt.h>

#define MSG_ERR ((RT_TASK *)RTE_OBJINV)

struct rt_task_struct;
struct QueueBlock;
struct QueueHook;

typedef struct t_msgcb {
	int opaque;
} MSGCB;

#ifdef __cplusplus
extern "C" {
#endif

/* [rt-safe] All return the partner task on success; NULL when an _if call found no partner ready;
 * (RT_TASK *)RTE_TIMOUT on timeout, (RT_TASK *)RTE_UNBLKD when a signal ended the wait,
 * (RT_TASK *)RTE_OBJREM when the partner was deleted or died, (RT_TASK *)RTE_OBJINV for an invalid
 * task. A calling thread without a task gets an implicit one.
 * rt_send: blocks until `task` receives. rt_receive(task, &msg): from `task`, or anyone (NULL);
 * msg receives an unsigned long. rt_rpc: send, then block until rt_return(sender, result), which
 * stores an unsigned long at `result`. rt_evdrp: the first message, left queued. */
RT_TASK *rt_send(RT_TASK *task, unsigned long msg);
RT_TASK *rt_send_if(RT_TASK *task, unsigned long msg);
RT_TASK *rt_send_until(RT_TASK *task, unsigned long msg, RTIME time);
RT_TASK *rt_send_timed(RT_TASK *task, unsigned long msg, RTIME delay);
RT_TASK *rt_evdrp(RT_TASK *task, void *msg);
RT_TASK *rt_receive(RT_TASK *task, void *msg);
RT_TASK *rt_receive_if(RT_TASK *task, void *msg);
RT_TASK *rt_receive_until(RT_TASK *task, void *msg, RTIME time);
RT_TASK *rt_receive_timed(RT_TASK *task, void *msg, RTIME delay);
RT_TASK *rt_rpc(RT_TASK *task, unsigned long to_do, void *result);
RT_TASK *rt_rpc_if(RT_TASK *task, unsigned long to_do, void *result);
RT_TASK *rt_rpc_until(RT_TASK *task, unsigned long to_do, void *result, RTIME time);
RT_TASK *rt_rpc_timed(RT_TASK *task, unsigned long to_do, void *result, RTIME delay);
int rt_isrpc(RT_TASK *task);  /* nonzero if `task` waits in an rt_rpc for the caller's rt_return */
RT_TASK *rt_return(RT_TASK *task, unsigned long result);

/* Extended messages: buffers of any size (between processes at most REFLEX_RTAI_MSG_BYTES, default
 * 1024, set when the namespace is created). rt_receivex stores the bytes received in *len; a reply
 * longer than rsize is truncated; rt_sendx returns once the receiver has copied the buffer. */
RT_TASK *rt_rpcx(RT_TASK *task, void *smsg, void *rmsg, int ssize, int rsize);
RT_TASK *rt_rpcx_if(RT_TASK *task, void *smsg, void *rmsg, int ssize, int rsize);
RT_TASK *rt_rpcx_until(RT_TASK *task, void *smsg, void *rmsg, int ssize, int rsize, RTIME time);
RT_TASK *rt_rpcx_timed(RT_TASK *task, void *smsg, void *rmsg, int ssize, int rsize, RTIME delay);
RT_TASK *rt_sendx(RT_TASK *task, void *msg, int size);
RT_TASK *rt_sendx_if(RT_TASK *task, void *msg, int size);
RT_TASK *rt_sendx_until(RT_TASK *task, void *msg, int size, RTIME time);
RT_TASK *rt_sendx_timed(RT_TASK *task, void *msg, long size, RTIME delay);
RT_TASK *rt_returnx(RT_TASK *task, void *msg, int size);
#define rt_isrpcx(task) rt_isrpc(task)
RT_TASK *rt_evdrpx(RT_TASK *task, void *msg, int size, long *len);
RT_TASK *rt_receivex(RT_TASK *task, void *msg, int size, long *len);
RT_TASK *rt_receivex_if(RT_TASK *task, void *msg, int size, long *len);
RT_TASK *rt_receivex_until(RT_TASK *task, void *msg, int size, long *len, RTIME time);
RT_TASK *rt_receivex_timed(RT_TASK *task, void *msg, int size, long *len, RTIME delay);

/* Not supported yet (declared so that programs build; each returns -ENOSYS, or NULL for tasks, and
 * says so once on stderr): RTAI's proxies and its QNX-like pid-addressed messages and names. Use
 * rt_rpcx/rt_receivex/rt_returnx, which they are built on in RTAI. */
RT_TASK *rt_proxy_attach(RT_TASK *task, void *msg, int nbytes, int priority);
int rt_proxy_detach(RT_TASK *proxy);
RT_TASK *rt_trigger(RT_TASK *proxy);
int rt_Send(pid_t pid, void *smsg, void *rmsg, size_t ssize, size_t rsize);
pid_t rt_Receive(pid_t pid, void *msg, size_t maxsize, size_t *msglen);
pid_t rt_Creceive(pid_t pid, void *msg, size_t maxsize, size_t *msglen, RTIME delay);
pid_t rt_Reply(pid_t pid, void *msg, size_t size);
pid_t rt_Proxy_attach(pid_t pid, void *msg, int nbytes, int priority);
pid_t rt_Proxy_detach(pid_t pid);
pid_t rt_Trigger(pid_t pid);
pid_t rt_Alias_attach(const char *name);
pid_t rt_Name_locate(const char *host, const char *name);
int rt_Name_detach(pid_t pid);

#ifdef __cplusplus
}
#endif

#endif /* !_RTAI_MSG_H */
