// RTAI named shared memory and heaps over POSIX shm. rt_shm_alloc(name, ...) maps the object
// "/<namespace>.shm.<name>" (zero-filled when created; an existing block is returned whatever size
// is asked, as in RTAI). The registry records, per process, the allocations not yet freed; a block
// is removed when no live process holds one. Each process keeps a table of its own mappings, so a
// second alloc returns the same address.
// Heaps (rt_heap_open, the global heap of rt_malloc/rt_named_malloc) are such blocks carrying a
// small first-fit allocator in their first bytes, shared by every process that maps them; written
// here because RTAI's heap is the thing being provided (a process-shared allocator with named blocks
// and offsets, not pointers, inside the block).
#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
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
  int refs = 0;          // this process's rt_shm_alloc calls not yet freed
  bool borrowed = false; // mapped by rt_get_adr (no reference)
};
std::mutex g_maps_mutex;
constexpr int kMaps = 256;
LocalMap g_maps[kMaps];

std::string object_name(unsigned long name) { return "/" + namespace_name() + ".shm." + std::to_string(name); }

void* map_object(unsigned long name, std::size_t size, bool create, void* start) {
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
  void* p = ::mmap(start, size, PROT_READ | PROT_WRITE, MAP_SHARED, fd, 0);
  ::close(fd);
  if (p == MAP_FAILED) {
    std::fprintf(stderr, "reflex-rtai: mmap(%s): %s\n", n.c_str(), std::strerror(errno));
    return nullptr;
  }
  return p;
}

LocalMap* local(unsigned long name) {
  for (auto& m : g_maps)
    if ((m.refs > 0 || m.borrowed) && m.name == name) return &m;
  return nullptr;
}

LocalMap* local_by_addr(const void* adr) {
  for (auto& m : g_maps)
    if ((m.refs > 0 || m.borrowed) && adr >= m.addr && static_cast<const char*>(adr) < static_cast<const char*>(m.addr) + m.size)
      return &m;
  return nullptr;
}

LocalMap* add_local(unsigned long name, void* addr, std::size_t size) {
  for (auto& m : g_maps)
    if (m.refs == 0 && !m.borrowed) {
      m = LocalMap{name, addr, size, 0, false};
      return &m;
    }
  return nullptr;
}

ShmRec* find_rec(Registry& r, unsigned long name) {
  for (std::uint32_t i = 0; i < r.lim.shm; ++i)
    if (r.shm[i].state.load(std::memory_order_relaxed) == 1 && r.shm[i].name == name) return &r.shm[i];
  return nullptr;
}

// This process's allocation count in `s` (registry_lock held); nullptr if the table is full.
ShmRec::User* my_user(ShmRec& s, bool add) {
  const pid_t me = my_pid();
  for (auto& u : s.users)
    if (u.proc.pid == me) return &u;
  if (!add) return nullptr;
  for (auto& u : s.users)
    if (u.proc.pid == 0) {
      u.proc = this_creator();
      u.count = 0;
      return &u;
    }
  return nullptr;
}

// ---- the heap inside a block ----

constexpr std::uint64_t kHeapMagic = 0x5041454849415452ull;  // "RTAIHEAP"
constexpr int kHeapNames = 64;

struct HeapHeader {
  std::uint64_t magic;
  ShmMutex lock;
  std::uint64_t size;  // bytes of the block, header included
  struct Named {
    std::uint64_t name;
    std::uint64_t offset;  // of the payload; 0: entry unused
    std::int64_t refs;
  } named[kHeapNames];
};
struct Chunk {  // precedes every allocation; chunks tile the block after the header
  std::uint64_t size;  // of this chunk, header included
  std::uint64_t used;
};
constexpr std::uint64_t kChunkAlign = 16;
static_assert(sizeof(Chunk) == kChunkAlign);

std::uint64_t first_chunk() { return (sizeof(HeapHeader) + kChunkAlign - 1) & ~(kChunkAlign - 1); }

