/* rtai_tbx.h — RTAI's message queues (RT_MSGQ) and the typed mailboxes (TBX) RTAI builds on them.
 * A queue holds up to `nmsg` messages ordered by priority (a smaller number first; FIFO among
 * equals); messages up to `msg_size` bytes sit in the queue's slots, larger ones in a pool of the
 * queue (RTAI: its kernel heap). Senders block while every slot is full, receivers while it is empty;
 * a broadcast reaches every receiver waiting at that moment. Queues are named and shared across
 * processes (rt_get_adr(name) finds one). Return values are RTAI's (new error scheme): send 0, the
 * receive calls the bytes not received (0: all), broadcast the number of receivers reached, RTE_*
 * codes on timeout / deletion / a signal; the _if calls return msg_size (send, receive) or 0
 * (broadcast) when they would block. */
#ifndef _RTAI_RT_MSGQ_H
#define _RTAI_RT_MSGQ_H

#include <signal.h>

#include <rtai_lxrt.h>
#include <rtai_sem.h>

#define TBX RT_MSGQ

#ifdef __cplusplus
extern "C" {
#endif

typedef struct rt_msgq {
	int dummy;
} RT_MSGQ;

/* Create the queue `msgq` (a name, nam2num), or return the existing one of that name. */
RT_MSGQ *rt_msgq_init(unsigned long msgq, int nmsg, int msg_size);
int rt_msgq_delete(RT_MSGQ *msgq);
RT_MSGQ *rt_named_msgq_init(const char *name, int nmsg, int size);
int rt_named_msgq_delete(RT_MSGQ *msgq);

int rt_msg_send(RT_MSGQ *msgq, void *msg, int msg_size, int msgprio);
int rt_msg_send_if(RT_MSGQ *msgq, void *msg, int msg_size, int msgprio);
int rt_msg_send_until(RT_MSGQ *msgq, void *msg, int msg_size, int msgprio, RTIME until);
int rt_msg_send_timed(RT_MSGQ *msgq, void *msg, int msg_size, int msgprio, RTIME delay);

int rt_msg_receive(RT_MSGQ *msgq, void *msg, int msg_size, int *msgprio);
int rt_msg_receive_if(RT_MSGQ *msgq, void *msg, int msg_size, int *msgprio);
int rt_msg_receive_until(RT_MSGQ *msgq, void *msg, int msg_size, int *msgprio, RTIME until);
int rt_msg_receive_timed(RT_MSGQ *msgq, void *msg, int msg_size, int *msgprio, RTIME delay);

/* Copy the first message without taking it out (0; msg_size if the queue is empty). */
int rt_msg_evdrp(RT_MSGQ *msgq, void *msg, int msg_size, int *msgprio);

int rt_msg_broadcast(RT_MSGQ *msgq, void *msg, int msg_size, int msgprio);
int rt_msg_broadcast_if(RT_MSGQ *msgq, void *msg, int msg_size, int msgprio);
int rt_msg_broadcast_until(RT_MSGQ *msgq, void *msg, int msg_size, int msgprio, RTIME until);
int rt_msg_broadcast_timed(RT_MSGQ *msgq, void *msg, int msg_size, int msgprio, RTIME delay);

#ifdef __cplusplus
}
#endif

/* TBX, as RTAI defines it on the queues: `size` slots, messages of any size, priority 1 for sends,
 * 0 (ahead of them) for urgent ones. */
#define rt_tbx_init(tbx, size, flags)  rt_msgq_init(tbx, size, 0)
#define rt_tbx_delete(tbx)             rt_msgq_delete(tbx)

#define rt_tbx_send(tbx, msg, msg_size)               rt_msg_send(tbx, msg, msg_size, 1)
#define rt_tbx_send_if(tbx, msg, msg_size)            rt_msg_send_if(tbx, msg, msg_size, 1)
#define rt_tbx_send_until(tbx, msg, msg_size, until)  rt_msg_send_until(tbx, msg, msg_size, 1, until)
#define rt_tbx_send_timed(tbx, msg, msg_size, delay)  rt_msg_send_timed(tbx, msg, msg_size, 1, delay)

#define rt_tbx_receive(tbx, msg, msg_size)               rt_msg_receive(tbx, msg, msg_size, 0)
#define rt_tbx_receive_if(tbx, msg, msg_size)            rt_msg_receive_if(tbx, msg, msg_size, 0)
#define rt_tbx_receive_until(tbx, msg, msg_size, until)  rt_msg_receive_until(tbx, msg, msg_size, 0, until)
#define rt_tbx_receive_timed(tbx, msg, msg_size, delay)  rt_msg_receive_timed(tbx, msg, msg_size, 0, delay)

#define rt_tbx_broadcast(tbx, msg, msg_size)               rt_msg_broadcast(tbx, msg, msg_size, 0)
#define rt_tbx_broadcast_if(tbx, msg, msg_size)            rt_msg_broadcast_if(tbx, msg, msg_size, 0)
#define rt_tbx_broadcast_until(tbx, msg, msg_size, until)  rt_msg_broadcast_until(tbx, msg, msg_size, 0, until)
#define rt_tbx_broadcast_timed(tbx, msg, msg_size, delay)  rt_msg_broadcast_timed(tbx, msg, msg_size, 0, delay)

#define rt_tbx_urgent(tbx, msg, msg_size)               rt_msg_send(tbx, msg, msg_size, 0)
#define rt_tbx_urgent_if(tbx, msg, msg_size)            rt_msg_send_if(tbx, msg, msg_size, 0)
#define rt_tbx_urgent_until(tbx, msg, msg_size, until)  rt_msg_send_until(tbx, msg, msg_size, 0, until)
#define rt_tbx_urgent_timed(tbx, msg, msg_size, delay)  rt_msg_send_timed(tbx, msg, msg_size, 0, delay)

#endif /* !_RTAI_RT_MSGQ_H */
