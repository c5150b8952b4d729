// Rtdb implementation: slot table from the config, region create-or-open (with the usage lock and
// the reclaim of a crashed run's region), table validation, cell reads and writes.
#include "linux_side/rtdb/rtdb.hpp"

#include <unistd.h>

#include <algorithm>
#include <array>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <thread>

#include "linux_side/rtdb/usage_lock.hpp"
#include "shared/layout.hpp"
#include "shared/rtdb_layout.hpp"
#include "shared/shm_region.hpp"

namespace reflex::rtdb {

namespace L = rtdb_layout;

namespace {

// A reader gives up (busy) after this many attempts in a row, each overlapped by two complete
// writes (possible only with a writer far faster than any real item rate).
constexpr int kMaxReadAttempts = 1000;

struct Entry {
  L::ItemRef item;           // item.header == nullptr: not stored
  std::uint32_t size = 0;
  std::uint32_t flags = 0;
};

struct SlotSpec {
  std::uint32_t agent, item, size, period, flags;
};

std::vector<SlotSpec> plan_slots(const Config& cfg, int self) {
  std::vector<SlotSpec> v;
  for (std::size_t a = 0; a < cfg.agents.size(); ++a) {
    const auto& ag = cfg.agents[a];
    auto add = [&](int id, std::uint32_t flags) {
      const auto& it = cfg.items[static_cast<std::size_t>(id)];
      v.push_back({static_cast<std::uint32_t>(a), static_cast<std::uint32_t>(id), static_cast<std::uint32_t>(it.size),
                   static_cast<std::uint32_t>(it.period_ms), flags});
    };
    for (int id : ag.shared) add(id, L::kShared);
    if (static_cast<int>(a) == self)
      for (int id : ag.local) add(id, L::kLocal);
  }
  return v;
}

std::uint64_t fnv(std::uint64_t h, const void* p, std::size_t n) {
  const auto* b = static_cast<const unsigned char*>(p);
  for (std::size_t i = 0; i < n; ++i) h = (h ^ b[i]) * 1099511628211ull;
  return h;
}

// The layout a region must have: agents, ids, sizes, periods, flags. Item names are left out: a
// program loading CAMBADA's rtdb.ini (no names) and one loading the rtdb.conf share the region.
std::uint64_t config_hash(const Config& cfg, const std::vector<SlotSpec>& slots, int self) {
  std::uint64_t h = 14695981039346656037ull;
  const auto n_items = static_cast<std::uint32_t>(cfg.items.size());
  h = fnv(h, &n_items, sizeof n_items);
  h = fnv(h, &self, sizeof self);
  for (const auto& a : cfg.agents) h = fnv(h, a.name.c_str(), a.name.size() + 1);
  for (const auto& s : slots) h = fnv(h, &s, sizeof s);
  return h;
}

struct Plan {
  std::vector<SlotSpec> slots;
  std::vector<std::uint64_t> cell_offsets;
  std::uint64_t agents_offset = 0, slots_offset = 0, cells_offset = 0, total = 0;
};

Result<Plan> make_plan(const Config& cfg, int self) {
  Plan p;
  for (std::size_t i = 0; i < cfg.items.size(); ++i) {
    const auto& it = cfg.items[i];
    if (!cfg.assigned(static_cast<int>(i))) continue;
    if (it.size_from == SizeFrom::none)
      return fail(Errc::invalid_argument, cfg.file + ":" + std::to_string(it.line) + ": ITEM " + it.name + " has no size");
    if (auto r = check_item_size(it.size, cfg.file + ":" + std::to_string(it.line) + ": ITEM " + it.name); !r)
      return Unexpected<Error>{r.error()};
  }
  p.slots = plan_slots(cfg, self);
  p.agents_offset = sizeof(L::DbHeader);
  p.slots_offset = p.agents_offset + cfg.agents.size() * sizeof(L::AgentRecord);
  p.cells_offset = L::round_up64(p.slots_offset + p.slots.size() * sizeof(L::SlotRecord));
  std::uint64_t off = p.cells_offset;
  for (const auto& s : p.slots) {
    p.cell_offsets.push_back(off);
    off += L::item_bytes(s.size);
  }
  p.total = off;
  if (p.total > L::kMaxRegionBytes)
    return fail(Errc::invalid_argument, cfg.file + ": the items of agent " + cfg.agents[static_cast<std::size_t>(self)].name +
                                            " need " + std::to_string(p.total) + " bytes of shared memory, more than the " +
                                            std::to_string(L::kMaxRegionBytes) + " this build allows");
  return p;
}

TimePoint clock_now() noexcept { return Clock::now(); }

bool all_digits(std::string_view s) {
  return !s.empty() && s.size() < 6 && std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; });
}

