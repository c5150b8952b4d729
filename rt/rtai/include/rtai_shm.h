/* rtai_shm.h — RTAI named shared memory over reflex: POSIX shm objects named after the nam2num
 * name, so the same name in two processes maps the same memory; new memory is zero-filled. */
#ifndef REFLEX_RTAI_SHM_H
#define REFLEX_RTAI_SHM_H

#include <rtai_lxrt.h>

#ifdef __cplusplus
extern "C" {
#endif

#define USE_VMALLOC    0
#define USE_GFP_KERNEL 1
#define USE_GFP_ATOMIC 2
#define USE_GFP_DMA    3

/* [non-rt] Map (creating if needed) the shared memory called `name`, `size` bytes (an existing
 * object keeps its size). `suprt` is accepted and ignored (no kernel allocators here). NULL on error. */
void *rt_shm_alloc(unsigned long name, int size, int suprt);
/* [non-rt] Unmap it from this process; the object is removed when its last user frees it.
 * Returns its size, or 0 if this process had not mapped it. */
int rt_shm_free(unsigned long name);

#define rtai_malloc(name, size) rt_shm_alloc((name), (size), USE_VMALLOC)
#define rtai_free(name, adr) ((void)(adr), rt_shm_free(name))
#define rt_heap_open(name, size, suprt) rt_shm_alloc((name), (size), (suprt))

#ifdef __cplusplus
}
#endif

#endif /* REFLEX_RTAI_SHM_H */
