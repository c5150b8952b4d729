/* The CAMBADA RTDB API (rtdb_api.h) over reflex's shared-memory RTDB, with CAMBADA's exact
 * prototypes: a C++ program that includes this and CAMBADA's own headers compiles, and a program
 * written against CAMBADA links against libreflex_rtdb unchanged. Same include guard as CAMBADA's.
 * DB_put / DB_get never block and never allocate after DB_init. */
#ifndef __RTDB_API_H
#define __RTDB_API_H

#ifdef __cplusplus
extern "C" {
#endif

#include "rtdbdefs.h"

/* [init-only] Open this agent's RTDB ($AGENT: number or name), creating its region if needed.
 * Config: DB_set_config_file(), $REFLEX_RTDB_CONF, ../config/rtdb.ini, the installed rtdb.conf.
 * $SECOND_RTDB set: the second team's RTDB (simulator). Returns 0, or -1 (reason: DB_error(),
 * also printed to stderr). Calling it again while initialised returns 0. */
int DB_init(void);

/* [init-only] Close this agent's RTDB (the region stays while other processes use it). */
void DB_free(void);

/* [rt-safe] Write item `id` of this agent from `value` (the item's size). Returns the item's size
 * in bytes, or -1: not initialised, unknown id, not this agent's item, or another writer is
 * writing the same item right now (each item has one producer). */
int DB_put(int id, void *value);

/* [rt-safe] Copy item `id` of `agent` (SELF: this agent) into `value`. Returns its age in ms (now -
 * time of the write; for team-mates' items plus their age at the sender), or -1: not initialised,
 * unknown agent or item, or never written (then `value` is zeroed, as CAMBADA's fresh memory). */
int DB_get(int agent, int id, void *value);

/* This process's agent number (index in AGENTS): after DB_init, [rt-safe]; before it, [non-rt]
 * $AGENT resolved against the config; -1 if that does not resolve. */
int Whoami(void);

/* [rt-safe] Write item `id` of agent `to_agent` (SELF: the RTDB's own) into the RTDB of agent
 * `rtdb` (DB_init's, or one of DB_init_all's: MAX_AGENTS + n for the second team), with age
 * `life` ms. Any stored item, local ones included. Returns the item's size or -1. */
int DB_put_in(int rtdb, int to_agent, int id, void *value, int life);

#ifdef __cplusplus
}
#endif

#endif /* __RTDB_API_H */