std::string agent_list(const Config& cfg) {
  std::string s;
  for (std::size_t i = 0; i < cfg.agents.size(); ++i)
    s += (i ? ", " : "") + std::to_string(i) + "=" + cfg.agents[i].name;
  return s;
}

std::string hint(const std::string& name) { return " (stop its users, or `reflex-rtdb clean " + name + "`)"; }

// Writes the tables of a region this process created; readers wait for `ready`.
void init_tables(void* base, const Config& cfg, const Plan& plan, int self, std::uint64_t hash) {
  auto* h = static_cast<L::DbHeader*>(base);
  h->layout_version = L::kLayoutVersion;
  h->n_agents = static_cast<std::uint32_t>(cfg.agents.size());
  h->n_items = static_cast<std::uint32_t>(cfg.items.size());
  h->n_slots = static_cast<std::uint32_t>(plan.slots.size());
  h->self_agent = static_cast<std::uint32_t>(self);
  h->config_hash = hash;
  h->agents_offset = plan.agents_offset;
  h->slots_offset = plan.slots_offset;
  h->cells_offset = plan.cells_offset;
  h->total_bytes = plan.total;
  for (auto& row : h->index)
    for (auto& v : row) v = L::kNoSlot;
  auto* agents = reinterpret_cast<L::AgentRecord*>(static_cast<std::byte*>(base) + plan.agents_offset);
  auto* slots = reinterpret_cast<L::SlotRecord*>(static_cast<std::byte*>(base) + plan.slots_offset);
  for (std::size_t a = 0; a < cfg.agents.size(); ++a) {
    copy_name(agents[a].name, cfg.agents[a].name);
    agents[a].n_slots = 0;
    agents[a].first_slot = 0;
  }
  for (std::size_t i = 0; i < plan.slots.size(); ++i) {
    const auto& s = plan.slots[i];
    auto& rec = slots[i];
    copy_name(rec.item_name, cfg.items[s.item].name);
    rec.agent = s.agent;
    rec.item = s.item;
    rec.size = s.size;
    rec.period_ms = s.period;
    rec.flags = s.flags;
    rec.cell_offset = plan.cell_offsets[i];
    if (agents[s.agent].n_slots++ == 0) agents[s.agent].first_slot = static_cast<std::uint32_t>(i);
    h->index[s.agent][s.item] = static_cast<std::int32_t>(i);
    L::init_item(static_cast<std::byte*>(base) + rec.cell_offset, s.size);
  }
  // Pairs with the acquire load in other processes: the tables and cells are initialised.
  h->ready.store(1, std::memory_order_release);
}

// Checks an existing region's tables against this process's plan; nothing read from the region is
// used as an index before this passed (a damaged region must not crash its readers).
Result<void> validate_tables(const void* base, const std::string& name, const Config& cfg, const Plan& plan, int self,
                             std::uint64_t hash) {
  const auto* h = static_cast<const L::DbHeader*>(base);
  if (h->self_agent != static_cast<std::uint32_t>(self))
    return fail(Errc::invalid_argument, "RTDB region " + name + " belongs to agent " + std::to_string(h->self_agent) +
                                            ", this process is agent " + std::to_string(self) + " (" +
                                            cfg.agents[static_cast<std::size_t>(self)].name + "); check AGENT and REFLEX_RTDB_NAME");
  if (h->config_hash != hash || h->n_slots != plan.slots.size() || h->total_bytes != plan.total ||
      h->n_agents != cfg.agents.size() || h->n_items != cfg.items.size())
    return fail(Errc::version_mismatch, "RTDB region " + name + " was created from a different item table than " + cfg.file +
                                            " (items, sizes or assignments differ)" + hint(name));
  if (h->agents_offset != plan.agents_offset || h->slots_offset != plan.slots_offset || h->cells_offset != plan.cells_offset)
    return fail(Errc::stale, "RTDB region " + name + " is damaged: its header's table offsets are not this layout's" + hint(name));
  const auto* slots = reinterpret_cast<const L::SlotRecord*>(static_cast<const std::byte*>(base) + plan.slots_offset);
  for (std::size_t i = 0; i < plan.slots.size(); ++i) {
    const auto& s = plan.slots[i];
    const auto& r = slots[i];
    if (r.agent != s.agent || r.item != s.item || r.size != s.size || r.flags != s.flags || r.cell_offset != plan.cell_offsets[i])
      return fail(Errc::stale, "RTDB region " + name + " is damaged: slot " + std::to_string(i) + " says agent " +
                                   std::to_string(r.agent) + " item " + std::to_string(r.item) + " size " + std::to_string(r.size) +
                                   " at offset " + std::to_string(r.cell_offset) + ", expected agent " + std::to_string(s.agent) +
                                   " item " + std::to_string(s.item) + " size " + std::to_string(s.size) + " at " +
                                   std::to_string(plan.cell_offsets[i]) + hint(name));
  }
  return {};
}

}  // namespace

