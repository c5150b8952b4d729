// RtdbStore: the bridge's ItemStore over the local RTDB (reflex::rtdb::Rtdb), and the TeamSchema
// taken from the RTDB's own item table, so bridge and RTDB can never disagree on ids or sizes.
#pragma once

#include "linux_side/rtdb/rtdb.hpp"
#include "linux_side/team/item_store.hpp"
#include "linux_side/team/sample_check.hpp"

namespace reflex::team {

class RtdbStore final : public ItemStore {
 public:
  explicit RtdbStore(rtdb::Rtdb& db) noexcept : db_(db) {}
  std::optional<OwnSample> read_own(int id, std::span<std::byte> out) noexcept override {
    auto r = db_.get_raw(db_.self(), id, out);
    if (!r) return std::nullopt;
    return OwnSample{r->age, r->version};
  }
  bool write_remote(int agent, int id, std::span<const std::byte> bytes, Duration age_at_sender) noexcept override {
    return db_.write_remote(agent, id, bytes.data(), bytes.size(), age_at_sender).has_value();
  }

 private:
  rtdb::Rtdb& db_;
};

/// [non-rt] Every agent's shared items (ids, names, sizes, periods) as the RTDB stores them.
inline TeamSchema schema_from_rtdb(const rtdb::Rtdb& db, std::string team) {
  TeamSchema s;
  s.team = std::move(team);
  s.item_count = db.item_count();
  for (const auto& a : db.agents()) {
    AgentSchema as;
    as.name = a.name;
    for (const auto& it : db.items(a.id))
      if (it.shared) as.shared.push_back({it.id, it.name, it.size, std::chrono::milliseconds(it.period_ms)});
    s.agents.push_back(std::move(as));
  }
  return s;
}

/// [non-rt] The same from a parsed rtdb.conf (sizes resolved), for members without a region
/// (reflex-monitor).
inline TeamSchema schema_from_config(const rtdb::Config& cfg, std::string team) {
  TeamSchema s;
  s.team = std::move(team);
  s.item_count = static_cast<int>(cfg.items.size());
  for (const auto& a : cfg.agents) {
    AgentSchema as;
    as.name = a.name;
    for (int id : a.shared) {
      const auto& it = cfg.items[static_cast<std::size_t>(id)];
      as.shared.push_back({id, it.name, it.size, std::chrono::milliseconds(it.period_ms)});
    }
    s.agents.push_back(std::move(as));
  }
  return s;
}

}  // namespace reflex::team
