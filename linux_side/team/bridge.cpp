// Bridge implementation; see bridge.hpp. Sample flow:
//   receive thread (listener of the reader that fired): take -> validate -> items: write_remote
//     with age + transit; beacons: liveliness, round trip from the echo, TDMA observation (wakes
//     the owner thread when our slot moved earlier or the team changed)
//   owner thread, poll(): sleep until the next deadline -> time out the silent -> if our slot has
//     come: the due items, then the Beacon, one batched burst (dds_write_flush)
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
std::uint32_t to_us32u(Duration d) {
  const auto us = std::chrono::duration_cast<std::chrono::microseconds>(d).count();
  return static_cast<std::uint32_t>(std::clamp<std::int64_t>(us, 0, UINT32_MAX));
}
std::uint64_t stamp_us(TimePoint t) {
  return static_cast<std::uint64_t>(std::chrono::duration_cast<std::chrono::microseconds>(t.time_since_epoch()).count());
}
TimePoint from_stamp_us(std::uint64_t us) {
  return TimePoint(std::chrono::duration_cast<Duration>(std::chrono::microseconds(static_cast<std::int64_t>(us))));
}

// Adaptive: start now (listen one cycle, then align on the others). Fixed phase (the control):
// every bridge sends on the boundaries of the cycle on this host's clock, i.e. all together.
TimePoint start_instant(const BridgeOptions& opt, Duration cycle) {
  const TimePoint now = Clock::now();
  if (opt.adaptive) return now;
  return TimePoint(now.time_since_epoch() - now.time_since_epoch() % cycle);
}

constexpr Duration kMinCycle = std::chrono::milliseconds(10);
}  // namespace

Duration tdma_cycle(Duration period, const TeamSchema& schema) noexcept {
  Duration shortest = period;
  for (const auto& a : schema.agents)
    for (const auto& it : a.shared)
      if (it.period.count() > 0) shortest = std::min(shortest, it.period);
  std::int64_t k = (period.count() + shortest.count() - 1) / shortest.count();
  k = std::clamp<std::int64_t>(k, 1, std::max<std::int64_t>(1, period / kMinCycle));
  return period / k;
}

std::vector<ItemCadence> item_cadence(const TeamSchema& schema, int agent, Duration period, Duration cycle) {
  std::vector<ItemCadence> out;
  for (const auto& it : schema.agents[static_cast<std::size_t>(agent)].shared) {
    const Duration p = it.period.count() > 0 ? it.period : period;
    // Sent at least as often as its period: every floor(p / cycle) cycles.
    out.push_back({it.id, it.size, static_cast<std::uint32_t>(std::max<std::int64_t>(1, p / cycle))});
  }
  return out;
}

Result<std::unique_ptr<Bridge>> Bridge::create(const TeamConfig& cfg, TeamSchema schema, int self, ItemStore& store,
                                               BridgeOptions opt) {
  if (schema.team != cfg.team) return fail(Errc::invalid_argument, "bridge: schema team '" + schema.team + "' differs from config team '" + cfg.team + "'");
  if (self < 0 || static_cast<std::size_t>(self) >= schema.agents.size() || self >= kMaxAgents)
    return fail(Errc::invalid_argument, "bridge: agent number " + std::to_string(self) + " is not in rtdb.conf AGENTS");
  for (const auto& a : schema.agents)
    for (const auto& it : a.shared)
      if (it.size > kMaxPayload)
        return fail(Errc::invalid_argument, "bridge: shared item " + it.name + " is " + std::to_string(it.size) +
                                                " bytes, more than the IDL's payload bound (" + std::to_string(kMaxPayload) +
                                                "): keep it local or raise the bound in reflex_team.idl and kMaxPayload");
  TeamDdsOptions dopt;
  dopt.waitset = false;
  dopt.write_batch = true;
  auto dds = TeamDds::create(cfg, dopt);
  if (!dds) return Unexpected<Error>{dds.error()};
  const Duration cycle = tdma_cycle(cfg.period, schema);
  opt.tdma.period = cycle;
  if (!opt.adaptive) opt.tdma.gain = 0;
  std::unique_ptr<Bridge> b(new Bridge(cfg, std::move(schema), self, store, std::move(opt), std::move(*dds), cycle));
  if (auto r = b->dds_->set_listeners(b.get(), &Bridge::on_items, &Bridge::on_beacons); !r) return Unexpected<Error>{r.error()};
  return b;
}

