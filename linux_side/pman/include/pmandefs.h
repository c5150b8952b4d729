/* CAMBADA's PMAN keys (pmandefs.h): one process table per camera. PMAN_init adds 2 * $AGENT, so
 * each robot of a simulated team has its own. Same include guard as CAMBADA's. */
#ifndef CAMDEFS_H_INCLUDED
#define CAMDEFS_H_INCLUDED

#define SHMEM_FCAM_PMAN_KEY 0x9010 /* process table, front camera */
#define SHMEM_OCAM_PMAN_KEY 0x9011 /* process table, omnidirectional camera */
#define SEM_FCAM_PMAN_KEY 0x9010   /* its lock, front camera */
#define SEM_OCAM_PMAN_KEY 0x9011   /* its lock, omnidirectional camera */

#endif
