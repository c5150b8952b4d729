// HostTable (host.hpp): a PMAN table owned by reflex-vision, released by its dispatcher.
#include "linux_side/pman/host.hpp"

#include <linux/futex.h>
#include <signal.h>
#include <sys/syscall.h>
#include <time.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <climits>
#include <cstdlib>
#include <cstring>

#include "linux_side/pman/include/pman.h"
#include "linux_side/pman/pman_internal.hpp"
#include "linux_side/pman/pman_layout.hpp"
#include "shared/layout.hpp"

namespace reflex::pman {

namespace d = detail;

std::string table_region_name(key_t key) {
  const char* p = std::getenv("REFLEX_PMAN_PREFIX");
  char hex[32];
  std::snprintf(hex, sizeof hex, "0x%x", static_cast<unsigned>(key));
  return std::string(p && *p ? p : "reflex.pman.") + hex;
}

HostTable::HostTable(shm::Region r, PROC_TABLE_TYPE* t) noexcept : region_(std::move(r)), table_(t) {}
HostTable::HostTable(HostTable&&) noexcept = default;
HostTable& HostTable::operator=(HostTable&&) noexcept = default;

HostTable::~HostTable() {
  if (region_ && region_->is_creator() && ::getpid() == layout_of(table_)->ext.master_pid) (void)shm::Region::unlink(region_->name());
}

Result<HostTable> HostTable::create(key_t key) {
  const std::string name = table_region_name(key);
  const auto info = shm::Region::inspect(name);
  if (info.exists && !info.stale)
    return fail(Errc::already_exists, "PMAN table " + name + " belongs to the running pid " + std::to_string(info.creator_pid) +
                                          " (another reflex-vision or PMAN master with key)");
  if (info.exists) (void)shm::Region::unlink(name);
  shm::CreateOptions co;
  co.mode = 0666;  // CAMBADA's programs may run as other users
  auto r = shm::Region::create(name, kKind, kLayoutVersion, sizeof(Layout), co);
  if (!r) return Unexpected<Error>{r.error()};
  auto* t = static_cast<PROC_TABLE_TYPE*>(r->payload());
  d::init_table(t, key, key, nullptr, sizeof(int));
  HostTable h(std::move(*r), t);
  return h;
}

Result<HostTable> HostTable::attach(key_t key) {
  const std::string name = table_region_name(key);
  auto r = shm::Region::open(name, kKind, kLayoutVersion, sizeof(Layout));
  if (!r) return Unexpected<Error>{r.error()};
  auto* t = static_cast<PROC_TABLE_TYPE*>(r->payload());
  if (layout_of(t)->ext.magic != kMagic) return fail(Errc::stale, "PMAN table " + name + " is not initialised");
  HostTable h(std::move(*r), t);
  for (int i = 0; i < PROC_TABLE_SIZE; ++i) {
    const auto& p = t->proc[i];
    h.mirror_[i] = dispatch::Timing{static_cast<std::uint32_t>(p.PROC_period), static_cast<std::uint32_t>(p.PROC_phase),
                                    static_cast<std::uint32_t>(p.PROC_deadline)};
    h.changes_seen_[i] = layout_of(t)->ext.proc[i].timing_changes;
  }
  return h;
}

int HostTable::index_of(std::string_view name) const noexcept {
  for (int i = 0; i < PROC_TABLE_SIZE; ++i)
    if (d::used(table_->proc[i]) && read_name(table_->proc[i].PROC_name) == name) return i;
  return -1;
}

void HostTable::mirror(int i, std::uint64_t activations, std::uint64_t deadline_misses) noexcept {
  if (i < 0 || i >= PROC_TABLE_SIZE) return;
  d::Guard g(table_);
  table_->proc[i].PROC_nact = static_cast<unsigned>(activations);
  table_->proc[i].PROC_ndm = static_cast<unsigned>(deadline_misses);
}

Result<int> HostTable::add(std::string_view name, const dispatch::Timing& t, int priority) {
  if (name.empty() || name.size() > PNAME_LEN) return fail(Errc::invalid_argument, "PMAN name '" + std::string(name) + "' must be 1..32 characters");
  d::Guard g(table_);
  const std::string n(name);
  if (d::find(table_, n.c_str()) >= 0) return fail(Errc::already_exists, "PMAN name " + n + " is already in the table");
  for (int i = 0; i < PROC_TABLE_SIZE; ++i) {
    auto& p = table_->proc[i];
    if (d::used(p)) continue;
    copy_name(p.PROC_name, name);
    p.PROC_id = PMAN_NOPID;
    p.PROC_period = static_cast<int>(t.period);
    p.PROC_phase = static_cast<int>(t.phase);
    p.PROC_deadline = static_cast<int>(t.deadline);
    std::memcpy(layout_of(table_)->qos[i], &priority, sizeof priority);
    p.PROC_status = PROC_S_IDLE;
    ++table_->nprocs;
    mirror_[i] = t;
    changes_seen_[i] = 0;
    return i;
  }
  return fail(Errc::no_space, "PMAN table full (" + std::to_string(PROC_TABLE_SIZE) + " processes)");
}

pid_t HostTable::attached(int i) const noexcept {
  return i >= 0 && i < PROC_TABLE_SIZE ? table_->proc[i].PROC_id : PMAN_NOPID;
}

bool HostTable::release(int i) noexcept {
  if (i < 0 || i >= PROC_TABLE_SIZE) return false;
  d::Guard g(table_);
  auto& p = table_->proc[i];
  if (!d::used(p) || p.PROC_id == PMAN_NOPID) return false;
  p.PROC_status = PROC_S_ACTIV;
  if (d::release_one(table_, i)) return true;
  p.PROC_id = PMAN_NOPID;  // gone: detached, as PMAN_release does
  p.PROC_status = PROC_S_IDLE;
  return false;
}

std::uint32_t HostTable::epilogues(int i) const noexcept {
  if (i < 0 || i >= PROC_TABLE_SIZE) return 0;
  return std::atomic_ref<std::uint32_t>(layout_of(table_)->ext.proc[i].epilogues).load(std::memory_order_acquire);
}

bool HostTable::wait_epilogue(int i, std::uint32_t seen, TimePoint until) const noexcept {
  if (i < 0 || i >= PROC_TABLE_SIZE) return false;
  auto* w = &layout_of(table_)->ext.proc[i].epilogues;
  for (;;) {
    if (epilogues(i) != seen) return true;
    const auto left = until - Clock::now();
    if (left <= Duration::zero()) return false;
    const auto ns = std::chrono::duration_cast<std::chrono::nanoseconds>(left).count();
    timespec ts{static_cast<time_t>(ns / 1'000'000'000), static_cast<long>(ns % 1'000'000'000)};
    ::syscall(SYS_futex, w, FUTEX_WAIT, seen, &ts, nullptr, 0);  // EAGAIN/ETIMEDOUT/EINTR: re-check
  }
}

std::optional<TimingRequest> HostTable::take_change(int i) noexcept {
  if (i < 0 || i >= PROC_TABLE_SIZE) return std::nullopt;
  d::Guard g(table_);
  auto& p = table_->proc[i];
  auto& x = layout_of(table_)->ext.proc[i];
  TimingRequest r;
  if (x.pending.armed) {  // PMAN_msgupd(..., PMAN_UPD_ONNEXTACT)
    r.change = x.pending.change;
    r.at_next_activation = true;
    x.pending.armed = 0;
    dispatch::apply(mirror_[i], r.change);  // the table shows what the dispatcher will apply
    p.PROC_period = static_cast<int>(mirror_[i].period);
    p.PROC_phase = static_cast<int>(mirror_[i].phase);
    p.PROC_deadline = static_cast<int>(mirror_[i].deadline);
    return r;
  }
  if (x.timing_changes == changes_seen_[i]) return std::nullopt;
  changes_seen_[i] = x.timing_changes;  // PMAN_msgupd applied it to the entry: forward what differs
  const dispatch::Timing now{static_cast<std::uint32_t>(p.PROC_period), static_cast<std::uint32_t>(p.PROC_phase),
                             static_cast<std::uint32_t>(p.PROC_deadline)};
  if (now.period != mirror_[i].period) r.change.fields |= dispatch::kTimingPeriod;
  if (now.phase != mirror_[i].phase) r.change.fields |= dispatch::kTimingPhase;
  if (now.deadline != mirror_[i].deadline) r.change.fields |= dispatch::kTimingDeadline;
  r.change.value = now;
  mirror_[i] = now;
  if (!r.change.fields) return std::nullopt;
  return r;
}

unsigned HostTable::deadline_misses(int i) const noexcept {
  return i >= 0 && i < PROC_TABLE_SIZE ? table_->proc[i].PROC_ndm : 0u;
}

const std::string& HostTable::name() const noexcept { return region_->name(); }

}  // namespace reflex::pman
