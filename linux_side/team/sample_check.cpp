// SampleValidator implementation; see sample_check.hpp.
#include "linux_side/team/sample_check.hpp"

#include <cstdio>

namespace reflex::team {

int TeamSchema::agent_index(std::string_view name) const noexcept {
  for (std::size_t i = 0; i < agents.size(); ++i)
    if (agents[i].name == name) return static_cast<int>(i);
  return -1;
}

const ItemSchema* TeamSchema::shared_item(int agent, int id) const noexcept {
  if (agent < 0 || static_cast<std::size_t>(agent) >= agents.size()) return nullptr;
  for (const auto& it : agents[static_cast<std::size_t>(agent)].shared)
    if (it.id == id) return &it;
  return nullptr;
}

const char* to_string(Reject r) noexcept {
  switch (r) {
    case Reject::foreign_team: return "foreign_team";
    case Reject::unknown_agent: return "unknown_agent";
    case Reject::unknown_item: return "unknown_item";
    case Reject::not_shared: return "not_shared";
    case Reject::wrong_size: return "wrong_size";
    case Reject::duplicate_agent: return "duplicate_agent";
    case Reject::own_agent: return "own_agent";
    case Reject::malformed: return "malformed";
  }
  return "?";
}

std::uint64_t RejectCounters::total_rejected() const noexcept {
  std::uint64_t n = 0;
  for (auto c : by_reason) n += c;
  return n;
}

SampleValidator::SampleValidator(const TeamSchema& schema, int self, ParticipantId own, Duration claim_timeout,
                                 Plausibility limits)
    : schema_(schema), self_(self), own_(own), claim_timeout_(claim_timeout), limits_(limits) {
  last_.reserve(224);
}

std::optional<Reject> SampleValidator::verdict(const SampleMeta& s, TimePoint now) noexcept {
  if (s.team != schema_.team) return Reject::foreign_team;
  const int nagents = static_cast<int>(schema_.agents.size());
  if (s.agent < 0 || s.agent >= nagents || s.agent >= kMaxAgents) return Reject::unknown_agent;
  if (!s.agent_name.empty() && s.agent_name != schema_.agents[static_cast<std::size_t>(s.agent)].name)
    return Reject::unknown_agent;
  if (s.agent == self_) return Reject::own_agent;
  if (s.is_item) {
    if (s.item < 0 || s.item >= schema_.item_count) return Reject::unknown_item;
    const ItemSchema* it = schema_.shared_item(s.agent, s.item);
    if (!it) return Reject::not_shared;
    if (it->size != s.payload_size) return Reject::wrong_size;
  }
  if (auto bad = implausible(s)) return bad;
  // Claim check last: a malformed sample must not take an agent id.
  auto& c = claims_[static_cast<std::size_t>(s.agent)];
  if (c.held && c.who != s.source && now - c.last <= claim_timeout_) return Reject::duplicate_agent;
  if (!c.held || c.who != s.source) {
    c.held = true;
    c.who = s.source;
  }
  c.last = now;
  return std::nullopt;
}

std::optional<Reject> SampleValidator::implausible(const SampleMeta& s) noexcept {
  detail_[0] = '\0';
  if (s.has_source_time) {
    const Duration skew = s.source_skew.count() < 0 ? -s.source_skew : s.source_skew;
    if (skew > limits_.max_clock_skew) {
      std::snprintf(detail_, sizeof detail_, "source timestamp %+.1f s from ours (limit %.0f s)",
                    to_ms(s.source_skew) / 1000, to_ms(limits_.max_clock_skew) / 1000);
      return Reject::malformed;
    }
  }
  if (s.has_age) {
    if (s.age_us_rem > 999) {
      std::snprintf(detail_, sizeof detail_, "age remainder %u us (0..999)", s.age_us_rem);
      return Reject::malformed;
    }
    if (std::chrono::milliseconds(s.age_ms) > limits_.max_age) {
      std::snprintf(detail_, sizeof detail_, "age %u ms (limit %.0f ms)", s.age_ms, to_ms(limits_.max_age));
      return Reject::malformed;
    }
  }
  return std::nullopt;
}

std::optional<Reject> SampleValidator::check(const SampleMeta& s, TimePoint now) noexcept {
  auto v = verdict(s, now);
  if (!v) {
    ++counters_.accepted;
    return v;
  }
  ++counters_.by_reason[static_cast<std::size_t>(*v)];
  if (s.agent >= 0 && s.agent < kMaxAgents) ++rejected_from_[static_cast<std::size_t>(s.agent)];
  // Fixed-capacity message (reserved in the constructor): no allocation here.
  char buf[224];
  const bool detail = *v == Reject::malformed && detail_[0];
  const int n = std::snprintf(buf, sizeof buf, "team '%.*s' agent %d item %d size %zu: %s%s%s",
                              static_cast<int>(s.team.size() > 31 ? 31 : s.team.size()), s.team.data(), s.agent,
                              s.is_item ? s.item : -1, s.payload_size, to_string(*v), detail ? ": " : "", detail ? detail_ : "");
  last_.assign(buf, n > 0 ? static_cast<std::size_t>(n < 223 ? n : 223) : 0);
  return v;
}

void SampleValidator::release(int agent) noexcept {
  if (agent >= 0 && agent < kMaxAgents) claims_[static_cast<std::size_t>(agent)].held = false;
}

std::optional<ParticipantId> SampleValidator::owner(int agent) const noexcept {
  if (agent < 0 || agent >= kMaxAgents || !claims_[static_cast<std::size_t>(agent)].held) return std::nullopt;
  return claims_[static_cast<std::size_t>(agent)].who;
}

std::uint64_t SampleValidator::rejected_from(int agent) const noexcept {
  return agent >= 0 && agent < kMaxAgents ? rejected_from_[static_cast<std::size_t>(agent)] : 0;
}

}  // namespace reflex::team
