/* Compiled as C11: proves the CAMBADA headers (rtdb.h, rtdb_api.h, rtdb_comm.h, rtdb_sim.h,
 * rtdbdefs.h) and reflex_items.h are plain C, and exercises the API the way CAMBADA's agent and
 * comm code do (return values as CAMBADA's: sizes from the writes, ages from the reads). Returns 0
 * or the number of the failed step. */
#include <string.h>

#include "reflex_items.h"
#include "rtdb.h"

int reflex_c_round_trip(int ball_id, int lines_id, int mate, int base, int base_item);

int reflex_c_round_trip(int ball_id, int lines_id, int mate, int base, int base_item) {
  ReflexBall b, out;
  ReflexFieldLines lines;
  RTDBconf_var rec[MAX_RECS];
  int age, n, i, found = 0;
  int state = 0;
  const int self = Whoami();
  if (self < 0) return 18;
  if (DB_init() != 0) return 1;
  if (Whoami() != self) return 19;
  if (DB_init() != 0) return 2; /* idempotent */
  memset(&b, 0, sizeof b);
  b.frame_seq = 99;
  b.found = 1;
  b.radius_px = 7.5f;
  memset(&out, 0x77, sizeof out);
  if (DB_get(Whoami(), ball_id, &out) != -1) return 3; /* never written */
  if (out.frame_seq != 0 || out.found != 0) return 20; /* ... and zeroed, like CAMBADA's fresh memory */
  if (DB_put(ball_id, &b) != (int)sizeof b) return 4;  /* CAMBADA's DB_put returns the item's size */
  memset(&out, 0, sizeof out);
  age = DB_get(SELF, ball_id, &out);
  if (age < 0) return 5;
  if (memcmp(&b, &out, sizeof b) != 0) return 6;
  memset(&lines, 0, sizeof lines);
  lines.count = 2;
  if (DB_put(lines_id, &lines) != (int)sizeof lines) return 7;
  if (DB_get(mate, lines_id, &lines) != -1) return 8;  /* a team-mate's local item */
  if (DB_get(42, ball_id, &out) != -1) return 9;       /* unknown agent */
  if (DB_put(4242, &b) != -1) return 10;               /* unknown item */
  if (DB_comm_put(mate, ball_id, (int)sizeof b, &b, 40) != (int)sizeof b) return 11;
  age = DB_get(mate, ball_id, &out);
  if (age < 40) return 12;                             /* at least the age at the sender */
  if (DB_comm_put(mate, ball_id, 3, &b, 0) != -1) return 13;  /* wrong size */
  if (strlen(DB_error()) == 0) return 14;
  if (DB_comm_put(SELF, ball_id, (int)sizeof b, &b, 0) != -1) return 21;   /* never the own agent */
  if (DB_comm_put(self, ball_id, (int)sizeof b, &b, 0) != -1) return 22;
  if (DB_comm_put(mate, lines_id, (int)sizeof lines, &lines, 0) != -1) return 23; /* nor local items */
  if (DB_get(base, base_item, &state) != -1) return 15;
  n = DB_comm_ini(rec);                                /* the own shared items, for the comm process */
  if (n < 1) return 24;
  for (i = 0; i < n; ++i)
    if (rec[i].id == ball_id && rec[i].size == (int)sizeof b) found = 1;
  if (!found) return 25;
  if (DB_put_in(self, SELF, ball_id, &b, 100) != (int)sizeof b) return 26;  /* own RTDB, aged */
  if (DB_get_from(self, SELF, ball_id, &out) < 100) return 27;
  if (DB_put_in(self, mate, ball_id, &b, 0) != (int)sizeof b) return 28;    /* any area */
  if (DB_put_in(MAX_AGENTS * 2, SELF, ball_id, &b, 0) != -1) return 29;     /* no such RTDB */
  DB_free();
  if (DB_get(Whoami(), ball_id, &out) != -1) return 16; /* after DB_free */
  if (DB_put(ball_id, &b) != -1) return 30;
  if (Whoami() != self) return 17; /* from $AGENT and the config, without DB_init */
  return 0;
}
