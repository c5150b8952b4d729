/* rtai_netrpc.h — RTAI's net RPC (RTAI services of another machine's kernel RTAI): not supported by
 * reflex's user-space RTAI. The calls are declared so that programs build; each returns -ENOSYS (0
 * for the node/name lookups, NULL for pointers) and says so once on stderr. Between machines, use
 * sockets or DDS (see rt/rtai/README.md). */
#ifndef _RTAI_NETRPC_H
#define _RTAI_NETRPC_H

#include <rtai_lxrt.h>
#include <rtai_sem.h>
#include <rtai_mbx.h>
#include <rtai_msg.h>

#define NET_RPC_EXT  1

#ifdef __cplusplus
extern "C" {
#endif

unsigned long ddn2nl(const char *ddn);
unsigned long rt_set_this_node(const char *ddn, unsigned long node, int hard);
int rt_request_port(unsigned long node);
int rt_request_port_id(unsigned long node, long id);
int rt_request_port_mbx(unsigned long node, void *mbx);
int rt_request_hard_port(unsigned long node);
int rt_request_soft_port(unsigned long node);
int rt_release_port(unsigned long node, int port);
int rt_waiting_return(unsigned long node, int port);
int rt_sync_net_rpc(unsigned long node, int port);
void *rt_get_net_rpc_ret(MBX *mbx, unsigned long long *retval, unsigned long long *msg1, void *msg2,
                         unsigned long long *msg3, RTIME timeout, int type);
int rt_set_netrpc_timeout(int port, RTIME timeout);
int rt_send_req_rel_port(unsigned long node, int port, unsigned long id, MBX *mbx, int hard);
/* -ENOSYS for a remote request `what` (the message names it). */
int reflex_rtai_netrpc_remote(const char *what);

#ifdef __cplusplus
}
#endif

#endif /* !_RTAI_NETRPC_H */
