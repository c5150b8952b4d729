/* A team's own copy of the RTDB declarations, the way CAMBADA's src/libs/rtdb/rtdb_api.h and
 * rtdb_comm.h declare them (written here from CAMBADA's documented prototypes). */
#ifndef TEAM_OWN_RTDB_DECLS_H
#define TEAM_OWN_RTDB_DECLS_H
#ifdef __cplusplus
extern "C" {
#endif
int DB_init(void);
void DB_free(void);
int DB_put(int _id, void *_value);
int DB_get(int _from_agent, int _id, void *_value);
int Whoami(void);
int DB_put_in(int _agent, int _to_agent, int _id, void *_value, int life);
int DB_comm_put(int _agent, int _id, int _size, void *_value, int life);
#ifdef __cplusplus
}
#endif
#endif
