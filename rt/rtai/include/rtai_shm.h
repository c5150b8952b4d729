/* rtai_shm.h — RTAI named shared memory and heaps over reflex: POSIX shm objects named after the
 * nam2num name, so the same name in two processes maps the same memory; new memory is zero-filled.
 * A block lives while some live process holds an allocation of it. Heaps (rt_heap_open and the
 * global heap of rt_malloc / rt_named_malloc) carry a process-shared allocator. */
#ifndef _RTAI_SHM_H
#define _RTAI_SHM_H

#include <fcntl.h>
#include <unistd.h>
#include <sys/mman.h>
#include <sys/ioctl.h>
#include <rtai_lxrt.h>

#define GLOBAL_HEAP_ID  0x9ac6d9e7  /* nam2num("RTGLBH") */

#define USE_VMALLOC     0
#define USE_GFP_KERNEL  1
#define USE_GFP_ATOMIC  2
#define USE_GFP_DMA     3

#define RTAI_SHM_DEV  "/dev/rtai_shm"

#ifdef __cplusplus
extern "C" {
#endif

/* [non-rt] Map (creating if needed) the shared memory called `name`, `size` bytes (an existing block
 * keeps its size and is returned whatever size is given, 0 included). `suprt` is accepted and
 * ignored (no kernel allocators here); `start` is a mapping hint. NULL on error. */
void *_rt_shm_alloc(void *start, unsigned long name, int size, int suprt, int isheap);
void *rt_shm_alloc(unsigned long name, int size, int suprt);
void *rt_heap_open(unsigned long name, int size, int suprt);
/* [non-rt] Undo one allocation of this process (`name`, or the mapped address); the block is
 * removed when no process holds one. Returns its size, or 0 if this process had none. */
int rt_shm_free(unsigned long name);

#define rtai_kmalloc(name, size)  rt_shm_alloc(name, size, USE_VMALLOC)
#define rtai_kfree(name)          rt_shm_free(name)
#define rtai_malloc(name, size)   rt_shm_alloc(name, size, USE_VMALLOC)
#define rtai_free(name, adr)      rt_shm_free(name)
#define rt_shm_alloc_adr(start_address, name, size, suprt)  _rt_shm_alloc(start_address, name, size, suprt, 0)
#define rtai_malloc_adr(start_address, name, size)  _rt_shm_alloc(start_address, name, size, USE_VMALLOC, 0)
#define rt_heap_open_adr(start, name, size, suprt)  _rt_shm_alloc(start, name, size, suprt, 1)
#define rt_heap_close(name, adr)  rt_shm_free(name)
#define rt_heap_init         rt_heap_open
#define rt_heap_create       rt_heap_open
#define rt_heap_acquire      rt_heap_open
#define rt_heap_init_adr     rt_heap_open_adr
#define rt_heap_create_adr   rt_heap_open_adr
#define rt_heap_acquire_adr  rt_heap_open_adr
#define rt_heap_delete       rt_heap_close
#define rt_heap_destroy      rt_heap_close
#define rt_heap_release      rt_heap_close
/* The global heap (env REFLEX_RTAI_GLOBAL_HEAP bytes when first created, default 1 MiB). */
#define rt_global_heap_open()   rt_heap_open(GLOBAL_HEAP_ID, 0, 0)
#define rt_global_heap_close()  rt_heap_close(GLOBAL_HEAP_ID, 0)

/* [non-rt] Allocation from the heap rt_heap_open gave last (else the global heap) ... */
void *rt_halloc(int size);
void rt_hfree(void *addr);
void *rt_named_halloc(unsigned long name, int size);  /* zero-filled; shared by name */
void rt_named_hfree(void *addr);
/* ... and from the global heap. Named blocks are shared by name and freed with their last user. */
void *rt_malloc(int size);
void rt_free(void *addr);
void *rt_named_malloc(unsigned long name, int size);
void rt_named_free(void *addr);

#ifdef __cplusplus
}
#endif

#endif /* !_RTAI_SHM_H */
