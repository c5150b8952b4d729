// reflex::rtdb::Rtdb — the local real-time database (CAMBADA-compatible) as a typed C++ API over one
// shm region: latest value + write time of every item of every agent. put/get are allocation-free
// and lock-free: readers never block writers, writers never wait for readers (two cells per item).
//
// Where things come from (open(), and DB_init() which calls it):
//   config  OpenOptions::config_path, else default_config_path() (rtdb_conf.hpp: $REFLEX_RTDB_CONF,
//           ../config/rtdb.ini as CAMBADA does, the installed sysconfdir; never a source tree).
//   agent   OpenOptions::agent, else $AGENT (name or number), else the agent named like this
//           host (gethostname), else the only agent of a one-agent config; otherwise an error.
//   region  OpenOptions::region_name, else $REFLEX_RTDB_NAME, else <prefix><agent name> with the
//           prefix OpenOptions::region_prefix, $REFLEX_RTDB_PREFIX or "reflex.rtdb.".
// The region is created if it does not exist, else opened; opening checks layout version, size, a
// hash of the item table and every slot of the region's table against this process's own plan, so
// a process built or configured differently, or a damaged region, is refused.
//
// A run's region: every open Rtdb holds a shared lock on the region for as long as it lives (the
// kernel drops it when the process dies). A region whose creator is gone and that nobody holds is
// left over from a crashed run: open() removes it and starts from a clean one (reclaimed_stale()),
// so no old value is ever read as if it were current.
//
// Areas: the own agent stores all its items (shared and local); every other agent stores its
// shared items only, written by the team bridge through write_remote().
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <sys/types.h>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "linux_side/rtdb/rtdb_conf.hpp"
#include "linux_side/rtdb/type_registry.hpp"
#include "shared/clock.hpp"
#include "shared/error.hpp"
#include "shared/expected.hpp"

namespace reflex::rtdb {

/// Errors of the hot calls (small on purpose: RT paths).
enum class DbError : std::uint8_t {
  unknown_agent,   // agent number out of range
  unknown_item,    // id out of range, or not stored for that agent (e.g. a team-mate's local item)
  no_data,         // never written
  busy,            // put: another writer is writing this item; get: writes kept overlapping
  size_mismatch,   // the buffer / T does not have the item's size
  own_agent,       // write_remote() to this process's own agent
};
/// [rt-safe] "unknown agent", ...
const char* to_string(DbError e) noexcept;

template <class T>
struct Sample {
  T value;
  Duration age;            // now - write time (remote items: + age at the sender)
  std::uint64_t version;   // completed writes of this item in this region
};

struct RawSample {
  Duration age;
  std::uint64_t version;
};

/// One stored item of an agent, for enumeration (the DDS bridge, tools).
struct ItemEntry {
  int id = -1;
  std::string name;
  std::string datatype;
  std::size_t size = 0;
  int period_ms = 0;
  bool shared = false;     // false: local
};

struct AgentEntry {
  int id = -1;
  std::string name;
  bool self = false;
};

/// A clock for ages; tests inject a fake one.
using NowFn = TimePoint (*)() noexcept;

struct OpenOptions {
  std::string config_path;           // empty: default_config_path()
  std::string agent;                 // name or number; empty: $AGENT / hostname / only agent
  std::string region_name;           // empty: $REFLEX_RTDB_NAME or <region_prefix><agent>
  std::string region_prefix;         // empty: $REFLEX_RTDB_PREFIX or "reflex.rtdb."
  bool use_env_region_name = true;   // false: ignore $REFLEX_RTDB_NAME (one process, many agents)
  const TypeRegistry* types = nullptr;  // null: TypeRegistry::builtin()
  NowFn now = nullptr;               // null: reflex::Clock::now
  bool create = true;                // create the region when it does not exist
  bool reclaim_stale = true;         // false: open a crashed run's region as it is (tools)
};

/// What is known about a region's use, without opening it as an RTDB.
struct RegionUsage {
  bool exists = false;
  bool rtdb = false;          // its header says reflex.rtdb
  bool creator_alive = false;
  bool in_use = false;        // some process holds it open (an Rtdb of a live process)
  pid_t creator_pid = 0;
  std::vector<pid_t> users;   // processes with it open, from /proc (best effort)
  /// Left over from a crashed run: nobody holds it and its creator is gone.
  bool stale() const noexcept { return exists && !in_use && !creator_alive; }
};

class Rtdb {
 public:
  /// [init-only] Load the config and open (or create) the region.
  static Result<Rtdb> open(const OpenOptions& opts = {});
  /// [init-only] Same with an already loaded config (sizes resolved).
  static Result<Rtdb> open(Config cfg, const OpenOptions& opts = {});
  /// [non-rt] Remove a region's name (mappings stay valid). Missing is not an error.
  static Result<void> remove(std::string_view region_name);
  /// [non-rt] The agent this process is, per the rules above (`agent` empty: environment).
  static Result<int> resolve_agent(const Config& cfg, std::string_view agent = {});
  /// [non-rt] The default region of `agent`: <prefix><name> (prefix empty: $REFLEX_RTDB_PREFIX or
  /// "reflex.rtdb.").
  static std::string default_region_name(const Config& cfg, int agent, std::string_view prefix = {});
  /// [non-rt] Is a region in use, stale, or gone?
  static RegionUsage usage(std::string_view region_name);
  /// [non-rt] Remove a region left by a crashed run (stale). With `force`, remove it even while in
  /// use (its users keep their mapping, later openers get a new region). not_found if it does not
  /// exist, busy if it is in use and not forced.
  static Result<void> clean(std::string_view region_name, bool force = false);
  /// [non-rt] Names of every RTDB region on this machine (/dev/shm), sorted.
  static std::vector<std::string> list_regions();

