/* messages — RTAI intertask messages between two LXRT threads, as RTAI's switches and master/
 * slave examples use them: send/receive, rpc/return, the extended rpcx/receivex/returnx and sendx,
 * eavesdropping and the NEWERR codes of timeouts. Exit 0 and "messages ok" on success. */
#include <rtai_msg.h>

static RT_TASK *server;
static volatile int server_ready;

static void *serve(void *arg)
{
	unsigned long msg;
	char buf[64];
	long len;
	RT_TASK *from;
	(void)arg;
	server = rt_thread_init(nam2num("MSRV"), 2, 0, SCHED_FIFO, 0xFF);
	server_ready = 1;
	from = rt_receive(NULL, &msg);               /* a plain send */
	if (!from || msg != 7) exit(10);
	from = rt_receive(NULL, &msg);               /* an rpc */
	if (!rt_isrpc(from)) exit(11);
	rt_return(from, msg * 6);
	from = rt_receivex(NULL, buf, sizeof buf, &len);  /* an rpcx */
	if (!from || len != 6 || strcmp(buf, "hello") != 0) exit(12);
	rt_returnx(from, "world", 6);
	while (!rt_evdrp(NULL, &msg)) {              /* a sendx, looked at before it is taken */
		rt_sleep(nano2count(1000000));
	}
	from = rt_receivex(NULL, buf, sizeof buf, &len);
	if (!from || len != 5 || strcmp(buf, "note") != 0) exit(13);
	rt_thread_delete(NULL);
	return NULL;
}

int main(void)
{
	RT_TASK *me;
	long th;
	unsigned long reply = 0;
	char rep[16] = "";
	if (!(me = rt_task_init_schmod(nam2num("MCLI"), 5, 0, 0, SCHED_FIFO, 0xFF))) {
		printf("CANNOT INIT TASK\n");
		return 1;
	}
	if (rt_receive_timed(NULL, &reply, nano2count(1000000)) != (RT_TASK *)RTE_TIMOUT) return 2;
	if (rt_receive_if(NULL, &reply) != NULL) return 3;
	th = rt_thread_create(serve, NULL, 0);
	while (!server_ready) {
		rt_sleep(nano2count(1000000));
	}
	if (rt_send(server, 7) != server) return 4;
	if (rt_rpc(server, 7, &reply) != server || reply != 42) return 5;
	if (rt_rpcx(server, "hello", rep, 6, sizeof rep) != server || strcmp(rep, "world") != 0) return 6;
	if (rt_sendx(server, "note", 5) != server) return 7;
	rt_thread_join(th);
	if (rt_send_timed(server, 1, nano2count(1000000)) != MSG_ERR) return 8;  /* gone */
	rt_task_delete(me);
	printf("messages ok\n");
	return 0;
}
