/* The CAMBADA RTDB (rtdb.h) over reflex's shared-memory RTDB. Like CAMBADA's rtdb.h it brings the
 * item and agent ids (rtdb_user.h, written by `reflex-rtdb generate`, when it is on the include
 * path), the API (rtdb_api.h), and in C++ the team's HWcomm_rtdb.h when the program has one; plus
 * the comm/simulator calls and reflex's DB_error(). Same include guard as CAMBADA's. */
#ifndef __RTDB_H
#define __RTDB_H

#if defined(__has_include)
#if __has_include("rtdb_user.h")
#include "rtdb_user.h"
#endif
#endif

#include "rtdb_api.h"
#include "rtdb_comm.h"
#include "rtdb_sim.h"

#ifdef __cplusplus
extern "C" {
#endif

/* [rt-safe] The message of the last failed DB_init / DB_init_all / DB_comm_put (empty if none). */
const char *DB_error(void);

#ifdef __cplusplus
}
#endif

#if defined(__cplusplus) && defined(__has_include)
#if __has_include("HWcomm_rtdb.h")
#include "HWcomm_rtdb.h"
#endif
#endif

#endif /* __RTDB_H */