struct Rtdb::Impl {
  shm::Region region;
  UsageLock lock;
  Config cfg;
  int self = -1;
  int n_agents = 0;
  int n_items = 0;
  NowFn now = &clock_now;
  std::int32_t pid = 0;
  bool created = false;
  pid_t reclaimed_from = 0;
  std::array<Entry, L::kMaxAgents * L::kMaxItems> table{};

  Impl(shm::Region r, UsageLock l) : region(std::move(r)), lock(std::move(l)) {}

  const Entry* entry(int agent, int id) const noexcept {
    if (static_cast<unsigned>(agent) >= static_cast<unsigned>(n_agents)) return nullptr;
    if (static_cast<unsigned>(id) >= static_cast<unsigned>(n_items)) return nullptr;
    return &table[static_cast<std::size_t>(agent) * L::kMaxItems + static_cast<std::size_t>(id)];
  }
};

const char* to_string(DbError e) noexcept {
  switch (e) {
    case DbError::unknown_agent: return "unknown agent";
    case DbError::unknown_item: return "unknown item (or not stored for that agent)";
    case DbError::no_data: return "no data yet";
    case DbError::busy: return "busy (concurrent write)";
    case DbError::size_mismatch: return "size mismatch";
    case DbError::own_agent: return "write_remote to the own agent";
  }
  return "?";
}

Result<int> Rtdb::resolve_agent(const Config& cfg, std::string_view agent) {
  std::string a(agent);
  std::string from = "agent";
  if (a.empty()) {
    if (const char* e = std::getenv("AGENT"); e && *e) {
      a = e;
      from = "AGENT";
    }
  }
  if (!a.empty()) {
    if (int i = cfg.agent_index(a); i >= 0) return i;
    if (all_digits(a)) {
      const int n = std::atoi(a.c_str());
      if (n < static_cast<int>(cfg.agents.size())) return n;
    }
    return fail(Errc::not_found, from + "=" + a + " is not an agent of " + cfg.file + " (agents: " + agent_list(cfg) + ")");
  }
  char host[256] = {};
  if (::gethostname(host, sizeof host - 1) == 0)
    if (int i = cfg.agent_index(host); i >= 0) return i;
  if (cfg.agents.size() == 1) return 0;
  return fail(Errc::not_found, "which agent is this? set AGENT=<name or number> (agents of " + cfg.file + ": " +
                                   agent_list(cfg) + ")");
}

std::string Rtdb::default_region_name(const Config& cfg, int agent, std::string_view prefix) {
  std::string p(prefix);
  if (p.empty()) {
    const char* e = std::getenv("REFLEX_RTDB_PREFIX");
    p = (e && *e) ? e : "reflex.rtdb.";
  }
  return p + cfg.agents[static_cast<std::size_t>(agent)].name;
}

Result<Rtdb> Rtdb::open(const OpenOptions& opts) {
  auto path = default_config_path(opts.config_path);
  if (!path) return Unexpected<Error>{path.error()};
  auto cfg = load_config(*path, opts.types ? *opts.types : TypeRegistry::builtin());
  if (!cfg) return Unexpected<Error>{cfg.error()};
  return open(std::move(*cfg), opts);
}

Result<void> Rtdb::remove(std::string_view region_name) { return shm::Region::unlink(region_name); }

RegionUsage Rtdb::usage(std::string_view region_name) {
  RegionUsage u;
  const auto info = shm::Region::inspect(region_name);
  u.exists = info.exists;
  if (!u.exists) return u;
  u.rtdb = info.kind == L::kKind;
  u.creator_pid = info.creator_pid;
  u.creator_alive = !info.stale;
  u.in_use = UsageLock::held_by_others(region_name);
  u.users = UsageLock::users(region_name);
  return u;
}

