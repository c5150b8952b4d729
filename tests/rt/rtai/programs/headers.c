/* headers — every RTAI header reflex installs, together, as C (and as C++: the test compiles it
 * with both); and the macros and constants RTAI programs take from them. "headers ok". */
#include <rtai.h>
#include <rtai_config.h>
#include <rtai_types.h>
#include <rtai_sched.h>
#include <rtai_nam2num.h>
#include <rtai_lxrt.h>
#include <rtai_sem.h>
#include <rtai_mbx.h>
#include <rtai_msg.h>
#include <rtai_shm.h>
#include <rtai_netrpc.h>
#include <rtai_comedi.h>

int main(void)
{
	struct rt_poll_s p = { NULL, RT_POLL_MBX_RECV };
	struct tm when;
	RT_TASK_INFO info;
	char name[7];
	int prio = 0, base = 0;
	memset(&when, 0, sizeof when);
	num2nam(nam2num("HDRS"), name);
	printf("headers: %s %d %d %lu %d %d %x %d\n", name, RESEM_BINSEM, (int)sizeof(union rtai_lxrt_t), p.forwhat,
	       rt_is_soft_real_time(NULL), rt_get_priorities(NULL, &prio, &base), FORCE_SOFT,
	       rt_task_get_info(NULL, &info));
	if (!rt_is_reterr(RTE_TIMOUT) || RT_SCHED_LOWEST_PRIORITY <= 0 || CONFIG_RTAI_USE_NEWERR != 1) return 1;
	printf("headers ok\n");
	return 0;
}
