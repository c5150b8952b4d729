/* The CAMBADA process manager (pman.h) over reflex: the paper's process manager as CAMBADA's C
 * API, with CAMBADA's constants, data types, globals and exact prototypes, so PMAN masters and
 * slaves written for CAMBADA build against libreflex_pman unchanged. Same include guard as
 * CAMBADA's. The process table lives in POSIX shared memory named after the key
 * (reflex.pman.0x<key>); a master creates it (PMAN_NEW), slaves attach (PMAN_ATTACH) and register
 * their pid under their name (PMAN_attach). The master's PMAN_tick() activates every attached
 * process whose period/phase falls on the tick — reflex's one release rule,
 * (tick - phase) % period == 0 from tick >= phase — and whose predecessors have finished, by
 * sending it PMAN_ACTIVATE_SIG; the process calls PMAN_epilogue() when its instance is done.
 * Deadlines (microseconds after the release) are checked; misses count in PROC_ndm. Table
 * operations are serialised by a process-shared robust mutex in the table (CAMBADA: a System V
 * semaphore); they are not async-signal-safe against each other in one process. */
#ifndef PMAN_H_INCLUDED
#define PMAN_H_INCLUDED

#include <signal.h>    /* PMAN_ACTIVATE_SIG */
#include <sys/ipc.h>   /* key_t, also in strict ISO C modes */
#include <sys/time.h>
#include <sys/types.h>

#define PMAN_ACTIVATE_SIG SIGCONT /* signal that activates a process */

#define PMAN_ATTACH 1 /* PMAN_init: attach to an existing process table */
#define PMAN_NEW 0    /* PMAN_init: create a new process table (the master) */

#define PMAN_CLFREE 0  /* PMAN_close, master: SIGINT every registered process, remove the table */
#define PMAN_CLLEAVE 1 /* PMAN_close, client: detach from the table only */

#define PMAN_UPD_IMEDIATE 0x01  /* QoS / timing update now */
#define PMAN_UPD_ONNEXTACT 0x02 /* QoS / timing update at the process's next activation */

#define PMAN_UPD_PERIOD 0x04   /* PMAN_msgupd: update the period */
#define PMAN_UPD_PHASE 0x08    /* PMAN_msgupd: update the initial phase */
#define PMAN_UPD_DEADLINE 0x10 /* PMAN_msgupd: update the deadline */

#define PROC_TABLE_SIZE 20 /* processes per table */
#define PNAME_LEN 32       /* longest process name */

#define PMAN_NOPID 0    /* no process attached */
#define PMAN_NOINDEX -1 /* no table index */

#define PMAN_MAX_PRED 5 /* predecessors per process */
#define PMAN_MAX_SUCC 5 /* successors per process */

#define PMAN_NOPENDACT 0 /* no pending activation */
#define PMAN_PENDACT 1   /* pending activation */

/* Process status */
#define PROC_S_EMPTY 0 /* entry not filled */
#define PROC_S_ACTIV 1 /* due on this tick, not yet released */
#define PROC_S_READY 2 /* released (activation signal sent), running its instance */
#define PROC_S_IDLE 3  /* waiting for its next activation */
#define PROC_S_PEND 4  /* due, waiting for its predecessors */

/* Trace of releases and epilogues (reflex also records 'D' deadline misses and 'U' timing
 * updates) */
#define PMAN_TRACE
#define PMAN_TRACE_SIZE 10000

#ifdef PMAN_TRACE
typedef struct {
  int pindex;           /* process index in the table */
  int etype;            /* 'R' release, 'E' epilogue, 'D' deadline miss, 'U' timing update */
  struct timeval etime; /* wall-clock time of the event */
} PROC_TRACE_DATA;
#endif