Result<void> Rtdb::clean(std::string_view region_name, bool force) {
  const auto u = usage(region_name);
  const std::string name(region_name);
  if (!u.exists) return fail(Errc::not_found, "no RTDB region " + name);
  if (!u.rtdb) return fail(Errc::invalid_argument, "shm region " + name + " is not an RTDB region");
  if (!force && (u.in_use || u.creator_alive)) {
    std::string who;
    for (pid_t p : u.users) who += (who.empty() ? "" : ", ") + std::to_string(p);
    return fail(Errc::busy, "RTDB region " + name + " is in use (" +
                                (who.empty() ? "creator pid " + std::to_string(u.creator_pid) : "pids " + who) +
                                "); stop those processes, or force it");
  }
  return shm::Region::unlink(region_name);
}

std::vector<std::string> Rtdb::list_regions() {
  std::vector<std::string> v;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator("/dev/shm", ec)) {
    const auto n = e.path().filename().string();
    if (e.is_regular_file(ec) && shm::Region::inspect(n).kind == L::kKind) v.push_back(n);
  }
  std::sort(v.begin(), v.end());
  return v;
}

Result<Rtdb> Rtdb::open(Config cfg, const OpenOptions& opts) { return open_impl(std::move(cfg), opts); }

namespace {

// A region whose creator is gone and that nobody holds: remove it. Returns the creator's pid (-1 if
// it never wrote a header), 0 if there was nothing to remove.
pid_t reclaim_if_stale(const std::string& name) {
  auto info = shm::Region::inspect(name);
  if (!info.exists || !info.stale) return 0;
  if (info.creator_pid == 0) {  // no header yet: a creator may be writing it right now
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    info = shm::Region::inspect(name);
    if (!info.exists || !info.stale || info.creator_pid != 0) return 0;
  } else if (info.kind != L::kKind) {
    return 0;  // not ours: open() will say what it is
  }
  auto ex = UsageLock::try_exclusive(name);
  if (!ex) return 0;  // somebody still uses it (or it just went away)
  const auto id = ex->identity();
  if (id.creator_pid != info.creator_pid || shm::process_alive(id.creator_pid, id.creator_starttime) ||
      !ex->still_named(name))
    return 0;
  (void)shm::Region::unlink(name);
  return info.creator_pid == 0 ? -1 : info.creator_pid;
}

struct Opened {
  std::optional<shm::Region> region;
  std::optional<UsageLock> lock;
  bool created = false;
};

// One attempt at open-or-create plus the usage lock. An empty result with no error: try again.
Result<Opened> attach_once(const std::string& name, std::size_t payload, bool create) {
  Opened o;
  auto r = shm::Region::open(name, L::kKind, L::kLayoutVersion, payload);
  if (r) {
    o.region.emplace(std::move(*r));
  } else if (r.error().code == Errc::not_found) {
    if (!create) return fail(Errc::not_found, "RTDB: " + r.error().message);
    shm::CreateOptions co;
    co.reclaim_stale = false;  // reclaim_if_stale decides, with the usage lock
    auto c = shm::Region::create(name, L::kKind, L::kLayoutVersion, payload, co);
    if (!c) {
      if (c.error().code == Errc::already_exists || c.error().code == Errc::stale) return o;  // raced: retry
      return fail(c.error().code, "RTDB: " + c.error().message);
    }
    o.region.emplace(std::move(*c));
    o.created = true;
  } else if (r.error().code == Errc::stale) {
    return o;  // half-created by a process that died: reclaimed on the next attempt
  } else {
    return fail(r.error().code, "RTDB: " + r.error().message);
  }
  auto lock = UsageLock::shared(name);
  if (!lock || !(lock->identity() == RegionIdentity::of(o.region->header()))) return Opened{};  // replaced meanwhile
  o.lock.emplace(std::move(*lock));
  return o;
}

}  // namespace

