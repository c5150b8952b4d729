/* shm — RTAI named shared memory and heaps between two processes, as RTAI's shm and heap examples
 * share them: rtai_malloc by name (zero-filled, size 0 finds it), rt_get_adr, the global heap's
 * named blocks. The child (fork) sees what the parent wrote. Exit 0 and "shm ok" on success. */
#include <rtai_shm.h>
#include <sys/wait.h>

int main(void)
{
	int *a, *blk, st = 0;
	pid_t pid;
	if (!(a = rtai_malloc(nam2num("SHMEM"), 4096)) || a[100] != 0) return 1;
	a[100] = 1234;
	if (rt_shm_alloc(nam2num("SHMEM"), 0, USE_VMALLOC) != a || rt_get_adr(nam2num("SHMEM")) != a) return 2;
	rt_global_heap_open();
	if (!(blk = rt_named_malloc(nam2num("BLOCK"), 64))) return 3;
	blk[1] = 77;
	pid = fork();
	if (pid == 0) {
		int *c = rt_shm_alloc(nam2num("SHMEM"), 0, USE_VMALLOC);
		int *cb = rt_named_malloc(nam2num("BLOCK"), 0);
		int ok = c && c[100] == 1234 && cb && cb[1] == 77;
		if (c) c[101] = 4321;
		rt_shm_free(nam2num("SHMEM"));
		_exit(ok ? 0 : 1);
	}
	waitpid(pid, &st, 0);
	if (!WIFEXITED(st) || WEXITSTATUS(st) != 0 || a[101] != 4321) return 4;
	rt_named_free(blk);
	if (rtai_free(nam2num("SHMEM"), a) != 4096 || rt_shm_free(nam2num("SHMEM")) != 4096) return 5;
	if (rt_get_adr(nam2num("SHMEM")) != NULL) return 6;
	rt_printk("shm: %s\n", "rt_printk writes to stderr");
	printf("shm ok\n");
	return 0;
}