typedef struct {
  char PROC_name[PNAME_LEN + 1]; /* name ("" = free entry) */
  pid_t PROC_id;                 /* attached pid, PMAN_NOPID if none */

  int PROC_period;   /* ticks */
  int PROC_phase;    /* ticks */
  int PROC_deadline; /* microseconds after the release */

  char PROC_pred_name[PMAN_MAX_PRED][PNAME_LEN + 1]; /* predecessors' names */
  int PROC_succ_index[PMAN_MAX_SUCC];                /* successors' table indices */
  unsigned long PROC_pred_mask;                      /* bit i: index i is a predecessor */
  unsigned long PROC_pred_met;                       /* bit i: index i finished since our release */

  int PROC_qosdata;     /* offset of this process's QoS data from the table's start */
  char PROC_qosupdflag; /* QoS update pending for the next activation */

  struct timeval PROC_last_start;  /* last release */
  struct timeval PROC_last_finish; /* last epilogue */

  int PROC_status; /* PROC_S_* */

  unsigned int PROC_nact; /* activations */
  unsigned int PROC_ndm;  /* deadline misses */
} PROC_TYPE;

typedef struct {
  int nprocs;           /* registered processes */
  int ticks;            /* PMAN_tick count */
  int (*QoSupd)();      /* the master's QoS function (valid in the master's process only) */
  int (*DdlnExcpt)();   /* unused */
  PROC_TYPE proc[PROC_TABLE_SIZE];
#ifdef PMAN_TRACE
  int evt_lastindex;
  int evt_firstindex;
  PROC_TRACE_DATA evt_trace[PMAN_TRACE_SIZE];
#endif
} PROC_TABLE_TYPE;

/* The current table and its ids (several tables per process: pman_save_ids / pman_switch_id). */
extern int pman_sem_id;
extern int pman_shmem_id;
extern PROC_TABLE_TYPE *p_table;

#define MAX_MASTER_INSTANCE 40

extern int pamn_sem_id_LUT[MAX_MASTER_INSTANCE];
extern int pamn_shmem_id_LUT[MAX_MASTER_INSTANCE];
extern PROC_TABLE_TYPE *pman_p_table_LUT[MAX_MASTER_INSTANCE];

#ifdef __cplusplus
#define PMAN_INLINE_ inline
#else
#define PMAN_INLINE_ static inline
#endif

/* Remember the current table as number `_master`. */
PMAN_INLINE_ void pman_save_ids(int _master) {
  if (_master < 0 || _master >= MAX_MASTER_INSTANCE) return;
  pamn_sem_id_LUT[_master] = pman_sem_id;
  pamn_shmem_id_LUT[_master] = pman_shmem_id;
  pman_p_table_LUT[_master] = p_table;
}

/* Make table number `_master` the current one. */
PMAN_INLINE_ void pman_switch_id(int _master) {
  if (_master < 0 || _master >= MAX_MASTER_INSTANCE) return;
  pman_sem_id = pamn_sem_id_LUT[_master];
  pman_shmem_id = pamn_shmem_id_LUT[_master];
  p_table = pman_p_table_LUT[_master];
}