  Rtdb(Rtdb&&) noexcept;
  Rtdb& operator=(Rtdb&&) noexcept;
  ~Rtdb();

  /// [rt-safe] Write item `id` of this agent. T must have the item's size.
  template <class T>
  Expected<void, DbError> put(int id, const T& v) noexcept {
    static_assert(std::is_trivially_copyable_v<T>, "RTDB items are trivially copyable");
    return put_raw(id, &v, sizeof(T));
  }
  /// [rt-safe] Copy item `id` of `agent`, with its age and version.
  template <class T>
  Expected<Sample<T>, DbError> get(int agent, int id) const noexcept {
    static_assert(std::is_trivially_copyable_v<T>, "RTDB items are trivially copyable");
    Sample<T> s;
    auto r = get_raw(agent, id, &s.value, sizeof(T));
    if (!r) return Unexpected<DbError>{r.error()};
    s.age = r->age;
    s.version = r->version;
    return s;
  }

  /// [rt-safe] Raw bytes: `n` must equal the item's size.
  Expected<void, DbError> put_raw(int id, const void* data, std::size_t n) noexcept;
  Expected<RawSample, DbError> get_raw(int agent, int id, void* out, std::size_t n) const noexcept;
  Expected<void, DbError> put_raw(int id, std::span<const std::byte> b) noexcept { return put_raw(id, b.data(), b.size()); }
  Expected<RawSample, DbError> get_raw(int agent, int id, std::span<std::byte> out) const noexcept {
    return get_raw(agent, id, out.data(), out.size());
  }

  /// [rt-safe] For the team bridge: store a team-mate's item received from the network, whose age
  /// at the sender was `age_at_sender`. Later reads report age_at_sender + time since this call
  /// (CAMBADA's scheme: no clock synchronisation between robots). Only shared items of other agents.
  Expected<void, DbError> write_remote(int agent, int id, const void* data, std::size_t n,
                                       Duration age_at_sender) noexcept;
  /// [rt-safe] CAMBADA's DB_put_in: write any item stored in this region (any agent's area, local
  /// items included) with the given age. put_raw and write_remote are the guarded forms.
  Expected<void, DbError> put_in(int agent, int id, const void* data, std::size_t n, Duration age) noexcept;
  Expected<void, DbError> write_remote(int agent, int id, std::span<const std::byte> b, Duration age_at_sender) noexcept {
    return write_remote(agent, id, b.data(), b.size(), age_at_sender);
  }

  /// [rt-safe] This process's agent number.
  int self() const noexcept;
  /// [rt-safe] Item id / agent number by name, -1 if unknown. (Linear scan: call at init.)
  int item_id(std::string_view name) const noexcept;
  int agent_id(std::string_view name) const noexcept;
  /// [rt-safe] Size of item `id` as stored for `agent`; 0 if not stored there.
  std::size_t item_size(int agent, int id) const noexcept;
  int agent_count() const noexcept;
  int item_count() const noexcept;

  /// [non-rt] Enumeration.
  std::vector<AgentEntry> agents() const;
  std::vector<ItemEntry> items(int agent) const;
  const Config& config() const noexcept;
  const std::string& region_name() const noexcept;
  bool created() const noexcept;     // this process created the region
  /// Opening removed a region left by a crashed run (its creator pid) and started a clean one.
  bool reclaimed_stale() const noexcept;
  pid_t reclaimed_from_pid() const noexcept;

 private:
  struct Impl;
  explicit Rtdb(std::unique_ptr<Impl> p) noexcept;
  static Result<Rtdb> open_impl(Config cfg, const OpenOptions& opts);
  std::unique_ptr<Impl> impl_;
};

}  // namespace reflex::rtdb