Bridge::Bridge(const TeamConfig& cfg, TeamSchema schema, int self, ItemStore& store, BridgeOptions opt,
               std::unique_ptr<TeamDds> dds, Duration cycle)
    : cfg_(cfg),
      schema_(std::move(schema)),
      self_(self),
      store_(store),
      opt_(std::move(opt)),
      cycle_(cycle),
      cadence_(item_cadence(schema_, self, cfg.period, cycle)),
      tdma_(opt_.tdma, self, start_instant(opt_, cycle)),
      validator_(schema_, self, dds->participant_id(), cfg.lease, Plausibility{std::chrono::hours(24), cfg.max_clock_skew}),
      dds_(std::move(dds)) {
  std::size_t biggest = 0;
  for (const auto& c : cadence_) biggest = std::max(biggest, c.size);
  buf_.resize(std::max<std::size_t>(biggest, 1));
  agents_[static_cast<std::size_t>(self_)].alive = true;
}

Bridge::~Bridge() {
  if (dds_) dds_->clear_listeners();  // before any member a callback touches goes away
}

void Bridge::on_items(dds_entity_t, void* arg) { static_cast<Bridge*>(arg)->take_items(); }
void Bridge::on_beacons(dds_entity_t, void* arg) { static_cast<Bridge*>(arg)->take_beacons(); }

void Bridge::wake() {
  woken_ = true;
  cv_.notify_one();
}

TimePoint Bridge::next_deadline(TimePoint now, Duration max_wait) const {
  TimePoint t = std::min(now + max_wait, tdma_.next_send());
  if (grace_until_ > now) t = std::min(t, grace_until_);
  const Duration confirm = cycle_ * 3 / 2;
  for (int a = 0; a < kMaxAgents; ++a) {
    const auto& st = agents_[static_cast<std::size_t>(a)];
    if (a != self_ && st.alive) t = std::min(t, st.last_seen + (st.dds_not_alive ? confirm : cfg_.lease));
  }
  return t;
}

void Bridge::poll(Duration max_wait) {
  std::unique_lock lk(mu_);
  const TimePoint begin = Clock::now();
  for (;;) {
    woken_ = false;
    const TimePoint now = Clock::now();
    const TimePoint until = next_deadline(now, max_wait - (now - begin));
    if (now >= until) break;
    cv_.wait_for(lk, until - now, [this] { return woken_; });
  }
  ++stats_.wakeups;
  const TimePoint now = Clock::now();
  // Stalled for more than two cycles (descheduled, suspended)? What team-mates sent meanwhile may
  // still wait in the socket for the receive thread: no "lost" before it has had a moment.
  if (last_poll_.time_since_epoch().count() != 0 && now - last_poll_ > 2 * cycle_) {
    ++stats_.stalls;
    grace_until_ = now + cycle_ / 4;
  }
  last_poll_ = now;
  if (now >= grace_until_) check_timeouts(now);
  const bool due = now >= tdma_.next_send();
  if (due) stats_.wake_late.add(now - tdma_.next_send());
  lk.unlock();
  if (due) send_burst(now);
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
  st.dds_not_alive = false;
  ++st.losses;
  validator_.release(agent);
  links_[static_cast<std::size_t>(agent)].reset_sequence();
  update_alive();
}

void Bridge::check_timeouts(TimePoint now) {
  // Lost = no sign of life (valid beacon or item) for a lease; or DDS said its writer is gone
  // (deleted: a clean exit) and it has been silent for a cycle and a half since.
  const Duration confirm = cycle_ * 3 / 2;
  for (int a = 0; a < kMaxAgents; ++a) {
    const auto& st = agents_[static_cast<std::size_t>(a)];
    if (a == self_ || !st.alive) continue;
    const Duration silent = now - st.last_seen;
    if (silent >= cfg_.lease || (st.dds_not_alive && silent >= confirm)) mark_lost(a);
  }
}

void Bridge::take_beacons() {
  take_each<reflex_team_Beacon>(dds_->beacon_reader(), [&](const reflex_team_Beacon& b, const dds_sample_info_t& info, TimePoint rx, dds_time_t wall) {
    std::lock_guard lk(mu_);
    on_beacon(b, info, rx, wall);
  });
}

