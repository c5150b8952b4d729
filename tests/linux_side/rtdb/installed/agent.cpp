// A team program written against CAMBADA's RTDB API: item ids from the generated rtdb_user.h
// (through rtdb.h), C++ struct items, DB_put returning the size, DB_get(SELF, ...) and of a team
// mate's shared item. Started from bin/, it finds ../config/rtdb.ini as CAMBADA's programs do.
#include <cstdio>
#include <cstring>

#include "WorldState.h"
#include "cmd.h"
#include "rtdb.h"

using namespace team;

int main() {
  if (DB_init() == -1) {
    std::fprintf(stderr, "agent: DB_init failed\n");
    return 1;
  }
  Robot r;
  r.number = Whoami();
  r.running = true;
  r.battery[2] = 24.5f;
  r.pos = geom::Vec(1.5, -2.0);
  CMD_Vel v = {0.5f, 0.25f, 0.125f, true};
  const int put = DB_put(ROBOT_WS, (void*)&r);
  if (put != (int)sizeof(Robot) || DB_put(CMD_VEL, (void*)&v) != (int)sizeof(CMD_Vel)) {
    std::fprintf(stderr, "agent: DB_put returned %d, sizeof(Robot) is %zu\n", put, sizeof(Robot));
    return 2;
  }
  Robot back;
  CMD_Vel vb;
  if (DB_get(SELF, ROBOT_WS, &back) < 0 || DB_get(Whoami(), CMD_VEL, &vb) < 0) return 3;
  if (back.number != r.number || !back.running || back.battery[2] != 24.5f || back.pos.y != -2.0 || vb.va != 0.125f) return 4;
  Robot mate;
  const int other = Whoami() == CAMBADA_1 ? CAMBADA_2 : CAMBADA_1;
  if (DB_get(other, ROBOT_WS, &mate) != -1) return 5;  // never written
  int sync = 7;
  if (DB_put(CMD_SYNCIMU, &sync) != (int)sizeof(int)) return 6;
  if (DB_get(BASE_STATION, CMD_SYNCIMU, &sync) != -1) return 7;  // the base station's, never written
  std::printf("agent %d ok %zu %zu %d %d\n", Whoami(), sizeof(Robot), sizeof(CMD_Vel), N_AGENTS, N_ITEMS);
  DB_free();
  return 0;
}