void heap_init(void* base, std::uint64_t size) {
  auto* h = new (base) HeapHeader{};
  h->lock.init(true);
  h->size = size;
  auto* c = reinterpret_cast<Chunk*>(static_cast<char*>(base) + first_chunk());
  c->size = size - first_chunk();
  c->used = 0;
  __atomic_store_n(&h->magic, kHeapMagic, __ATOMIC_RELEASE);
}

HeapHeader* heap_of(void* base) {
  auto* h = static_cast<HeapHeader*>(base);
  return base && __atomic_load_n(&h->magic, __ATOMIC_ACQUIRE) == kHeapMagic ? h : nullptr;
}

void* heap_alloc(HeapHeader& h, std::uint64_t n) {
  const std::uint64_t need = ((n + kChunkAlign - 1) & ~(kChunkAlign - 1)) + sizeof(Chunk);
  char* base = reinterpret_cast<char*>(&h);
  for (std::uint64_t off = first_chunk(); off + sizeof(Chunk) <= h.size;) {
    auto* c = reinterpret_cast<Chunk*>(base + off);
    if (c->size == 0) break;  // damaged: stop rather than loop
    if (!c->used) {  // merge the free chunks that follow
      for (std::uint64_t nx = off + c->size; nx + sizeof(Chunk) <= h.size;) {
        auto* d = reinterpret_cast<Chunk*>(base + nx);
        if (d->used || d->size == 0) break;
        c->size += d->size;
        nx = off + c->size;
      }
      if (c->size >= need) {
        if (c->size - need >= 2 * sizeof(Chunk)) {
          auto* rest = reinterpret_cast<Chunk*>(base + off + need);
          rest->size = c->size - need;
          rest->used = 0;
          c->size = need;
        }
        c->used = 1;
        return base + off + sizeof(Chunk);
      }
    }
    off += c->size;
  }
  return nullptr;
}

void heap_free(HeapHeader& h, void* p) {
  char* base = reinterpret_cast<char*>(&h);
  if (!p || static_cast<char*>(p) < base + first_chunk() + sizeof(Chunk) || static_cast<char*>(p) >= base + h.size) return;
  reinterpret_cast<Chunk*>(static_cast<char*>(p) - sizeof(Chunk))->used = 0;
}

HeapHeader* heap_containing(const void* p, char** base_out) {
  std::lock_guard<std::mutex> g(g_maps_mutex);
  LocalMap* m = local_by_addr(p);
  if (!m) return nullptr;
  *base_out = static_cast<char*>(m->addr);
  return heap_of(m->addr);
}

void* g_current_heap = nullptr;  // the heap rt_heap_open gave last (RTAI: the task's heap)

}  // namespace

void block_heap_init(void* base, std::uint64_t size) noexcept { heap_init(base, size); }

void* block_heap_alloc(void* base, std::uint64_t n) noexcept {
  HeapHeader* h = heap_of(base);
  if (!h) return nullptr;
  h->lock.lock();
  void* p = heap_alloc(*h, n);
  h->lock.unlock();
  return p;
}

void block_heap_free(void* base, void* p) noexcept {
  HeapHeader* h = heap_of(base);
  if (!h) return;
  h->lock.lock();
  heap_free(*h, p);
  h->lock.unlock();
}

void* shm_map_borrowed(unsigned long name) noexcept {
  Registry* r = registry();
  if (!r) return nullptr;
  std::lock_guard<std::mutex> g(g_maps_mutex);
  if (LocalMap* m = local(name)) return m->addr;
  r->h->registry_lock.lock();
  ShmRec* rec = find_rec(*r, name);
  const std::size_t size = rec ? rec->size : 0;
  r->h->registry_lock.unlock();
  if (size == 0) return nullptr;
  void* p = map_object(name, size, false, nullptr);
  LocalMap* m = p ? add_local(name, p, size) : nullptr;
  if (!m) {
    if (p) ::munmap(p, size);
    return nullptr;
  }
  m->borrowed = true;
  return p;
}