void Bridge::on_beacon(const reflex_team_Beacon& b, const dds_sample_info_t& info, TimePoint rx, dds_time_t wall) {
  if (!info.valid_data) {
    // Instance (= agent) has no live writer any more: deleted (clean exit) or, after twice our
    // lease, expired. Confirmed by silence in check_timeouts().
    if (info.instance_state != DDS_IST_ALIVE && b.agent < kMaxAgents && agents_[b.agent].alive) {
      agents_[b.agent].dds_not_alive = true;
      wake();
    }
    return;
  }
  const auto m = dds_->meta_of(b, info, wall);
  if (!m || validator_.check(*m, rx)) return;
  ++stats_.beacons_received;
  auto& st = agents_[b.agent];
  st.last_seen = st.last_beacon = rx;
  st.dds_not_alive = false;
  st.burst = b.burst;
  st.claimed_rank = b.rank;
  st.claimed_alive = b.alive_count;
  auto& link = links_[b.agent];
  link.on_beacon(rx, b.burst, b.tx_us);
  const auto& echo = b.links[self_];
  if (echo.echo_tx_us != 0) link.on_echo(from_stamp_us(echo.echo_tx_us), std::chrono::microseconds(echo.echo_hold_us), rx, cfg_.lease);
  if (!st.alive) {
    st.alive = true;
    ++st.joins;
    update_alive();
    wake();
  }
  // The sender's ideal instant: reception minus the one-way transit (half the round trip) minus
  // the lateness it reports. An implausible lateness claim (negative, beyond half a cycle) is
  // not subtracted.
  const auto late = std::chrono::microseconds(b.own_late_us);
  const bool plausible = late.count() >= 0 && late < cycle_ / 2;
  const TimePoint before = tdma_.next_send();
  tdma_.on_observed_send(b.agent, rx - link.transit() - (plausible ? std::chrono::duration_cast<Duration>(late) : Duration{0}));
  if (tdma_.next_send() < before) wake();
}

void Bridge::take_items() {
  take_each<reflex_team_RtdbItem>(dds_->item_reader(), [&](const reflex_team_RtdbItem& s, const dds_sample_info_t& info, TimePoint rx, dds_time_t wall) {
    if (!info.valid_data) return;
    std::lock_guard lk(mu_);
    const auto m = dds_->meta_of(s, info, wall);
    if (!m || validator_.check(*m, rx)) return;
    auto& st = agents_[s.agent];
    if (st.alive) st.last_seen = rx;  // a sign of life; joining takes a beacon (its slot)
    auto& link = links_[s.agent];
    link.on_item(s.burst);
    // Age at the sender (validated: remainder 0..999 us) plus the transit to us.
    const Duration age = std::chrono::milliseconds(s.age_ms) + std::chrono::microseconds(s.age_us_rem) + link.transit();
    const auto bytes = std::span<const std::byte>(reinterpret_cast<const std::byte*>(s.payload._buffer), s.payload._length);
    if (store_.write_remote(s.agent, s.item, bytes, age)) {
      ++stats_.items_received;
      ++st.items_received;
    } else {
      ++stats_.store_failures;
    }
  });
}

void Bridge::fill_beacon(reflex_team_Beacon& b) const {
  b.agent = static_cast<std::uint8_t>(self_);
  std::snprintf(b.team, sizeof b.team, "%s", cfg_.team.c_str());
  std::snprintf(b.agent_name, sizeof b.agent_name, "%s", schema_.agents[static_cast<std::size_t>(self_)].name.c_str());
  b.rank = static_cast<std::uint16_t>(tdma_.rank());
  b.alive_count = static_cast<std::uint16_t>(tdma_.alive_count());
  for (int a = 0; a < kMaxAgents; ++a)
    if (tdma_.alive(a)) b.alive_mask |= 1u << a;
  b.period_us = to_us32u(cfg_.period);
  b.cycle_us = to_us32u(cycle_);
  b.lease_us = to_us32u(cfg_.lease);
  for (int a = 0; a < kMaxAgents; ++a) {
    if (a == self_) continue;
    const auto& l = links_[static_cast<std::size_t>(a)];
    auto& out = b.links[a];
    if (tdma_.alive(a)) out.offset_us = to_us32(tdma_.offsets(a).last);
    out.echo_tx_us = l.echo_tx_us();
    if (const auto r = l.rtt()) out.rtt_us = to_us32u(*r);
    out.loss_permille = static_cast<std::uint16_t>(std::clamp(l.recent_loss() * 1000.0, 0.0, 1000.0));
  }
  const auto& c = validator_.counters();
  b.accepted = c.accepted;
  for (std::size_t r = 0; r < kRejectKinds; ++r) b.rejected[r] = c.by_reason[r];
}

