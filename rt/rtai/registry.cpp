// RTAI names: nam2num/num2nam, rt_get_adr/rt_get_name over the registry, and reflex's namespace
// helpers. A lookup first frees a holder of the name that is dead (RTAI frees the objects of a
// terminated process), so a restarted program finds its names free.
#include <sys/mman.h>

#include <cstring>
#include <string>

#include "rt/rtai/core.hpp"
#include "rt/rtai/include/rtai_lxrt.h"
#include "shared/shm_region.hpp"

using namespace reflex;
using namespace reflex::rtai;

extern "C" {

const char* reflex_rtai_namespace(void) {
  registry();
  return namespace_name().c_str();
}

int reflex_rtai_unlink(void) {
  Registry* r = registry();
  const std::string ns = namespace_name();
  if (r) {
    for (std::uint32_t i = 0; i < r->lim.shm; ++i) {
      if (r->shm[i].state.load() == 1) {
        const std::string n = "/" + ns + ".shm." + std::to_string(r->shm[i].name);
        ::shm_unlink(n.c_str());
      }
    }
  }
  return reflex::shm::Region::unlink(ns) ? 0 : -1;
}

unsigned long nam2num(const char* name) {
  unsigned long v = 0;
  int i = 0;
  for (; i < 6 && name[i]; ++i) {
    const unsigned char c = static_cast<unsigned char>(name[i]);
    unsigned long d;
    if (c >= 'a' && c <= 'z') d = 10ul + (c - 'a');
    else if (c >= 'A' && c <= 'Z') d = 10ul + (c - 'A');
    else if (c >= '0' && c <= '9') d = c - '0';
    else if (c == '_') d = 36;
    else if (c == '@') d = 37;
    else if (c == '.') d = 38;
    else d = 39;
    v = v * 40 + d;
  }
  return i > 0 ? v + 2 : 0xFFFFFFFFul;
}

void num2nam(unsigned long num, char* name) {
  if (num >= MAX_NAM2NUM || num < 2) {
    std::memcpy(name, "|null|", 7);
    return;
  }
  static const char digits[] = "0123456789ABCDEFGHIJKLMNOPQRSTUVWXYZ_@.$";
  char tmp[6];
  int n = 0;
  num -= 2;
  while (num && n < 6) {
    tmp[n++] = digits[num % 40];
    num /= 40;
  }
  for (int k = 0; k < n; ++k) name[k] = tmp[n - 1 - k];
  name[n] = 0;
}

void* rt_get_adr(unsigned long name) {
  Registry* r = registry();
  if (!r) return nullptr;
  free_dead_holder(*r, name);
  void* found = nullptr;
  bool is_shm = false;
  r->h->registry_lock.lock();
  for (std::uint32_t i = 0; i < r->lim.tasks && !found; ++i)
    if (r->tasks[i].state.load() == 1 && r->tasks[i].name == name && !task_dead(r->tasks[i])) found = &r->tasks[i];
  for (std::uint32_t i = 0; i < r->lim.sems && !found; ++i)
    if (r->sems[i].state.load() == 1 && r->sems[i].name == name) found = &r->sems[i];
  for (std::uint32_t i = 0; i < r->lim.mbx && !found; ++i)
    if (r->mbx[i].state.load() == 1 && r->mbx[i].name == name) found = &r->mbx[i];
  for (std::uint32_t i = 0; i < r->lim.shm && !found && !is_shm; ++i)
    is_shm = r->shm[i].state.load() == 1 && r->shm[i].name == name;
  r->h->registry_lock.unlock();
  // shm is mapped per process: the address is this process's mapping (made if needed, and taking
  // no allocation reference: rt_get_adr never needs a matching rt_shm_free).
  if (!found && is_shm) return shm_map_borrowed(name);
  return found;
}

unsigned long rt_get_name(void* adr) {
  Registry* r = registry();
  if (!r) return 0;
  if (!adr) return MAX_NAM2NUM + r->h->anon_names.fetch_add(1);
  if (TaskSlot* t = task_of(adr)) return t->name;
  if (SemObj* s = sem_of(adr)) return s->name;
  if (MbxObj* m = mbx_of(adr)) return m->name;
  return shm_name_of(adr);
}

}  // extern "C"