Result<Rtdb> Rtdb::open_impl(Config cfg, const OpenOptions& opts) {
  if (cfg.agents.empty()) return fail(Errc::invalid_argument, cfg.file + ": no agents");
  if (cfg.agents.size() > L::kMaxAgents || cfg.items.size() > L::kMaxItems)
    return fail(Errc::invalid_argument, cfg.file + ": more agents or items than this build supports");
  if (auto r = resolve_sizes(cfg, opts.types ? *opts.types : TypeRegistry::builtin()); !r) return Unexpected<Error>{r.error()};
  auto self = resolve_agent(cfg, opts.agent);
  if (!self) return Unexpected<Error>{self.error()};
  std::string name = opts.region_name;
  if (name.empty() && opts.use_env_region_name)
    if (const char* e = std::getenv("REFLEX_RTDB_NAME"); e && *e) name = e;
  if (name.empty()) name = default_region_name(cfg, *self, opts.region_prefix);
  Clock::init();  // so the first now() on a hot path is cheap
  auto plan = make_plan(cfg, *self);
  if (!plan) return Unexpected<Error>{plan.error()};
  const std::uint64_t hash = config_hash(cfg, plan->slots, *self);
  const auto payload = static_cast<std::size_t>(plan->total);

  pid_t reclaimed = 0;
  Opened o;
  for (int attempt = 0; attempt < 50 && !o.lock; ++attempt) {
    if (attempt) std::this_thread::sleep_for(std::chrono::milliseconds(5));  // another process is creating it
    if (opts.reclaim_stale)
      if (const pid_t p = reclaim_if_stale(name)) reclaimed = p;
    auto a = attach_once(name, payload, opts.create);
    if (!a) return Unexpected<Error>{a.error()};
    if (!a->lock) continue;
    auto* h = static_cast<L::DbHeader*>(a->region->payload());
    if (a->created) {
      init_tables(h, cfg, *plan, *self, hash);
    } else if (const auto w = shm::wait_initialised(h->ready, name); w != shm::InitWait::ready) {
      if (w == shm::InitWait::timed_out)
        return fail(Errc::timed_out, "RTDB region " + name + ": its creator (alive) did not finish initialising it" + hint(name));
      if (!opts.reclaim_stale) return fail(Errc::stale, "RTDB region " + name + " was never initialised (its creator died)" + hint(name));
      continue;  // let go of it: the next attempt reclaims it when nobody else holds it
    } else if (auto v = validate_tables(h, name, cfg, *plan, *self, hash); !v) {
      return Unexpected<Error>{v.error()};
    }
    o = std::move(*a);
  }
  if (!o.lock) return fail(Errc::stale, "RTDB region " + name + " could not be opened (it kept being replaced, or its creator died)" + hint(name));

  void* base = o.region->payload();
  {  // Pre-fault the mapping so the first put/get on a hot path does not page-fault.
    volatile const std::byte* p = static_cast<const std::byte*>(base);
    const auto page = static_cast<std::size_t>(::sysconf(_SC_PAGESIZE));
    for (std::size_t off = 0; off < payload; off += page) (void)p[off];
  }
  auto impl = std::make_unique<Impl>(std::move(*o.region), std::move(*o.lock));
  impl->self = *self;
  impl->n_agents = static_cast<int>(cfg.agents.size());
  impl->n_items = static_cast<int>(cfg.items.size());
  impl->now = opts.now ? opts.now : &clock_now;
  impl->created = o.created;
  impl->reclaimed_from = reclaimed;
  impl->pid = static_cast<std::int32_t>(::getpid());
  for (std::size_t i = 0; i < plan->slots.size(); ++i) {  // from this process's plan, never from the region
    const auto& s = plan->slots[i];
    auto& e = impl->table[s.agent * L::kMaxItems + s.item];
    e.item = L::ItemRef{reinterpret_cast<L::ItemHeader*>(static_cast<std::byte*>(base) + plan->cell_offsets[i]), s.size};
    e.size = s.size;
    e.flags = s.flags;
  }
  impl->cfg = std::move(cfg);
  return Rtdb(std::move(impl));
}

Rtdb::Rtdb(std::unique_ptr<Impl> p) noexcept : impl_(std::move(p)) {}
Rtdb::Rtdb(Rtdb&&) noexcept = default;
Rtdb& Rtdb::operator=(Rtdb&&) noexcept = default;
Rtdb::~Rtdb() = default;

namespace {

// [rt-safe] The write, with the rare reclaim of a cell a dead writer left odd (one kill(pid, 0)
// and a /proc read, only on that path).
Expected<void, DbError> write(const Entry& e, TimePoint t, const void* data, std::int32_t pid) noexcept {
  if (L::write_item(e.item, t, data, e.size, pid) == L::WriteStatus::ok) return {};
  const std::int32_t owner = e.item.header->writer_pid.load(std::memory_order_relaxed);
  if (owner != pid && owner > 0 && !shm::process_alive(owner) && L::abandon_dead_write(e.item) &&
      L::write_item(e.item, t, data, e.size, pid) == L::WriteStatus::ok)
    return {};
  return Unexpected<DbError>{DbError::busy};
}

}  // namespace