void Bridge::send_burst(TimePoint woke) {
  if (opt_.before_burst) opt_.before_burst();
  reflex_team_RtdbItem s;
  std::memset(&s, 0, sizeof s);
  s.agent = static_cast<std::uint8_t>(self_);
  std::snprintf(s.team, sizeof s.team, "%s", cfg_.team.c_str());
  s.burst = burst_;
  std::uint16_t items = 0;
  std::uint64_t failures = 0;
  for (const auto& c : cadence_) {
    if (burst_ % c.every != 0) continue;
    const auto out = std::span<std::byte>(buf_.data(), c.size);
    const auto own = store_.read_own(c.id, out);
    if (!own) continue;
    const auto us = std::max<std::int64_t>(0, std::chrono::duration_cast<std::chrono::microseconds>(own->age).count());
    s.item = static_cast<std::uint16_t>(c.id);
    s.age_ms = static_cast<std::uint32_t>(std::min<std::int64_t>(us / 1000, UINT32_MAX));
    s.age_us_rem = static_cast<std::uint16_t>(us % 1000);
    s.version = own->version;
    s.payload._buffer = reinterpret_cast<std::uint8_t*>(buf_.data());
    s.payload._length = static_cast<std::uint32_t>(c.size);
    s.payload._maximum = static_cast<std::uint32_t>(c.size);
    s.payload._release = false;
    if (dds_write(dds_->item_writer(), &s) == DDS_RETCODE_OK) ++items;
    else ++failures;
  }
  // The beacon closes the burst: team-mates take its arrival as our send event and echo its
  // stamp back (their round trip to us). Its lateness against our ideal instant (scheduling
  // delay + composing the items) is subtracted by the receivers, so they re-synchronise on our
  // schedule, not on our noise.
  reflex_team_Beacon b;
  std::memset(&b, 0, sizeof b);
  TimePoint ideal;
  std::array<TimePoint, kMaxAgents> echo_rx{};
  {
    std::lock_guard lk(mu_);
    fill_beacon(b);
    ideal = tdma_.next_send();
    for (int a = 0; a < kMaxAgents; ++a) echo_rx[static_cast<std::size_t>(a)] = links_[static_cast<std::size_t>(a)].echo_rx();
  }
  b.burst = burst_;
  b.items = items;
  const TimePoint tx = Clock::now();
  b.tx_us = stamp_us(tx);
  for (int a = 0; a < kMaxAgents; ++a)
    if (b.links[a].echo_tx_us != 0) b.links[a].echo_hold_us = to_us32u(tx - echo_rx[static_cast<std::size_t>(a)]);
  b.own_late_us = to_us32(tx - ideal);
  if (dds_write(dds_->beacon_writer(), &b) != DDS_RETCODE_OK) ++failures;
  // One burst on the wire: the items batched (TeamDdsOptions::write_batch), then the beacon.
  dds_write_flush(dds_->item_writer());
  dds_write_flush(dds_->beacon_writer());
  std::lock_guard lk(mu_);
  tdma_.on_sent(tx);
  ++burst_;
  ++stats_.bursts;
  stats_.items_sent += items;
  stats_.write_failures += failures;
  stats_.compose.add(tx - woke);
}

TdmaScheduler Bridge::tdma() const {
  std::lock_guard lk(mu_);
  return tdma_;
}
AgentState Bridge::agent(int a) const {
  std::lock_guard lk(mu_);
  return agents_[static_cast<std::size_t>(a)];
}
BridgeStats Bridge::stats() const {
  std::lock_guard lk(mu_);
  return stats_;
}
RejectCounters Bridge::counters() const {
  std::lock_guard lk(mu_);
  return validator_.counters();
}