unsigned long shm_name_of(const void* adr) noexcept {
  std::lock_guard<std::mutex> g(g_maps_mutex);
  LocalMap* m = local_by_addr(adr);
  return m ? m->name : 0;
}

void shm_delete_record(Registry& /*r*/, ShmRec& s) noexcept {
  // Named into a stack buffer: the reaper (in blocked real-time waiters) calls this, and must not allocate.
  char n[256];
  std::snprintf(n, sizeof n, "/%s.shm.%llu", namespace_name().c_str(), static_cast<unsigned long long>(s.name));
  ::shm_unlink(n);
  for (auto& u : s.users) u = ShmRec::User{};
  s.name = 0;
  s.state.store(0, std::memory_order_release);
}

}  // namespace reflex::rtai

using namespace reflex::rtai;

namespace {

void* shm_alloc(void* start, unsigned long name, int size, bool heap) {
  Registry* r = registry();
  if (!r || name == 0) return nullptr;
  free_dead_holder(*r, name);
  std::lock_guard<std::mutex> g(g_maps_mutex);
  r->h->registry_lock.lock();
  ShmRec* rec = find_rec(*r, name);
  bool created = false;
  if (!rec && size > 0 && !name_in_use(*r, name)) {  // one namespace across kinds
    for (std::uint32_t i = 0; i < r->lim.shm && !rec; ++i) {
      ShmRec& s = r->shm[i];
      if (s.state.load(std::memory_order_relaxed) != 0) continue;
      rec = &s;
      rec->name = name;
      rec->size = static_cast<std::uint64_t>(size);
      rec->heap = heap ? 1 : 0;
      for (auto& u : rec->users) u = ShmRec::User{};
      created = true;
    }
    if (!rec) warn_once("shm-full", "rt_shm_alloc: every shm record is in use (REFLEX_RTAI_MAX_SHM raises the limit)");
  }
  void* p = nullptr;
  ShmRec::User* u = rec ? my_user(*rec, true) : nullptr;
  if (rec && u) {
    if (LocalMap* m = local(name)) {
      ++m->refs;
      p = m->addr;
    } else if ((p = map_object(name, rec->size, created, start))) {
      if (LocalMap* nm = add_local(name, p, rec->size)) {
        nm->refs = 1;
      } else {
        ::munmap(p, rec->size);
        p = nullptr;
      }
    }
    if (p) {
      ++u->count;
      if (created && heap) heap_init(p, rec->size);
      if (created) rec->state.store(1, std::memory_order_release);
    } else if (u->count == 0) {
      *u = ShmRec::User{};
    }
  }
  if (created && !p && rec) rec->name = 0;
  r->h->registry_lock.unlock();
  return p;
}

constexpr int kGlobalHeapDefault = 1 << 20;

void* global_heap() {
  static void* g = nullptr;
  if (!g) {
    const char* e = std::getenv("REFLEX_RTAI_GLOBAL_HEAP");
    const long sz = e ? std::strtol(e, nullptr, 0) : kGlobalHeapDefault;
    g = shm_alloc(nullptr, GLOBAL_HEAP_ID, sz > 4096 ? static_cast<int>(sz) : kGlobalHeapDefault, true);
  }
  return g;
}

// RTAI: the first call allocates (zero-filled), later calls with the name share it; size 0 only finds.
void* named_alloc(void* heap_base, unsigned long name, int size) {
  HeapHeader* h = heap_of(heap_base);
  if (!h) return nullptr;
  char* base = static_cast<char*>(heap_base);
  h->lock.lock();
  void* p = nullptr;
  for (auto& n : h->named)
    if (n.offset && n.name == name) {
      ++n.refs;
      p = base + n.offset;
    }
  if (!p && size > 0) {
    for (auto& n : h->named) {
      if (n.offset) continue;
      if ((p = heap_alloc(*h, static_cast<std::uint64_t>(size)))) {
        std::memset(p, 0, static_cast<std::size_t>(size));
        n = HeapHeader::Named{name, static_cast<std::uint64_t>(static_cast<char*>(p) - base), 1};
      }
      break;
    }
  }
  h->lock.unlock();
  return p;
}

void named_free(void* adr) {
  char* base = nullptr;
  HeapHeader* h = heap_containing(adr, &base);
  if (!h) return;
  h->lock.lock();
  for (auto& n : h->named)
    if (n.offset && base + n.offset == adr && --n.refs <= 0) {
      heap_free(*h, adr);
      n = HeapHeader::Named{};
    }
  h->lock.unlock();
}

}  // namespace

