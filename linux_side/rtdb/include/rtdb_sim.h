/* CAMBADA's RTDB calls for a process that hosts every agent's RTDB (rtdb_sim.h: the simulator),
 * over reflex's RTDB. Same include guard and prototypes as CAMBADA's. */
#ifndef __RTDB_SIM_H
#define __RTDB_SIM_H

#ifdef __cplusplus
extern "C" {
#endif

#include "rtdbdefs.h"

/* [init-only] Open the RTDB of every agent of the config (second_rtdb != 0: the second team's,
 * at indices MAX_AGENTS + n). Returns 0 or -1 (DB_error()). */
int DB_init_all(int second_rtdb);

/* [init-only] Close what DB_init_all opened for that team. */
void DB_free_all(int second_rtdb);

/* See rtdb_api.h. */
int DB_put_in(int rtdb, int to_agent, int id, void *value, int life);

/* [rt-safe] Read item `id` of `from_agent` (SELF: the RTDB's own) from the RTDB of agent `rtdb`.
 * Returns its age in ms or -1, like DB_get. */
int DB_get_from(int rtdb, int from_agent, int id, void *value);

/* [init-only] The config DB_init / DB_init_all load (an rtdb.ini table or an rtdb.conf); NULL:
 * back to the default search. Call before DB_init. */
void DB_set_config_file(const char *cf);

#ifdef __cplusplus
}
#endif

#endif /* __RTDB_SIM_H */
