// RTAI named shared memory (rt_shm_alloc/rt_shm_free) over POSIX shm: the object "/<namespace>.shm.<name>"
// holds the memory; the registry (core.hpp) records its size and how many allocations are live.
// Each process keeps a small table of its own mappings so a second alloc returns the same address.
#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <mutex>
#include <string>

#include "rt/rtai/core.hpp"
#include "rt/rtai/include/rtai_shm.h"

namespace reflex::rtai {
namespace {

struct LocalMap {
  unsigned long name = 0;
  void* addr = nullptr;
  std::size_t size = 0;
  int refs = 0;
};
std::mutex g_maps_mutex;
LocalMap g_maps[kMaxShm];

std::string object_name(unsigned long name) { return "/" + namespace_name() + ".shm." + std::to_string(name); }

void* map_object(unsigned long name, std::size_t size, bool create) {
  const std::string n = object_name(name);
  const int fd = ::shm_open(n.c_str(), O_RDWR | (create ? O_CREAT : 0), 0660);
  if (fd < 0) {
    std::fprintf(stderr, "reflex-rtai: shm_open(%s): %s\n", n.c_str(), std::strerror(errno));
    return nullptr;
  }
  if (create && ::ftruncate(fd, static_cast<off_t>(size)) != 0) {
    std::fprintf(stderr, "reflex-rtai: ftruncate(%s, %zu): %s\n", n.c_str(), size, std::strerror(errno));
    ::close(fd);
    return nullptr;
  }
  void* p = ::mmap(nullptr, size, PROT_READ | PROT_WRITE, MAP_SHARED, fd, 0);
  ::close(fd);
  if (p == MAP_FAILED) {
    std::fprintf(stderr, "reflex-rtai: mmap(%s): %s\n", n.c_str(), std::strerror(errno));
    return nullptr;
  }
  return p;
}

LocalMap* local(unsigned long name) {
  for (auto& m : g_maps)
    if (m.refs > 0 && m.name == name) return &m;
  return nullptr;
}

LocalMap* add_local(unsigned long name, void* addr, std::size_t size) {
  for (auto& m : g_maps)
    if (m.refs == 0) {
      m = LocalMap{name, addr, size, 1};
      return &m;
    }
  return nullptr;
}

}  // namespace

void* shm_map_existing(unsigned long name) noexcept {
  Layout* l = layout();
  if (!l) return nullptr;
  std::lock_guard<std::mutex> g(g_maps_mutex);
  if (LocalMap* m = local(name)) return m->addr;
  std::size_t size = 0;
  l->header.registry_lock.lock();
  for (auto& s : l->shm)
    if (s.state.load() == 1 && s.name == name) {
      size = s.size;
      ++s.users;
    }
  l->header.registry_lock.unlock();
  if (size == 0) return nullptr;
  void* p = map_object(name, size, false);
  if (p && !add_local(name, p, size)) {
    ::munmap(p, size);
    return nullptr;
  }
  return p;
}

unsigned long shm_name_of(const void* adr) noexcept {
  std::lock_guard<std::mutex> g(g_maps_mutex);
  for (auto& m : g_maps)
    if (m.refs > 0 && adr >= m.addr && static_cast<const char*>(adr) < static_cast<const char*>(m.addr) + m.size)
      return m.name;
  return 0;
}

}  // namespace reflex::rtai

using namespace reflex::rtai;

extern "C" {

void* rt_shm_alloc(unsigned long name, int size, int /*suprt*/) {
  Layout* l = layout();
  if (!l || size <= 0) return nullptr;
  std::lock_guard<std::mutex> g(g_maps_mutex);
  l->header.registry_lock.lock();
  ShmRec* rec = nullptr;
  bool created = false;
  if (!name_of_task_sem_or_mbx(*l, name)) {  // one namespace across kinds
    for (auto& s : l->shm)
      if (s.state.load() == 1 && s.name == name) rec = &s;
    if (!rec) {
      for (auto& s : l->shm)
        if (s.state.load() == 0) {
          rec = &s;
          rec->name = name;
          rec->size = static_cast<std::uint64_t>(size);
          rec->users = 0;
          created = true;
          break;
        }
    }
  }
  void* p = nullptr;
  if (rec) {
    if (LocalMap* m = local(name)) {
      ++m->refs;
      p = m->addr;
    } else {
      p = map_object(name, rec->size, created);
      if (p && !add_local(name, p, rec->size)) {
        ::munmap(p, rec->size);
        p = nullptr;
      }
    }
    if (p) {
      ++rec->users;
      if (created) rec->state.store(1, std::memory_order_release);
    }
  }
  l->header.registry_lock.unlock();
  return p;
}

int rt_shm_free(unsigned long name) {
  Layout* l = layout();
  if (!l) return 0;
  std::lock_guard<std::mutex> g(g_maps_mutex);
  LocalMap* m = local(name);
  if (!m) return 0;
  const int size = static_cast<int>(m->size);
  if (--m->refs == 0) ::munmap(m->addr, m->size);
  l->header.registry_lock.lock();
  for (auto& s : l->shm) {
    if (s.state.load() == 1 && s.name == name && --s.users <= 0) {
      ::shm_unlink(object_name(name).c_str());
      s.state.store(0, std::memory_order_release);
    }
  }
  l->header.registry_lock.unlock();
  return size;
}

}  // extern "C"