extern "C" {

void* _rt_shm_alloc(void* start, unsigned long name, int size, int /*suprt*/, int isheap) {
  void* p = shm_alloc(start, name, size, isheap != 0);
  if (p && isheap) g_current_heap = p;
  return p;
}

void* rt_shm_alloc(unsigned long name, int size, int suprt) { return _rt_shm_alloc(nullptr, name, size, suprt, 0); }
void* rt_heap_open(unsigned long name, int size, int suprt) {
  if (name == GLOBAL_HEAP_ID) return global_heap();  // RTAI: opening the global heap leaves the task's heap
  return _rt_shm_alloc(nullptr, name, size, suprt, 1);
}

int rt_shm_free(unsigned long name) {
  Registry* r = registry();
  if (!r) return 0;
  std::lock_guard<std::mutex> g(g_maps_mutex);
  LocalMap* m = local(name);
  if (!m || m->refs == 0) {  // RTAI's user-space rt_shm_free is also given the mapped address
    m = local_by_addr(reinterpret_cast<const void*>(name));
    if (!m || m->refs == 0) return 0;
    name = m->name;
  }
  const int size = static_cast<int>(m->size);
  if (--m->refs == 0 && !m->borrowed) {
    if (m->addr == g_current_heap) g_current_heap = nullptr;
    ::munmap(m->addr, m->size);
    *m = LocalMap{};
  }
  r->h->registry_lock.lock();
  if (ShmRec* s = find_rec(*r, name)) {
    if (ShmRec::User* u = my_user(*s, false); u && --u->count <= 0) *u = ShmRec::User{};
    bool any = false;
    for (auto& u : s->users) any = any || u.proc.pid != 0;
    if (!any) shm_delete_record(*r, *s);
  }
  r->h->registry_lock.unlock();
  return size;
}

void* rt_halloc(int size) {
  void* base = g_current_heap ? g_current_heap : global_heap();
  HeapHeader* h = heap_of(base);
  if (!h || size <= 0) return nullptr;
  h->lock.lock();
  void* p = heap_alloc(*h, static_cast<std::uint64_t>(size));
  h->lock.unlock();
  return p;
}

void rt_hfree(void* addr) {
  char* base = nullptr;
  HeapHeader* h = heap_containing(addr, &base);
  if (!h) return;
  h->lock.lock();
  heap_free(*h, addr);
  h->lock.unlock();
}

void* rt_named_halloc(unsigned long name, int size) {
  return named_alloc(g_current_heap ? g_current_heap : global_heap(), name, size);
}
void rt_named_hfree(void* addr) { named_free(addr); }

void* rt_malloc(int size) {
  HeapHeader* h = heap_of(global_heap());
  if (!h || size <= 0) return nullptr;
  h->lock.lock();
  void* p = heap_alloc(*h, static_cast<std::uint64_t>(size));
  h->lock.unlock();
  return p;
}

void rt_free(void* addr) { rt_hfree(addr); }
void* rt_named_malloc(unsigned long name, int size) { return named_alloc(global_heap(), name, size); }
void rt_named_free(void* addr) { named_free(addr); }

}  // extern "C"