Expected<void, DbError> Rtdb::put_raw(int id, const void* data, std::size_t n) noexcept {
  const Entry* e = impl_->entry(impl_->self, id);
  if (!e || !e->item.header) return Unexpected<DbError>{DbError::unknown_item};
  if (n != e->size) return Unexpected<DbError>{DbError::size_mismatch};
  return write(*e, impl_->now(), data, impl_->pid);
}

Expected<void, DbError> Rtdb::put_in(int agent, int id, const void* data, std::size_t n, Duration age) noexcept {
  if (static_cast<unsigned>(agent) >= static_cast<unsigned>(impl_->n_agents)) return Unexpected<DbError>{DbError::unknown_agent};
  const Entry* e = impl_->entry(agent, id);
  if (!e || !e->item.header) return Unexpected<DbError>{DbError::unknown_item};
  if (n != e->size) return Unexpected<DbError>{DbError::size_mismatch};
  if (age < Duration::zero()) age = Duration::zero();
  return write(*e, impl_->now() - age, data, impl_->pid);
}

Expected<void, DbError> Rtdb::write_remote(int agent, int id, const void* data, std::size_t n,
                                           Duration age_at_sender) noexcept {
  if (agent == impl_->self) return Unexpected<DbError>{DbError::own_agent};
  return put_in(agent, id, data, n, age_at_sender);
}

Expected<RawSample, DbError> Rtdb::get_raw(int agent, int id, void* out, std::size_t n) const noexcept {
  if (static_cast<unsigned>(agent) >= static_cast<unsigned>(impl_->n_agents)) return Unexpected<DbError>{DbError::unknown_agent};
  const Entry* e = impl_->entry(agent, id);
  if (!e || !e->item.header) return Unexpected<DbError>{DbError::unknown_item};
  if (n != e->size) return Unexpected<DbError>{DbError::size_mismatch};
  TimePoint t{};
  std::uint64_t version = 0;
  for (int i = 0;; ++i) {
    const L::ReadStatus st = L::try_read_item(e->item, t, out, n, version);
    if (st == L::ReadStatus::ok) break;
    if (st == L::ReadStatus::empty) return Unexpected<DbError>{DbError::no_data};
    if (i + 1 >= kMaxReadAttempts) return Unexpected<DbError>{DbError::busy};
#if defined(__x86_64__) || defined(__i386__)
    __builtin_ia32_pause();
#endif
  }
  Duration age = impl_->now() - t;
  if (age < Duration::zero()) age = Duration::zero();
  return RawSample{age, version};
}

int Rtdb::self() const noexcept { return impl_->self; }
int Rtdb::item_id(std::string_view name) const noexcept { return impl_->cfg.item_index(name); }
int Rtdb::agent_id(std::string_view name) const noexcept { return impl_->cfg.agent_index(name); }
int Rtdb::agent_count() const noexcept { return impl_->n_agents; }
int Rtdb::item_count() const noexcept { return impl_->n_items; }
std::size_t Rtdb::item_size(int agent, int id) const noexcept {
  const Entry* e = impl_->entry(agent, id);
  return (e && e->item.header) ? e->size : 0;
}
const Config& Rtdb::config() const noexcept { return impl_->cfg; }
const std::string& Rtdb::region_name() const noexcept { return impl_->region.name(); }
bool Rtdb::created() const noexcept { return impl_->created; }
bool Rtdb::reclaimed_stale() const noexcept { return impl_->reclaimed_from != 0; }
pid_t Rtdb::reclaimed_from_pid() const noexcept { return impl_->reclaimed_from; }

std::vector<AgentEntry> Rtdb::agents() const {
  std::vector<AgentEntry> v;
  for (int a = 0; a < impl_->n_agents; ++a)
    v.push_back({a, impl_->cfg.agents[static_cast<std::size_t>(a)].name, a == impl_->self});
  return v;
}

std::vector<ItemEntry> Rtdb::items(int agent) const {
  std::vector<ItemEntry> v;
  for (int id = 0; id < impl_->n_items; ++id) {
    const Entry* e = impl_->entry(agent, id);
    if (!e || !e->item.header) continue;
    const auto& it = impl_->cfg.items[static_cast<std::size_t>(id)];
    v.push_back({id, it.name, it.datatype, e->size, it.period_ms, (e->flags & L::kShared) != 0});
  }
  return v;
}

}  // namespace reflex::rtdb
