/* rtai.h — RTAI's base header: configuration and the arithmetic helpers RTAI programs use
 * (rtai_rdtsc, rtai_imuldiv, rtai_llimd, rtai_ulldiv), here as portable inline functions. */
#ifndef _RTAI_RTAI_H
#define _RTAI_RTAI_H

#include <rtai_config.h>
#include <rtai_types.h>

#ifdef __cplusplus
extern "C" {
#endif

/* The CPU's time-stamp counter (what RTAI counts are here when the TSC is invariant). */
static inline unsigned long long rtai_rdtsc(void)
{
#if defined(__x86_64__) || defined(__i386__)
	unsigned int lo, hi;
	__asm__ __volatile__("rdtsc" : "=a"(lo), "=d"(hi));
	return ((unsigned long long)hi << 32) | lo;
#else
	return 0;
#endif
}

/* i * mult / div, without overflow of the product. */
static inline int rtai_imuldiv(int i, int mult, int div)
{
	return (int)((long long)i * mult / div);
}

/* ll * mult / div with a 128-bit intermediate (RTAI's llimd). */
static inline long long rtai_llimd(long long ll, int mult, int div)
{
	return (long long)((__int128)ll * mult / div);
}

/* ull / uld, the remainder in *r (RTAI's ulldiv). */
static inline unsigned long long rtai_ulldiv(unsigned long long ull, unsigned long uld, unsigned long *r)
{
	if (r) {
		*r = (unsigned long)(ull % uld);
	}
	return ull / uld;
}

static inline unsigned long long rtai_u64div32c(unsigned long long a, unsigned long b, int *r)
{
	if (r) {
		*r = (int)(a % b);
	}
	return a / b;
}

#ifdef __cplusplus
}
#endif

#endif /* !_RTAI_RTAI_H */
