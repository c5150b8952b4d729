// Rtdb implementation: slot table from the config, region create-or-open, cell reads and writes.
#include "linux_side/rtdb/rtdb.hpp"

#include <unistd.h>

#include <algorithm>
#include <array>
#include <cstdlib>
#include <cstring>
#include <thread>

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

std::uint64_t config_hash(const Config& cfg, const std::vector<SlotSpec>& slots, int self) {
  std::uint64_t h = 14695981039346656037ull;
  const auto n_items = static_cast<std::uint32_t>(cfg.items.size());
  h = fnv(h, &n_items, sizeof n_items);
  h = fnv(h, &self, sizeof self);
  for (const auto& a : cfg.agents) h = fnv(h, a.name.c_str(), a.name.size() + 1);
  for (const auto& s : slots) {
    h = fnv(h, &s, sizeof s);
    const auto& n = cfg.items[s.item].name;
    h = fnv(h, n.c_str(), n.size() + 1);
  }
  return h;
}

struct Plan {
  std::vector<SlotSpec> slots;
  std::vector<std::uint64_t> cell_offsets;
  std::uint64_t agents_offset = 0, slots_offset = 0, cells_offset = 0, total = 0;
};

Plan make_plan(const Config& cfg, int self) {
  Plan p;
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
  return p;
}

void copy_name(char (&dst)[L::kNameLen], const std::string& s) {
  std::memset(dst, 0, sizeof dst);
  std::memcpy(dst, s.data(), std::min(s.size(), sizeof dst - 1));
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

}  // namespace

struct Rtdb::Impl {
  shm::Region region;
  Config cfg;
  int self = -1;
  int n_agents = 0;
  int n_items = 0;
  NowFn now = &clock_now;
  std::int32_t pid = 0;
  bool created = false;
  std::array<Entry, L::kMaxAgents * L::kMaxItems> table{};

