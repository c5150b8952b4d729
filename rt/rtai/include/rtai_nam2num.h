/* rtai_nam2num.h — RTAI's 6-character object names <-> unsigned long identifiers. */
#ifndef _RTAI_NAM2NUM_H
#define _RTAI_NAM2NUM_H

#include <ctype.h>
#include <string.h>

#include <rtai_types.h>

#ifdef __cplusplus
extern "C" {
#endif

#define MAX_NAM2NUM 4096000003UL /* nam2num("$$$$$$") + 2 */

/* Letters (case-insensitive), digits, '_', '@', '.'; any other character counts as '$'; base 40,
 * plus 2; an empty name is 0xFFFFFFFF. num2nam needs a 7-byte buffer. [rt-safe] */
unsigned long nam2num(const char *name);
void num2nam(unsigned long num, char *name);

#ifdef __cplusplus
}
#endif

#endif /* !_RTAI_NAM2NUM_H */
