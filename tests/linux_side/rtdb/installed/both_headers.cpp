// C++ code that includes a team's own RTDB declarations and reflex's headers: it compiles only if
// reflex declares every call with CAMBADA's exact prototype.
#include "own_headers.h"
#include "rtdb.h"
#include "rtdb_comm.h"
#include "rtdb_sim.h"

int main() {
  char buf[8] = {0};
  return (DB_put(0, buf) == -1 && DB_get(SELF, 0, buf) == -1 && DB_comm_put(1, 0, 8, buf, 0) == -1) ? 0 : 1;
}
