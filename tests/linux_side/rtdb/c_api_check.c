/* Compiled as C11: proves rtdb.h and reflex_items.h are plain C, and exercises the CAMBADA API the
 * way CAMBADA agent code does. Returns 0 or the number of the failed step. */
#include <string.h>

#include "reflex_items.h"
#include "rtdb.h"

int reflex_c_round_trip(int ball_id, int lines_id, int mate, int base, int base_item);

int reflex_c_round_trip(int ball_id, int lines_id, int mate, int base, int base_item) {
  ReflexBall b, out;
  ReflexFieldLines lines;
  int age;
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
  if (DB_get(Whoami(), ball_id, &out) != -1) return 3; /* never written */
  if (DB_put(ball_id, &b) != 0) return 4;
  memset(&out, 0, sizeof out);
  age = DB_get(Whoami(), ball_id, &out);
  if (age < 0) return 5;
  if (memcmp(&b, &out, sizeof b) != 0) return 6;
  memset(&lines, 0, sizeof lines);
  lines.count = 2;
  if (DB_put(lines_id, &lines) != 0) return 7;
  if (DB_get(mate, lines_id, &lines) != -1) return 8;  /* a team-mate's local item */
  if (DB_get(42, ball_id, &out) != -1) return 9;       /* unknown agent */
  if (DB_put(4242, &b) != 0 - 1) return 10;            /* unknown item */
  if (DB_comm_put(mate, ball_id, (int)sizeof b, &b, 40) != 0) return 11;
  age = DB_get(mate, ball_id, &out);
  if (age < 40) return 12;                             /* at least the age at the sender */
  if (DB_comm_put(mate, ball_id, 3, &b, 0) != -1) return 13;  /* wrong size */
  if (strlen(DB_error()) == 0) return 14;
  if (DB_get(base, base_item, &state) != -1) return 15;
  DB_free();
  if (DB_get(Whoami(), ball_id, &out) != -1) return 16; /* after DB_free */
  if (Whoami() != self) return 17; /* from $AGENT and the config, without DB_init */
  return 0;
}
