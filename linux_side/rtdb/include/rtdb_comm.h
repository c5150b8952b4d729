/* CAMBADA's RTDB calls for the team communication process (rtdb_comm.h), over reflex's RTDB.
 * Same include guard and prototypes as CAMBADA's. */
#ifndef __RTDB_COMM_H
#define __RTDB_COMM_H

#ifdef __cplusplus
extern "C" {
#endif

#include "rtdb_api.h"

/* [non-rt] Store a team-mate's shared item received from the network, `life` ms old at the
 * sender. `size` must be the item's size. Returns the item's size, or -1 (DB_error() says why):
 * not initialised, own agent / SELF, a local item, unknown agent or item, size mismatch. */
int DB_comm_put(int agent, int id, int size, void *value, int life);

/* [non-rt] Fill rec[] with this agent's shared items (id, size, period), in config order; rec has
 * room for MAX_RECS. Returns how many, or -1 if not initialised. */
int DB_comm_ini(RTDBconf_var *rec);

#ifdef __cplusplus
}
#endif

#endif /* __RTDB_COMM_H */
