/* rtai_bits.h — RTAI's event flags (BITS) over reflex: an unsigned long mask in shared memory that
 * tasks of any process wait on with a test (ALL_SET, ANY_CLR, ...) and change on exit (SET_BITS,
 * ...). Semantics and return codes are RTAI's (base/ipc/bits). The compound tests (ALL_SET_AND_...)
 * take their two masks as the low (first) and high (second) 32 bits of `testmasks`. */
#ifndef _RTAI_BITS_H
#define _RTAI_BITS_H

#include <rtai_types.h>
#include <rtai_lxrt.h>

#define RT_BITS_MAGIC 0x9ac24448  /* nam2num("rtbits") */

#define ALL_SET               0
#define ANY_SET               1
#define ALL_CLR               2
#define ANY_CLR               3

#define ALL_SET_AND_ANY_SET   4
#define ALL_SET_AND_ALL_CLR   5
#define ALL_SET_AND_ANY_CLR   6
#define ANY_SET_AND_ALL_CLR   7
#define ANY_SET_AND_ANY_CLR   8
#define ALL_CLR_AND_ANY_CLR   9

#define ALL_SET_OR_ANY_SET   10
#define ALL_SET_OR_ALL_CLR   11
#define ALL_SET_OR_ANY_CLR   12
#define ANY_SET_OR_ALL_CLR   13
#define ANY_SET_OR_ANY_CLR   14
#define ALL_CLR_OR_ANY_CLR   15

#define SET_BITS              0
#define CLR_BITS              1
#define SET_CLR_BITS          2
#define NOP_BITS              3

#define BITS_ERR     (RTE_OBJINV)
#define BITS_TIMOUT  (RTE_TIMOUT)

struct rt_bits_struct;

typedef struct rt_bits_struct {
	int opaque;
} BITS;

#ifdef __cplusplus
extern "C" {
#endif

/* [non-rt] Event flags called `name` (0: a unique name) with the initial mask; NULL if the name is
 * taken. The named variants share the object by name. delete: 0 (waiters return RTE_OBJREM). */
struct rt_bits_struct *rt_bits_init(unsigned long name, unsigned long mask);
int rt_bits_delete(struct rt_bits_struct *bits);
struct rt_bits_struct *rt_named_bits_init(const char *name, unsigned long mask);
int rt_named_bits_delete(struct rt_bits_struct *bits);

/* [rt-safe] The mask; reset sets it (and releases every waiter) and returns the old one; signal
 * applies setfun (SET_BITS, CLR_BITS, SET_CLR_BITS, NOP_BITS) and returns the new mask, releasing the
 * waiters whose test now holds. */
unsigned long rt_get_bits(struct rt_bits_struct *bits);
unsigned long rt_bits_reset(struct rt_bits_struct *bits, unsigned long mask);
unsigned long rt_bits_signal(struct rt_bits_struct *bits, int setfun, unsigned long masks);

/* [rt-safe] Wait until testfun(testmasks) holds, then apply exitfun(exitmasks); *resulting_mask is
 * the mask when the test held. 0, or RTE_UNBLKD (signal), RTE_OBJREM (deleted), RTE_TIMOUT;
 * wait_if returns 1 if the test held (and exitfun was applied), 0 if not. */
int rt_bits_wait(struct rt_bits_struct *bits, int testfun, unsigned long testmasks, int exitfun,
                 unsigned long exitmasks, unsigned long *resulting_mask);
int rt_bits_wait_if(struct rt_bits_struct *bits, int testfun, unsigned long testmasks, int exitfun,
                    unsigned long exitmasks, unsigned long *resulting_mask);
int rt_bits_wait_until(struct rt_bits_struct *bits, int testfun, unsigned long testmasks, int exitfun,
                       unsigned long exitmasks, RTIME time, unsigned long *resulting_mask);
int rt_bits_wait_timed(struct rt_bits_struct *bits, int testfun, unsigned long testmasks, int exitfun,
                       unsigned long exitmasks, RTIME delay, unsigned long *resulting_mask);

#ifdef __cplusplus
}
#endif

#endif /* !_RTAI_BITS_H */
