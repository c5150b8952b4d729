/* The CAMBADA RTDB C API over reflex's shared-memory RTDB: existing CAMBADA agent code compiles
 * and links against this unchanged. DB_get never blocks a writer and DB_put never waits for a
 * reader; both are allocation-free after DB_init. Item ids: the header `reflex-rtdb generate`
 * writes (`#define BALL 0`...), i.e. the order of ITEM declarations in rtdb.conf. */
#ifndef REFLEX_RTDB_H
#define REFLEX_RTDB_H

#ifdef __cplusplus
extern "C" {
#endif

/* [init-only] Open this agent's RTDB, creating the shm region if it does not exist.
 * Config: $REFLEX_RTDB_CONF, else the default rtdb.conf (see linux_side/rtdb/rtdb.hpp).
 * Agent: $AGENT (name or number). Region: $REFLEX_RTDB_NAME, else "reflex.rtdb.<agent name>".
 * Returns 0, or -1 with the reason in DB_error() (also printed to stderr). Calling it again
 * while initialised returns 0. */
int DB_init(void);

/* [init-only] Unmap the RTDB (the region stays for the other processes). */
void DB_free(void);

/* [rt-safe] Write item `id` of this agent (Whoami()) from `value` (the item's size in bytes).
 * Returns 0, or -1: not initialised, unknown id, or the item is being written concurrently by
 * another writer (each item must have one producer). */
int DB_put(int id, const void *value);

/* [rt-safe] Copy item `id` of `agent` into `value` (the item's size in bytes). Returns the item's
 * age in ms (now - time of the write, for team-mates' items plus the age at the sender), or -1:
 * not initialised, unknown agent or item, never written, or a write kept overlapping. */
int DB_get(int agent, int id, void *value);

/* This process's agent number (index in AGENTS). [rt-safe] after DB_init; before it [non-rt]:
 * $AGENT (name or number) resolved against the default config. -1 if that does not resolve. */
int Whoami(void);

/* [non-rt] CAMBADA's comm entry point: store a team-mate's item received from the network, whose
 * age at the sender was `life` ms. `size` must equal the item's size. Returns 0 or -1. */
int DB_comm_put(int agent, int id, int size, const void *value, int life);

/* [rt-safe] The message of the last failed DB_init / DB_comm_put (empty if none). */
const char *DB_error(void);

#ifdef __cplusplus
}
#endif

#endif /* REFLEX_RTDB_H */
