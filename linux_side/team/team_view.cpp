// TeamView model and snapshot; see team_view.hpp (the terminal rendering is in team_view_render.cpp).
#include "linux_side/team/team_view.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "linux_side/team/item_json.hpp"

namespace reflex::team {

Result<std::unique_ptr<TeamView>> TeamView::create(const TeamConfig& cfg, TeamSchema schema, ViewBounds bounds) {
  if (schema.agents.size() > static_cast<std::size_t>(kMaxAgents))
    return fail(Errc::invalid_argument, "monitor: more than " + std::to_string(kMaxAgents) + " agents in rtdb.conf");
  TeamDdsOptions o;
  o.write = false;
  auto dds = TeamDds::create(cfg, o);
  if (!dds) return Unexpected<Error>{dds.error()};
  return std::unique_ptr<TeamView>(new TeamView(cfg, std::move(schema), std::move(bounds), std::move(*dds)));
}

std::unique_ptr<TeamView> TeamView::create_offline(const TeamConfig& cfg, TeamSchema schema, ViewBounds bounds) {
  if (schema.agents.size() > static_cast<std::size_t>(kMaxAgents)) schema.agents.resize(kMaxAgents);
  return std::unique_ptr<TeamView>(new TeamView(cfg, std::move(schema), std::move(bounds), nullptr));
}

TeamView::TeamView(const TeamConfig& cfg, TeamSchema schema, ViewBounds bounds, std::unique_ptr<TeamDds> dds)
    : cfg_(cfg),
      schema_(std::move(schema)),
      bounds_(std::move(bounds)),
      dds_(std::move(dds)),
      validator_(schema_, -1, dds_ ? dds_->participant_id() : ParticipantId{}, cfg.lease,
                 Plausibility{std::chrono::hours(24), cfg.max_clock_skew}),
      started_(Clock::now()) {
  reset();
}

void TeamView::reset() {
  agents_.assign(schema_.agents.size(), ViewAgent{});
  for (std::size_t a = 0; a < agents_.size(); ++a) {
    agents_[a].items.resize(schema_.agents[a].shared.size());
    agents_[a].lease = cfg_.lease;
    agents_[a].cycle = cfg_.period;
  }
}

void TeamView::poll(Duration max_wait) {
  if (!dds_) return;
  dds_attach_t trig[2];
  const dds_return_t n = dds_waitset_wait(dds_->waitset(), trig, 2, std::chrono::duration_cast<std::chrono::nanoseconds>(max_wait).count());
  for (dds_return_t i = 0; i < n; ++i) {  // only the readers that fired
    if (static_cast<dds_entity_t>(trig[i]) == dds_->beacon_reader()) take_beacons();
    else if (static_cast<dds_entity_t>(trig[i]) == dds_->item_reader()) take_items();
  }
  check_leases(now());
}

void TeamView::mark_lost(std::size_t a) {
  auto& ag = agents_[a];
  if (!ag.alive) return;
  ag.alive = false;
  ++ag.losses;
  ag.rank = -1;  // a lost agent holds no slot
  ag.alive_count = 0;
  ag.rx_link.reset_sequence();
  validator_.release(static_cast<int>(a));
}

void TeamView::check_leases(TimePoint now) {
  for (std::size_t a = 0; a < agents_.size(); ++a)
    if (agents_[a].alive && now - agents_[a].last_seen > agents_[a].lease) mark_lost(a);
}

void TeamView::take_beacons() {
  take_each<reflex_team_Beacon>(dds_->beacon_reader(), [&](const reflex_team_Beacon& b, const dds_sample_info_t& info, TimePoint rx, dds_time_t wall) {
    if (!info.valid_data) {
      if (info.instance_state != DDS_IST_ALIVE && b.agent < agents_.size() && agents_[b.agent].alive &&
          rx - agents_[b.agent].last_seen > cfg_.period)
        mark_lost(b.agent);  // writer gone (clean exit) and silent
      return;
    }
    if (sink_) sink_->on_beacon(b, info.source_timestamp, wall);
    const auto m = dds_->meta_of(b, info, wall);
    if (!m || validator_.check(*m, rx)) return;
    accept_beacon(b, rx);
  });
}

void TeamView::take_items() {
  take_each<reflex_team_RtdbItem>(dds_->item_reader(), [&](const reflex_team_RtdbItem& s, const dds_sample_info_t& info, TimePoint rx, dds_time_t wall) {
    if (!info.valid_data) return;
    if (sink_) sink_->on_item(s, info.source_timestamp, wall);
    const auto m = dds_->meta_of(s, info, wall);
    if (!m || validator_.check(*m, rx)) return;
    accept_item(s, rx);
  });
}

namespace {
SampleMeta offline_meta(std::optional<Duration> skew) {
  SampleMeta m;
  m.has_source_time = skew.has_value();
  if (skew) m.source_skew = *skew;
  return m;
}
}  // namespace

void TeamView::ingest_beacon(const reflex_team_Beacon& b, TimePoint rx, std::optional<Duration> source_skew) {
  check_leases(rx);
  SampleMeta m = offline_meta(source_skew);
  m.team = bounded(b.team, sizeof b.team);
  m.agent = b.agent;
  m.agent_name = bounded(b.agent_name, sizeof b.agent_name);
  if (m.agent_name.empty()) m.agent_name = "?";
  if (validator_.check(m, rx)) return;
  accept_beacon(b, rx);
}

void TeamView::ingest_item(const reflex_team_RtdbItem& s, TimePoint rx, std::optional<Duration> source_skew) {
  check_leases(rx);
  SampleMeta m = offline_meta(source_skew);
  m.team = bounded(s.team, sizeof s.team);
  m.agent = s.agent;
  m.is_item = true;
  m.item = s.item;
  m.payload_size = s.payload._length;
  m.has_age = true;
  m.age_ms = s.age_ms;
  m.age_us_rem = s.age_us_rem;
  if (validator_.check(m, rx)) return;
  accept_item(s, rx);
}

void TeamView::accept_beacon(const reflex_team_Beacon& b, TimePoint rx) {
  auto& ag = agents_[b.agent];
  ag.seen = ag.alive = true;
  ag.last_seen = rx;
  ag.rank = b.rank;
  ag.alive_count = b.alive_count;
  ag.burst = b.burst;
  ag.alive_mask = b.alive_mask;
  ag.lease = std::chrono::microseconds(b.lease_us);
  ag.cycle = b.cycle_us ? Duration(std::chrono::microseconds(b.cycle_us)) : cfg_.period;
  ag.own_late_us = b.own_late_us;
  ag.own_late.add(std::chrono::microseconds(b.own_late_us));
  ag.accepted = b.accepted;
  for (std::size_t r = 0; r < kRejectKinds; ++r) ag.rejected[r] = b.rejected[r];
  for (std::size_t k = 0; k < ag.links.size(); ++k) ag.links[k] = b.links[k];
  ag.rx_link.on_beacon(rx, b.burst, b.tx_us);
  ++ag.bursts_seen;
  // Offset of this send from its ideal slot against the team's phase (latest send of each agent
  // alive within the last cycle), its lateness taken out (the monitor has no round trip to it).
  const Duration cycle = ag.cycle;
  std::vector<ObservedSend> sends;
  std::size_t me = 0;
  for (std::size_t a = 0; a < agents_.size(); ++a) {
    const auto& x = agents_[a];
    if (!x.alive || rx - x.last_seen > cycle || x.cycle != cycle) continue;
    if (a == b.agent) me = sends.size();
    sends.push_back({static_cast<int>(a), x.rank, x.alive_count, x.last_seen - std::chrono::microseconds(std::max(0, x.own_late_us))});
  }
  std::vector<Duration> off(sends.size());
  team_slot_offsets(sends, cycle, off);
  if (sends.size() > 1) {
    const Duration abs = off[me].count() < 0 ? -off[me] : off[me];
    ag.offset = off[me];
    ag.recent_abs_ns = ag.abs_offset.count() == 0 ? static_cast<double>(abs.count()) : 0.9 * ag.recent_abs_ns + 0.1 * static_cast<double>(abs.count());
    ag.abs_offset.add(abs);
  }
}

void TeamView::accept_item(const reflex_team_RtdbItem& s, TimePoint rx) {
  auto& ag = agents_[s.agent];
  if (ag.alive) ag.last_seen = rx;  // a sign of life
  ag.rx_link.on_item(s.burst);
  const auto& shared = schema_.agents[s.agent].shared;
  for (std::size_t k = 0; k < shared.size(); ++k) {
    if (shared[k].id != s.item) continue;
    auto& it = ag.items[k];
    const Duration age = std::chrono::milliseconds(s.age_ms) + std::chrono::microseconds(s.age_us_rem);
    const TimePoint written = rx - age;
    ++it.receptions;
    // A new value: the sender's write count moved (a re-send carries the same version).
    if (!it.seen || s.version != it.version) {
      if (it.seen && it.updates > 0) {
        const double dt = to_ms(written - it.last_written);
        it.interval_ewma_ms = it.updates > 1 ? 0.8 * it.interval_ewma_ms + 0.2 * dt : dt;
      }
      ++it.updates;
      it.last_written = written;
      it.version = s.version;
    }
    it.seen = true;
    it.last_rx = rx;
    it.age_at_rx = age;
    it.value.assign(reinterpret_cast<const std::byte*>(s.payload._buffer), reinterpret_cast<const std::byte*>(s.payload._buffer) + s.payload._length);
  }
}

nlohmann::json TeamView::agent_json(std::size_t a, TimePoint now, nlohmann::json& oob) const {
  using nlohmann::json;
  const auto& ag = agents_[a];
  const auto& sa = schema_.agents[a];
  json x{{"name", sa.name}, {"number", a}, {"seen", ag.seen}, {"alive", ag.alive}, {"losses", ag.losses}};
  if (ag.seen) {
    const double cycle_ms = to_ms(ag.cycle);
    const double slot_ms = cycle_ms / std::max(ag.alive_count, 1);
    x["last_seen_ms"] = to_ms(now - ag.last_seen);
    x["lease_ms"] = to_ms(ag.lease);
    x["lease_left_ms"] = std::max(0.0, to_ms(ag.lease - (now - ag.last_seen)));
    x["rank"] = ag.rank;
    x["alive_count"] = ag.alive_count;
    x["cycle_ms"] = cycle_ms;
    x["slot_ms"] = ag.alive ? json(slot_ms) : json(nullptr);
    x["burst"] = ag.burst;
    x["bursts_seen"] = ag.bursts_seen;
    x["offset_ms"] = {{"last", to_ms(ag.offset)}, {"mean_abs", ag.abs_offset.mean_ns() / 1e6}, {"max_abs", ag.abs_offset.max_ns() / 1e6},
                      {"recent_abs", ag.recent_abs_ns / 1e6}, {"n", ag.abs_offset.count()}};
    // Where its burst falls in the cycle: its slot start plus its offset (the TDMA timeline).
    if (ag.alive) x["phase_ms"] = ag.rank * slot_ms + to_ms(ag.offset);
    x["own_late_ms"] = {{"last", ag.own_late_us / 1000.0}, {"mean", ag.own_late.mean_ns() / 1e6}, {"max", ag.own_late.max_ns() / 1e6}};
    json rej;
    std::uint64_t total = 0;
    for (std::size_t r = 0; r < kRejectKinds; ++r) {
      rej[to_string(static_cast<Reject>(r))] = ag.rejected[r];
      total += ag.rejected[r];
    }
    x["rejected"] = rej;
    x["rejected_total"] = total;
    x["accepted"] = ag.accepted;
    x["rx"] = {{"beacons", ag.rx_link.beacons()}, {"lost", ag.rx_link.lost()}, {"loss_recent", ag.rx_link.recent_loss()},
               {"samples_per_burst", ag.rx_link.samples_per_burst()}};
    json links = json::array();
    for (std::size_t k = 0; k < agents_.size() && k < ag.links.size(); ++k) {
      const auto& l = ag.links[k];
      if (k == a || !(ag.alive_mask & (1u << k)) || (l.rtt_us == 0 && l.echo_tx_us == 0)) continue;
      links.push_back({{"to", schema_.agents[k].name}, {"rtt_ms", l.rtt_us ? json(l.rtt_us / 1000.0) : json(nullptr)},
                       {"loss", l.loss_permille / 1000.0}, {"offset_ms", l.offset_us / 1000.0}});
      if (ag.alive && l.loss_permille / 1000.0 > bounds_.link_loss)
        oob.push_back({{"agent", sa.name}, {"what", "link_loss"}, {"to", schema_.agents[k].name}, {"value", l.loss_permille / 1000.0}});
    }
    x["links"] = std::move(links);
    if (!ag.alive) oob.push_back({{"agent", sa.name}, {"what", "lost"}});
    else if (std::abs(to_ms(ag.offset)) > bounds_.offset_slot_fraction * slot_ms && ag.abs_offset.count() > 0)
      oob.push_back({{"agent", sa.name}, {"what", "tdma_offset"}, {"value_ms", to_ms(ag.offset)}});
  }
  json items = json::array(), world = json::object();
  for (std::size_t k = 0; k < sa.shared.size(); ++k) {
    const auto& it = ag.items[k];
    const auto& si = sa.shared[k];
    json y{{"id", si.id}, {"name", si.name}, {"size", si.size}, {"seen", it.seen}};
    if (it.seen) {
      const double age = to_ms(it.age_at_rx + (now - it.last_rx));
      const double period = si.period.count() > 0 ? to_ms(si.period) : to_ms(cfg_.period);
      const double limit = bounds_.item_age_periods * std::max(period, to_ms(cfg_.period));
      y["age_ms"] = age;
      y["updates"] = it.updates;
      y["receptions"] = it.receptions;
      y["resends"] = it.receptions - it.updates;
      y["rate_hz"] = it.interval_ewma_ms > 0 ? 1000.0 / it.interval_ewma_ms : 0.0;
      const bool stale = !ag.alive || age > limit;
      y["stale"] = stale;
      if (stale) oob.push_back({{"agent", sa.name}, {"what", "item_age"}, {"item", si.name}, {"value_ms", age}, {"limit_ms", limit}});
      auto v = item_to_json(si.name, it.value);
      if (!v.is_null()) {
        if (si.name == "VISION_HEALTH") x["vision_health"] = v;
        else world[si.name] = {{"age_ms", age}, {"value", std::move(v)}};
      }
    }
    items.push_back(std::move(y));
  }
  x["items"] = std::move(items);
  if (!world.empty()) x["world"] = std::move(world);
  if (x.contains("vision_health")) flag_health(sa.name, x["vision_health"], oob);
  return x;
}

void TeamView::flag_health(const std::string& agent, nlohmann::json& vh, nlohmann::json& oob) const {
  const auto& sa_name = agent;
  {
    for (auto& t : vh["tasks"]) {
      const std::string name = t["name"];
      if (t["deadline_misses"].get<unsigned>()) oob.push_back({{"agent", sa_name}, {"what", "deadline_misses"}, {"task", name}, {"value", t["deadline_misses"]}});
      if (t["overruns"].get<unsigned>()) oob.push_back({{"agent", sa_name}, {"what", "overruns"}, {"task", name}, {"value", t["overruns"]}});
      if (t["skipped_frames"].get<unsigned>()) oob.push_back({{"agent", sa_name}, {"what", "skipped_frames"}, {"task", name}, {"value", t["skipped_frames"]}});
      if (auto p = bounds_.task_period.find(name); p != bounds_.task_period.end()) {
        const double lim = bounds_.interval_periods * to_ms(p->second);
        t["max_interval_limit_ms"] = lim;
        if (t["max_interval_ms"].get<double>() > lim)
          oob.push_back({{"agent", sa_name}, {"what", "max_interval"}, {"task", name}, {"value_ms", t["max_interval_ms"]}, {"limit_ms", lim}});
      }
    }
  }
}

nlohmann::json TeamView::snapshot() const {
  using nlohmann::json;
  const TimePoint t = now();
  json j;
  j["team"] = cfg_.team;
  j["domain"] = cfg_.domain;
  j["period_ms"] = to_ms(cfg_.period);
  j["uptime_s"] = to_ms(Clock::now() - started_) / 1000.0;
  j["time_s"] = to_ms(t.time_since_epoch()) / 1000.0;
  j["mode"] = dds_ ? "live" : "offline";
  json oob = json::array();
  json agents = json::array();
  for (std::size_t a = 0; a < agents_.size(); ++a) agents.push_back(agent_json(a, t, oob));
  j["agents"] = std::move(agents);
  const auto& c = validator_.counters();
  json rej;
  for (std::size_t r = 0; r < kRejectKinds; ++r) rej[to_string(static_cast<Reject>(r))] = c.by_reason[r];
  j["monitor_rejected"] = rej;
  j["monitor_last_reject"] = validator_.last_reject();
  j["out_of_bounds"] = std::move(oob);
  return j;
}

}  // namespace reflex::team
