// Internal to linux_side/pman: the table operations pman.cpp's C API and host.cpp's HostTable
// share (one implementation of the lock, the release of one process, the trace, the layout init).
#pragma once

#include <pthread.h>
#include <sys/time.h>

#include <cstdint>

#include "linux_side/pman/include/pman.h"
#include "linux_side/pman/pman_layout.hpp"

namespace reflex::pman::detail {

/// Holds a table's lock (robust, process-shared): a holder that died leaves it recoverable.
class Guard {
 public:
  explicit Guard(PROC_TABLE_TYPE* t) noexcept;
  ~Guard();
  Guard(const Guard&) = delete;
  Guard& operator=(const Guard&) = delete;

 private:
  pthread_mutex_t* m_;
};

TableExt& ext(PROC_TABLE_TYPE* t) noexcept;
/// Index of the entry named `name`, -1.
int find(PROC_TABLE_TYPE* t, const char* name) noexcept;
bool used(const PROC_TYPE& p) noexcept;
timeval wall_now() noexcept;
std::int64_t mono_ns() noexcept;
/// A trace event in CAMBADA's ring (the oldest dropped and counted when full).
void trace(PROC_TABLE_TYPE* t, int pindex, char type, const timeval& when) noexcept;
/// Lay out a new table in place (zeroed, lock initialised, magic last).
void init_table(PROC_TABLE_TYPE* t, key_t shm_key, key_t sem_key, void* qosfun, int qos_size);
/// With the lock held: release due entry i (SIGCONT) if its predecessors finished. False when its
/// process no longer exists.
bool release_one(PROC_TABLE_TYPE* t, int i) noexcept;

}  // namespace reflex::pman::detail
