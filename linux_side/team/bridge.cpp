// Bridge implementation; see bridge.hpp. Sample flow of one poll():
//   waitset wakes (data or our slot) -> take beacons (TDMA events, liveliness) -> take items
//   (validate, write_remote) -> lease fallback -> if our slot has come: the items, then the Beacon.
#include "linux_side/team/bridge.hpp"

#include <algorithm>
#include <cstring>
#include <sstream>

namespace reflex::team {
namespace {
std::int32_t to_us32(Duration d) {
  const auto us = std::chrono::duration_cast<std::chrono::microseconds>(d).count();
  return static_cast<std::int32_t>(std::clamp<std::int64_t>(us, INT32_MIN, INT32_MAX));
}

// Adaptive: start now (listen one round, then align on the others). Fixed phase (the control):
// every bridge sends on the boundaries of the period on this host's clock, i.e. all together.
TimePoint start_instant(const BridgeOptions& opt, Duration period) {
  const TimePoint now = Clock::now();
  if (opt.adaptive) return now;
  return TimePoint(now.time_since_epoch() - now.time_since_epoch() % period);
}
}  // namespace

Result<std::unique_ptr<Bridge>> Bridge::create(const TeamConfig& cfg, TeamSchema schema, int self, ItemStore& store,
                                               BridgeOptions opt) {
  if (schema.team != cfg.team) return fail(Errc::invalid_argument, "bridge: schema team '" + schema.team + "' differs from config team '" + cfg.team + "'");
  if (self < 0 || static_cast<std::size_t>(self) >= schema.agents.size() || self >= kMaxAgents)
    return fail(Errc::invalid_argument, "bridge: agent number " + std::to_string(self) + " is not in rtdb.conf AGENTS");
  for (const auto& a : schema.agents)
    for (const auto& it : a.shared)
      if (it.size > reflex_team_MAX_PAYLOAD)
        return fail(Errc::invalid_argument, "bridge: shared item " + it.name + " is " + std::to_string(it.size) +
                                                " bytes, more than the IDL's MAX_PAYLOAD (" + std::to_string(reflex_team_MAX_PAYLOAD) +
                                                "): keep it local or raise MAX_PAYLOAD in reflex_team.idl");
  auto dds = TeamDds::create(cfg);
  if (!dds) return Unexpected<Error>{dds.error()};
  opt.tdma.period = cfg.period;
  if (!opt.adaptive) opt.tdma.gain = 0;
  return std::unique_ptr<Bridge>(new Bridge(cfg, std::move(schema), self, store, opt, std::move(*dds)));
}

Bridge::Bridge(const TeamConfig& cfg, TeamSchema schema, int self, ItemStore& store, BridgeOptions opt,
               std::unique_ptr<TeamDds> dds)
    : cfg_(cfg),
      schema_(std::move(schema)),
      self_(self),
      store_(store),
      opt_(opt),
      dds_(std::move(dds)),
      tdma_(opt.tdma, self, start_instant(opt, cfg.period)),
      validator_(schema_, self, dds_->participant_id(), cfg.lease) {
  std::size_t biggest = 0;
  for (const auto& it : schema_.agents[static_cast<std::size_t>(self_)].shared) biggest = std::max(biggest, it.size);
  buf_.resize(std::max<std::size_t>(biggest, 1));
  agents_[static_cast<std::size_t>(self_)].alive = true;
}

void Bridge::poll(Duration max_wait) {
  TimePoint now = Clock::now();
  if (now < tdma_.next_send()) {
    const Duration wait = std::min(max_wait, tdma_.next_send() - now);
    dds_attach_t triggered[2];
    dds_waitset_wait(dds_->waitset(), triggered, 2, std::chrono::duration_cast<std::chrono::nanoseconds>(wait).count());
  }
  take_beacons();
  take_items();
  now = Clock::now();
  check_timeouts(now);
  if (now >= tdma_.next_send()) send_burst(now);
}

void Bridge::update_alive() {
  int list[kMaxAgents];
  std::size_t n = 0;
  for (int a = 0; a < kMaxAgents; ++a)
    if (agents_[static_cast<std::size_t>(a)].alive) list[n++] = a;
  tdma_.set_alive(std::span<const int>(list, n));
}

void Bridge::mark_lost(int agent) {
  auto& st = agents_[static_cast<std::size_t>(agent)];
  if (!st.alive || agent == self_) return;
  st.alive = false;
  ++st.losses;
  validator_.release(agent);
  update_alive();
}

void Bridge::check_timeouts(TimePoint now) {
  // Fallback to DDS liveliness: a writer that announced an infinite lease, or a liveliness change
  // we missed, still cannot keep an agent alive for more than two leases of silence.
  for (int a = 0; a < kMaxAgents; ++a) {
    const auto& st = agents_[static_cast<std::size_t>(a)];
    if (a != self_ && st.alive && now - st.last_seen > 2 * cfg_.lease) mark_lost(a);
  }
}

void Bridge::take_beacons() {
  take_each<reflex_team_Beacon>(dds_->beacon_reader(), [&](const reflex_team_Beacon& b, const dds_sample_info_t& info, TimePoint rx) {
    if (!info.valid_data) {
      // Instance (= agent) has no live writer any more: lease expired or the writer left.
      if (info.instance_state != DDS_IST_ALIVE && b.agent < kMaxAgents) mark_lost(b.agent);
      return;
    }
    const auto m = dds_->meta_of(b, info);
    if (!m || validator_.check(*m, rx)) return;
    ++stats_.beacons_received;
    auto& st = agents_[b.agent];
    st.last_seen = rx;
    st.burst = b.burst;
    st.claimed_rank = b.rank;
    st.claimed_alive = b.alive_count;
    if (!st.alive) {
      st.alive = true;
      ++st.joins;
      update_alive();
    }
    // The sender's ideal instant: reception minus the lateness it reports (transit, ~0.1 ms on
    // loopback, stays in). Implausible claims (beyond half a round) are used raw.
    const auto late = std::chrono::microseconds(b.own_late_us);
    const bool plausible = late.count() >= 0 && late < cfg_.period / 2;
    tdma_.on_observed_send(b.agent, plausible ? rx - late : rx);
  });
}

void Bridge::take_items() {
  take_each<reflex_team_RtdbItem>(dds_->item_reader(), [&](const reflex_team_RtdbItem& s, const dds_sample_info_t& info, TimePoint rx) {
    if (!info.valid_data) return;
    const auto m = dds_->meta_of(s, info);
    if (!m || validator_.check(*m, rx)) return;
    const Duration age = std::chrono::milliseconds(s.age_ms) + std::chrono::microseconds(std::min<unsigned>(s.age_us_rem, 999));
    const auto bytes = std::span<const std::byte>(reinterpret_cast<const std::byte*>(s.payload._buffer), s.payload._length);
    if (store_.write_remote(s.agent, s.item, bytes, age)) {
      ++stats_.items_received;
      ++agents_[s.agent].items_received;
    } else {
      ++stats_.store_failures;
    }
  });
}

void Bridge::send_burst(TimePoint now) {
  reflex_team_Beacon b;
  std::memset(&b, 0, sizeof b);
  b.agent = static_cast<std::uint8_t>(self_);
  std::snprintf(b.team, sizeof b.team, "%s", cfg_.team.c_str());
  std::snprintf(b.agent_name, sizeof b.agent_name, "%s", schema_.agents[static_cast<std::size_t>(self_)].name.c_str());
  b.burst = burst_;
  b.rank = static_cast<std::uint16_t>(tdma_.rank());
  b.alive_count = static_cast<std::uint16_t>(tdma_.alive_count());
  for (int a = 0; a < kMaxAgents; ++a)
    if (tdma_.alive(a)) b.alive_mask |= 1u << a;
  b.period_us = static_cast<std::uint32_t>(std::chrono::duration_cast<std::chrono::microseconds>(cfg_.period).count());
  b.lease_us = static_cast<std::uint32_t>(std::chrono::duration_cast<std::chrono::microseconds>(cfg_.lease).count());
  const auto& own = schema_.agents[static_cast<std::size_t>(self_)].shared;
  b.items = static_cast<std::uint16_t>(own.size());
  for (int a = 0; a < kMaxAgents && a < static_cast<int>(reflex_team_MAX_AGENTS); ++a)
    if (a != self_ && tdma_.alive(a)) b.offset_us[a] = to_us32(tdma_.offsets(a).last);
  const auto& c = validator_.counters();
  b.accepted = c.accepted;
  for (std::size_t r = 0; r < kRejectKinds; ++r) b.rejected[r] = c.by_reason[r];

  reflex_team_RtdbItem s;
  std::memset(&s, 0, sizeof s);
  s.agent = static_cast<std::uint8_t>(self_);
  std::snprintf(s.team, sizeof s.team, "%s", cfg_.team.c_str());
  s.burst = burst_;
  for (const auto& it : own) {
    const auto out = std::span<std::byte>(buf_.data(), it.size);
    const auto age = store_.read_own(it.id, out);
    if (!age) continue;
    const auto us = std::max<std::int64_t>(0, std::chrono::duration_cast<std::chrono::microseconds>(*age).count());
    s.item = static_cast<std::uint16_t>(it.id);
    s.age_ms = static_cast<std::uint32_t>(std::min<std::int64_t>(us / 1000, UINT32_MAX));
    s.age_us_rem = static_cast<std::uint16_t>(us % 1000);
    s.payload._buffer = reinterpret_cast<std::uint8_t*>(buf_.data());
    s.payload._length = static_cast<std::uint32_t>(it.size);
    s.payload._maximum = static_cast<std::uint32_t>(it.size);
    s.payload._release = false;
    if (dds_write(dds_->item_writer(), &s) == DDS_RETCODE_OK) ++stats_.items_sent;
  }
  // The beacon closes the burst: team-mates take its arrival as our send event (every agent's
  // bursts end the same way, so the TDMA offsets compare) and the items, sent first, reach the
  // receivers' RTDBs without queuing behind it.
  // Lateness of this beacon against our ideal instant (scheduling delay + the items before it):
  // receivers subtract it, so they re-synchronise on our schedule, not on our noise.
  b.own_late_us = to_us32(Clock::now() - tdma_.next_send());
  dds_write(dds_->beacon_writer(), &b);
  tdma_.on_sent(now);
  ++burst_;
  ++stats_.bursts;
}

nlohmann::json Bridge::status_json() const {
  using nlohmann::json;
  const TimePoint now = Clock::now();
  json j;
  j["agent"] = schema_.agents[static_cast<std::size_t>(self_)].name;
  j["team"] = cfg_.team;
  j["domain"] = cfg_.domain;
  j["burst"] = burst_;
  j["rank"] = tdma_.rank();
  j["alive_count"] = tdma_.alive_count();
  j["slot_ms"] = to_ms(tdma_.slot());
  j["period_ms"] = to_ms(cfg_.period);
  j["lease_ms"] = to_ms(cfg_.lease);
  j["recomputations"] = tdma_.recomputations();
  j["own_late_ms"] = {{"mean", tdma_.own_lateness().mean_ns() / 1e6}, {"max", tdma_.own_lateness().max_ns() / 1e6}};
  j["adjust_total_ms"] = to_ms(tdma_.total_adjustment());
  json agents = json::array();
  for (std::size_t a = 0; a < schema_.agents.size() && a < static_cast<std::size_t>(kMaxAgents); ++a) {
    const auto& st = agents_[a];
    const auto& off = tdma_.offsets(static_cast<int>(a));
    json x{{"name", schema_.agents[a].name}, {"number", a}, {"alive", st.alive}, {"self", static_cast<int>(a) == self_},
           {"rank", tdma_.rank_of(static_cast<int>(a))}, {"joins", st.joins}, {"losses", st.losses},
           {"items_received", st.items_received}, {"rejected_from", validator_.rejected_from(static_cast<int>(a))}};
    if (static_cast<int>(a) != self_ && st.last_seen.time_since_epoch().count() != 0) {
      x["last_seen_ms"] = to_ms(now - st.last_seen);
      x["offset_ms"] = {{"last", to_ms(off.last)}, {"mean", off.offset.mean_ns() / 1e6},
                        {"mean_abs", off.abs_offset.mean_ns() / 1e6}, {"max_abs", off.abs_offset.max_ns() / 1e6},
                        {"n", off.offset.count()}};
    }
    agents.push_back(std::move(x));
  }
  j["agents"] = std::move(agents);
  json rej;
  const auto& c = validator_.counters();
  for (std::size_t r = 0; r < kRejectKinds; ++r) rej[to_string(static_cast<Reject>(r))] = c.by_reason[r];
  j["rejected"] = std::move(rej);
  j["rejected_total"] = c.total_rejected();
  j["accepted"] = c.accepted;
  j["last_reject"] = validator_.last_reject();
  j["items_sent"] = stats_.items_sent;
  j["items_received"] = stats_.items_received;
  j["store_failures"] = stats_.store_failures;
  return j;
}

std::string Bridge::status_table() const {
  const auto j = status_json();
  std::ostringstream o;
  char line[256];
  std::snprintf(line, sizeof line, "reflex-bridge %s  team %s  burst %u  slot %d/%d (%.1f ms)  sent %llu  received %llu  rejected %llu\n",
                j["agent"].get<std::string>().c_str(), cfg_.team.c_str(), burst_, tdma_.rank(), tdma_.alive_count(),
                to_ms(tdma_.slot()), static_cast<unsigned long long>(stats_.items_sent),
                static_cast<unsigned long long>(stats_.items_received),
                static_cast<unsigned long long>(validator_.counters().total_rejected()));
  o << line;
  o << "  agent         alive rank  last seen   offset(last/mean|abs|/max) ms   joins losses\n";
  for (const auto& a : j["agents"]) {
    const bool seen = a.contains("last_seen_ms");
    char last[32] = "-", off[64] = "          -";
    if (seen) {
      std::snprintf(last, sizeof last, "%d ms", static_cast<int>(a["last_seen_ms"].get<double>()));
      std::snprintf(off, sizeof off, "%7.2f /%6.2f /%7.2f", a["offset_ms"]["last"].get<double>(),
                    a["offset_ms"]["mean_abs"].get<double>(), a["offset_ms"]["max_abs"].get<double>());
    }
    std::snprintf(line, sizeof line, "  %-12s  %-5s %4d  %9s   %-28s    %5llu %6llu\n", a["name"].get<std::string>().c_str(),
                  a["self"].get<bool>() ? "self" : (a["alive"].get<bool>() ? "yes" : "no"), a["rank"].get<int>(), last, off,
                  static_cast<unsigned long long>(a["joins"].get<std::uint64_t>()),
                  static_cast<unsigned long long>(a["losses"].get<std::uint64_t>()));
    o << line;
  }
  if (validator_.counters().total_rejected()) o << "  last refused: " << validator_.last_reject() << "\n";
  return o.str();
}

}  // namespace reflex::team
