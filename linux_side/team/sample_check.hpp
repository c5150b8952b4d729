// TeamSchema and SampleValidator: what the bridge accepts from the network, decided from the
// rtdb.conf schema alone. Guarantees: a sample that fails any check is counted under exactly one
// reason and never reaches the RTDB; the check itself allocates nothing (the bridge may log).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "linux_side/team/tdma.hpp"
#include "shared/clock.hpp"

namespace reflex::team {

struct ItemSchema {
  int id = -1;
  std::string name;
  std::size_t size = 0;
  Duration period{};   // rtdb.conf period (0: not periodic)
};

struct AgentSchema {
  std::string name;
  std::vector<ItemSchema> shared;  // the items this agent publishes
};

/// The team's view of rtdb.conf: agent numbers are indices of `agents` (the AGENTS order).
struct TeamSchema {
  std::string team;
  std::vector<AgentSchema> agents;
  int item_count = 0;  // number of ITEMs declared (valid ids are 0..item_count-1)

  /// [non-rt] Agent number by name, or -1.
  int agent_index(std::string_view name) const noexcept;
  /// [rt-safe] The shared item `id` of `agent`, or nullptr.
  const ItemSchema* shared_item(int agent, int id) const noexcept;
};

/// Why a sample was refused. Stable numbering: the values index the counters in Beacon.rejected.
enum class Reject : std::uint8_t {
  foreign_team = 0,     // team field is not ours (another team on the same network)
  unknown_agent = 1,    // agent number out of range, or its name does not match rtdb.conf
  unknown_item = 2,     // item id not declared in rtdb.conf
  not_shared = 3,       // a declared item that this agent does not share
  wrong_size = 4,       // payload size differs from the item's size
  duplicate_agent = 5,  // the agent id is already claimed by another live participant
  own_agent = 6,        // someone else claims to be us
  malformed = 7,        // implausible or undecodable: a source timestamp far from our clock, an
                        // age beyond Plausibility::max_age (e.g. 0xFFFFFFFF ms), a sub-ms
                        // remainder above 999 us (the text of last_reject() says which)
};
inline constexpr std::size_t kRejectKinds = 8;
const char* to_string(Reject r) noexcept;

using ParticipantId = std::array<std::uint8_t, 16>;  // DDS participant GUID

/// What the validator looks at in a sample (filled by the bridge from the DDS sample and its info).
struct SampleMeta {
  std::string_view team;
  int agent = -1;
  std::string_view agent_name;  // empty: not carried by this kind of sample (items)
  bool is_item = false;
  int item = -1;
  std::size_t payload_size = 0;
  ParticipantId source{};
  // Times carried by the sample (checked for plausibility).
  bool has_age = false;         // items: age_ms / age_us_rem below
  std::uint32_t age_ms = 0;
  std::uint32_t age_us_rem = 0;
  bool has_source_time = false; // the DDS source timestamp minus our wall clock at reception
  Duration source_skew{};
};

/// What is plausible in a sample's times. Robots' wall clocks are expected to agree to within
/// max_clock_skew (NTP at a venue: milliseconds; this is a sanity bound, not a synchronisation
/// requirement for ages, which never use wall clocks).
struct Plausibility {
  Duration max_age = std::chrono::hours(24);        // an item older than a day is a broken stamp
  Duration max_clock_skew = std::chrono::seconds(30);
};

/// Counts per reason plus the last refusal, for reports. Thread-compatible.
struct RejectCounters {
  std::array<std::uint64_t, kRejectKinds> by_reason{};
  std::uint64_t accepted = 0;
  std::uint64_t total_rejected() const noexcept;
  std::uint64_t operator[](Reject r) const noexcept { return by_reason[static_cast<std::size_t>(r)]; }
};

/// Validates samples and tracks which participant owns which agent id. An agent id belongs to the
/// first participant that sends a valid sample for it; it is released when that participant is
/// reported lost (release()) or has been silent for longer than `claim_timeout` (a restarted
/// robot comes back as a new participant). Thread-compatible.
class SampleValidator {
 public:
  /// [non-rt] `self` our agent number; `own` our participant's id (our own samples are ignored
  /// by DDS already; any other participant claiming `self` is refused).
  SampleValidator(const TeamSchema& schema, int self, ParticipantId own, Duration claim_timeout, Plausibility limits = {});

  /// [rt-safe] nullopt when the sample may be used; counts the outcome either way. `now` is the
  /// local reception time (for claim timeouts).
  std::optional<Reject> check(const SampleMeta& s, TimePoint now) noexcept;
  /// [rt-safe] The owner of `agent` was reported lost (DDS liveliness): its claim is dropped.
  void release(int agent) noexcept;
  /// [rt-safe] The participant that owns `agent`, if any.
  std::optional<ParticipantId> owner(int agent) const noexcept;

  const RejectCounters& counters() const noexcept { return counters_; }
  /// Per source agent number (as claimed, when in range): how many of its samples were refused.
  std::uint64_t rejected_from(int agent) const noexcept;
  /// [non-rt] "agent 7 item 3: unknown_agent" — the last refusal, for logs and the monitor.
  const std::string& last_reject() const noexcept { return last_; }

 private:
  std::optional<Reject> verdict(const SampleMeta& s, TimePoint now) noexcept;
  struct Claim {
    bool held = false;
    ParticipantId who{};
    TimePoint last{};
  };
  std::optional<Reject> implausible(const SampleMeta& s) noexcept;
  const TeamSchema& schema_;
  int self_;
  ParticipantId own_;
  Duration claim_timeout_;
  Plausibility limits_;
  char detail_[96] = {};  // why the last malformed sample was refused
  std::array<Claim, kMaxAgents> claims_{};
  std::array<std::uint64_t, kMaxAgents> rejected_from_{};
  RejectCounters counters_;
  std::string last_;
};

}  // namespace reflex::team