  explicit Impl(shm::Region r) : region(std::move(r)) {}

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

Result<Rtdb> Rtdb::open(const OpenOptions& opts) {
  std::string path = opts.config_path;
  if (path.empty()) {
    auto p = default_config_path();
    if (!p) return Unexpected<Error>{p.error()};
    path = *p;
  }
  auto cfg = load_config(path, opts.types ? *opts.types : TypeRegistry::builtin());
  if (!cfg) return Unexpected<Error>{cfg.error()};
  return open(std::move(*cfg), opts);
}

Result<void> Rtdb::remove(std::string_view region_name) { return shm::Region::unlink(region_name); }

Result<Rtdb> Rtdb::open(Config cfg, const OpenOptions& opts) { return open_impl(std::move(cfg), opts, true); }

Result<Rtdb> Rtdb::open_impl(Config cfg, const OpenOptions& opts, bool may_reclaim) {
  if (cfg.agents.size() > L::kMaxAgents || cfg.items.size() > L::kMaxItems)
    return fail(Errc::invalid_argument, cfg.file + ": more agents or items than this build supports");
  if (auto r = resolve_sizes(cfg, opts.types ? *opts.types : TypeRegistry::builtin()); !r)
    return Unexpected<Error>{r.error()};
  auto self = resolve_agent(cfg, opts.agent);
  if (!self) return Unexpected<Error>{self.error()};
  std::string name = opts.region_name;
  if (name.empty()) {
    const char* e = std::getenv("REFLEX_RTDB_NAME");
    name = (e && *e) ? std::string(e) : "reflex.rtdb." + cfg.agents[static_cast<std::size_t>(*self)].name;
  }
  Clock::init();  // so the first now() on a hot path is cheap
  const Plan plan = make_plan(cfg, *self);
  const std::uint64_t hash = config_hash(cfg, plan.slots, *self);
  const std::size_t payload = static_cast<std::size_t>(plan.total);

  std::optional<shm::Region> region;
  bool created = false;
  std::string last_error;
  for (int attempt = 0; attempt < 100 && !region; ++attempt) {
    auto r = shm::Region::open(name, L::kKind, L::kLayoutVersion, payload);
    if (r) {
      region.emplace(std::move(*r));
      break;
    }
    const Errc code = r.error().code;
    if (code == Errc::not_found || (code == Errc::stale && attempt >= 20)) {
      if (!opts.create) return fail(Errc::not_found, "RTDB: " + r.error().message);
      auto c = shm::Region::create(name, L::kKind, L::kLayoutVersion, payload);
      if (c) {
        region.emplace(std::move(*c));
        created = true;
        break;
      }
      if (c.error().code != Errc::already_exists) return fail(c.error().code, "RTDB: " + c.error().message);
    } else if (code != Errc::stale) {
      return fail(code, "RTDB: " + r.error().message + " [config " + cfg.file + "]");
    }
    last_error = r.error().message;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));  // another process is creating it
  }
  if (!region) return fail(Errc::stale, "RTDB: " + last_error);

  auto* base = region->payload();
  auto* h = static_cast<L::DbHeader*>(base);
  if (created) {
    h->layout_version = L::kLayoutVersion;
    h->n_agents = static_cast<std::uint32_t>(cfg.agents.size());
    h->n_items = static_cast<std::uint32_t>(cfg.items.size());
    h->n_slots = static_cast<std::uint32_t>(plan.slots.size());
    h->self_agent = static_cast<std::uint32_t>(*self);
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
    // Pairs with the acquire load below in other processes: the tables and cells are initialised.
    h->ready.store(1, std::memory_order_release);
  } else {
    // The creator may still be initialising the tables: wait (init-only), unless it died.
    bool creator_gone = false;
    for (int i = 0; i < 400 && h->ready.load(std::memory_order_acquire) == 0 && !creator_gone; ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
      if (i % 10 == 9) creator_gone = shm::Region::inspect(name).stale;
    }
    const std::string hint = " (stop its users, or remove /dev/shm/" + name + ")";
    if (h->ready.load(std::memory_order_acquire) == 0) {
      if (creator_gone && may_reclaim) {  // a creator that died half-way: nobody can use it, start over
        region.reset();
        (void)shm::Region::unlink(name);
        return open_impl(std::move(cfg), opts, false);
      }
      return fail(Errc::stale, "RTDB region " + name + " was never initialised (its creator died?)" + hint);
    }
    if (h->self_agent != static_cast<std::uint32_t>(*self))
      return fail(Errc::invalid_argument, "RTDB region " + name + " belongs to agent " + std::to_string(h->self_agent) +
                                              ", this process is agent " + std::to_string(*self) + " (" +
                                              cfg.agents[static_cast<std::size_t>(*self)].name + "); check AGENT and REFLEX_RTDB_NAME");
    if (h->config_hash != hash || h->n_slots != plan.slots.size() || h->total_bytes != plan.total)
      return fail(Errc::version_mismatch, "RTDB region " + name + " was created from a different item table than " +
                                              cfg.file + " (items, sizes or assignments differ)" + hint);
  }
  // Pre-fault the mapping so the first put/get on a hot path does not page-fault.
  {
    volatile const std::byte* p = static_cast<const std::byte*>(base);
    const auto page = static_cast<std::size_t>(::sysconf(_SC_PAGESIZE));
    for (std::size_t off = 0; off < payload; off += page) (void)p[off];
  }

  auto impl = std::make_unique<Impl>(std::move(*region));
  impl->self = *self;
  impl->n_agents = static_cast<int>(cfg.agents.size());
  impl->n_items = static_cast<int>(cfg.items.size());
  impl->now = opts.now ? opts.now : &clock_now;
  impl->created = created;
  impl->pid = static_cast<std::int32_t>(::getpid());
  const auto* slots = reinterpret_cast<const L::SlotRecord*>(static_cast<const std::byte*>(base) + plan.slots_offset);
  for (std::size_t i = 0; i < plan.slots.size(); ++i) {
    auto& e = impl->table[slots[i].agent * L::kMaxItems + slots[i].item];
    e.item = L::item_at(base, slots[i]);
    e.size = slots[i].size;
    e.flags = slots[i].flags;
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

Expected<void, DbError> Rtdb::write_remote(int agent, int id, const void* data, std::size_t n,
                                           Duration age_at_sender) noexcept {
  if (agent == impl_->self) return Unexpected<DbError>{DbError::own_agent};
  if (static_cast<unsigned>(agent) >= static_cast<unsigned>(impl_->n_agents)) return Unexpected<DbError>{DbError::unknown_agent};
  const Entry* e = impl_->entry(agent, id);
  if (!e || !e->item.header) return Unexpected<DbError>{DbError::unknown_item};
  if (n != e->size) return Unexpected<DbError>{DbError::size_mismatch};
  if (age_at_sender < Duration::zero()) age_at_sender = Duration::zero();
  return write(*e, impl_->now() - age_at_sender, data, impl_->pid);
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