nlohmann::json Bridge::status_json() const {
  using nlohmann::json;
  std::lock_guard lk(mu_);
  const TimePoint now = Clock::now();
  json j;
  j["agent"] = schema_.agents[static_cast<std::size_t>(self_)].name;
  j["team"] = cfg_.team;
  j["domain"] = cfg_.domain;
  j["burst"] = burst_;
  j["rank"] = tdma_.rank();
  j["anchor"] = tdma_.anchor();
  j["alive_count"] = tdma_.alive_count();
  j["slot_ms"] = to_ms(tdma_.slot());
  j["cycle_ms"] = to_ms(cycle_);
  j["period_ms"] = to_ms(cfg_.period);
  j["lease_ms"] = to_ms(cfg_.lease);
  j["lease_periods"] = cfg_.lease_periods;
  j["recomputations"] = tdma_.recomputations();
  j["own_late_ms"] = {{"mean", tdma_.own_lateness().mean_ns() / 1e6}, {"max", tdma_.own_lateness().max_ns() / 1e6}};
  j["adjust_total_ms"] = to_ms(tdma_.total_adjustment());
  j["adjust_net_ms"] = to_ms(tdma_.net_adjustment());
  json agents = json::array();
  for (std::size_t a = 0; a < schema_.agents.size() && a < static_cast<std::size_t>(kMaxAgents); ++a) {
    const auto& st = agents_[a];
    const auto& off = tdma_.offsets(static_cast<int>(a));
    const auto& l = links_[a];
    json x{{"name", schema_.agents[a].name}, {"number", a}, {"alive", st.alive}, {"self", static_cast<int>(a) == self_},
           {"rank", tdma_.rank_of(static_cast<int>(a))}, {"joins", st.joins}, {"losses", st.losses},
           {"items_received", st.items_received}, {"rejected_from", validator_.rejected_from(static_cast<int>(a))}};
    if (static_cast<int>(a) != self_ && st.last_seen.time_since_epoch().count() != 0) {
      x["last_seen_ms"] = to_ms(now - st.last_seen);
      x["offset_ms"] = {{"last", to_ms(off.last)}, {"mean", off.offset.mean_ns() / 1e6},
                        {"mean_abs", off.abs_offset.mean_ns() / 1e6}, {"max_abs", off.abs_offset.max_ns() / 1e6},
                        {"recent_abs", off.recent_abs_ns / 1e6}, {"n", off.offset.count()}};
      const auto rtt = l.rtt();
      x["link"] = {{"rtt_ms", rtt ? json(to_ms(*rtt)) : json(nullptr)}, {"transit_ms", to_ms(l.transit())},
                   {"rtt_samples", l.rtt_samples()}, {"rtt_discarded", l.rtt_discarded()},
                   {"beacons", l.beacons()}, {"lost", l.lost()}, {"loss_recent", l.recent_loss()},
                   {"samples_per_burst", l.samples_per_burst()}};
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
  j["write_failures"] = stats_.write_failures;
  j["wakeups"] = stats_.wakeups;
  j["stalls"] = stats_.stalls;
  j["wake_late_ms"] = {{"mean", stats_.wake_late.mean_ns() / 1e6}, {"max", stats_.wake_late.max_ns() / 1e6}};
  j["compose_ms"] = {{"mean", stats_.compose.mean_ns() / 1e6}, {"max", stats_.compose.max_ns() / 1e6}};
  return j;
}

std::string Bridge::status_table() const {
  const auto j = status_json();
  std::ostringstream o;
  char line[256];
  std::snprintf(line, sizeof line, "reflex-bridge %s  team %s  burst %u  slot %d/%d (%.1f of %.0f ms)  sent %llu  recv %llu  refused %llu\n",
                j["agent"].get<std::string>().c_str(), cfg_.team.c_str(), j["burst"].get<unsigned>(), j["rank"].get<int>(),
                j["alive_count"].get<int>(), j["slot_ms"].get<double>(), j["cycle_ms"].get<double>(),
                static_cast<unsigned long long>(j["items_sent"].get<std::uint64_t>()),
                static_cast<unsigned long long>(j["items_received"].get<std::uint64_t>()),
                static_cast<unsigned long long>(j["rejected_total"].get<std::uint64_t>()));
  o << line;
  o << "  agent        alive rank  seen ms  offset/recent ms  rtt ms  loss %  join lost\n";
  for (const auto& a : j["agents"]) {
    const bool seen = a.contains("last_seen_ms");
    char last[16] = "-", off[32] = "        -", rtt[16] = "-", loss[16] = "-";
    if (seen) {
      std::snprintf(last, sizeof last, "%d", static_cast<int>(a["last_seen_ms"].get<double>()));
      std::snprintf(off, sizeof off, "%7.2f/%6.2f", a["offset_ms"]["last"].get<double>(), a["offset_ms"]["recent_abs"].get<double>());
      if (!a["link"]["rtt_ms"].is_null()) std::snprintf(rtt, sizeof rtt, "%.2f", a["link"]["rtt_ms"].get<double>());
      std::snprintf(loss, sizeof loss, "%.1f", 100 * a["link"]["loss_recent"].get<double>());
    }
    std::snprintf(line, sizeof line, "  %-12s %-5s %4d  %7s  %-16s  %6s  %6s  %4llu %4llu\n", a["name"].get<std::string>().c_str(),
                  a["self"].get<bool>() ? "self" : (a["alive"].get<bool>() ? "yes" : "no"), a["rank"].get<int>(), last, off, rtt, loss,
                  static_cast<unsigned long long>(a["joins"].get<std::uint64_t>()),
                  static_cast<unsigned long long>(a["losses"].get<std::uint64_t>()));
    o << line;
  }
  if (j["rejected_total"].get<std::uint64_t>()) o << "  last refused: " << j["last_reject"].get<std::string>() << "\n";
  return o.str();
}

}  // namespace reflex::team