#ifdef __cplusplus
extern "C" {
#endif

/* [init-only] Create (PMAN_NEW) or attach to (PMAN_ATTACH) the table of keys shmem_pman_key +
 * 2 * $AGENT (sem_pman_key likewise). QoSfun: int f(int pindex), called in the master when a
 * process's QoS is updated (e.g. linux_sched_fifo); QoSdata_sz: bytes of QoS data per process.
 * PMAN_NEW also makes the caller SCHED_FIFO at the highest priority.
 * Returns 0; -1 no table (ATTACH), or it could not be created / is owned by a running master, or
 * $AGENT is not a number; -3 the priority could not be set (the table is usable); -4 QoSdata_sz
 * too large (reflex: at most 256 bytes per process). */
int PMAN_init(key_t shmem_pman_key, key_t sem_pman_key, void *QoSfun, int QoSdata_sz, int create_flags);
/* [init-only] The same with the keys as given. */
int PMAN_init2(key_t shmem_pman_key, key_t sem_pman_key, void *QoSfun, int QoSdata_sz, int create_flags);

/* [init-only] PMAN_CLFREE (master): SIGINT to every attached process, remove the table.
 * PMAN_CLLEAVE: detach only. Returns 0; -1 no current table; -4 invalid flag. */
int PMAN_close(int close_flags);

/* Send the activation signal to every due process whose predecessors have finished. Returns 0 or
 * -1 (no current table). */
int PMAN_release(void);

/* Add process `p_name` (period and phase in ticks, deadline in us; QoS data copied). Returns 0; -1
 * no table; -2 table full; -3 name already there; reflex also -5 p_QoSdata_sz larger than the
 * table's QoSdata_sz, -6 period < 1, phase < 0, deadline < 1 or a name longer than PNAME_LEN. */
int PMAN_procadd(char *p_name, int p_id, int p_period, int p_phase, int p_deadline, void *p_QoSdata, int p_QoSdata_sz);

/* Remove `p_name` (SIGINT to it if attached). Returns 0, -1 no table, -2 not found. */
int PMAN_procdel(char *p_name);

/* Register `p_id` as the process named `p_name` (its QoS is applied at its next activation).
 * Returns 0, -1 no table, -2 not found. */
int PMAN_attach(char *p_name, pid_t p_id);

/* Unregister the pid of `p_name`. Returns 0, -1 no table, -2 not found. */
int PMAN_deattach(char *p_name);

/* `p_name_succ` is released only after `p_name_pred` finished an instance. Returns 0; -1 no table;
 * -2 predecessor not found; -3 successor not found; -4 too many predecessors / successors;
 * reflex also -5 the constraint would close a cycle (nothing would ever be released). */
int PMAN_prec_add(char *p_name_pred, char *p_name_succ);

/* Copy new QoS data for `p_name` and have the master's QoS function apply it: PMAN_UPD_IMEDIATE
 * (in the master's process: now; elsewhere: at the master's next tick) or PMAN_UPD_ONNEXTACT.
 * Returns 0, -1 no table, -2 not found, -3 invalid when_flag; reflex also -5 QoSdata_sz too large. */
int PMAN_QoSupd(char *p_name, void *QoSdata, int QoSdata_sz, char when_flag);

/* Change period / phase / deadline of `p_name` (which_flag: PMAN_UPD_PERIOD | PMAN_UPD_PHASE |
 * PMAN_UPD_DEADLINE, plus PMAN_UPD_ONNEXTACT to apply them at its next activation; default and
 * PMAN_UPD_IMEDIATE: now). Counted and traced ('U'). Returns 0, -1 no table, -2 not found, -3 no
 * attribute flag, both when flags, or a value out of range (period < 1, phase < 0, deadline < 1). */
int PMAN_msgupd(char *p_name, int p_period, int p_phase, int p_deadline, char which_flag);

/* The process `p_name` finished its instance: releases its successors. Returns 0, -1 no table, -2
 * not found. */
int PMAN_epilogue(char *p_name);

/* Copy the next used table entry into *pdata (reset_flag: from the start). Returns 0; 1 end of
 * table; -1 no table; -2 pdata NULL. */
int PMAN_query(PROC_TYPE *pdata, int reset_flag);

/* Print the table / the precedences to stdout. Returns 0 or -1 (no table). */
int PMAN_print(void);
int PMAN_print_prec(void);

#ifdef PMAN_TRACE
/* Write the trace to <unix time>-trace.txt in the working directory and empty it. Returns 0; -1 no
 * table; -2 no events. */
int PMAN_trace_save(void);
#endif

/* The master's tick: activates the due processes (see the top). Returns 0 or -1 (no table). */
int PMAN_tick(void);

/* QoS function for PMAN_init: make process `pindex` SCHED_FIFO at the priority (an int) in its QoS
 * data. Returns 0, -1 no such attached process, -3 sched_setscheduler failed. */
int linux_sched_fifo(int pindex);

#ifdef __cplusplus
}
#endif

#endif /* PMAN_H_INCLUDED */
