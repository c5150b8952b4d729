// TeamView implementation; see team_view.hpp.
#include "linux_side/team/team_view.hpp"

#include <algorithm>
#include <cstring>
#include <sstream>

namespace reflex::team {
namespace {
const char* kRed = "\x1b[1;31m";
const char* kYellow = "\x1b[33m";
const char* kGreen = "\x1b[32m";
const char* kBold = "\x1b[1m";
const char* kReset = "\x1b[0m";
}  // namespace

Result<std::unique_ptr<TeamView>> TeamView::create(const TeamConfig& cfg, TeamSchema schema, ViewBounds bounds) {
  if (schema.agents.size() > static_cast<std::size_t>(kMaxAgents))
    return fail(Errc::invalid_argument, "monitor: more than " + std::to_string(kMaxAgents) + " agents in rtdb.conf");
  TeamDdsOptions o;
  o.write = false;
  auto dds = TeamDds::create(cfg, o);
  if (!dds) return Unexpected<Error>{dds.error()};
  return std::unique_ptr<TeamView>(new TeamView(cfg, std::move(schema), std::move(bounds), std::move(*dds)));
}

TeamView::TeamView(const TeamConfig& cfg, TeamSchema schema, ViewBounds bounds, std::unique_ptr<TeamDds> dds)
    : cfg_(cfg),
      schema_(std::move(schema)),
      bounds_(std::move(bounds)),
      dds_(std::move(dds)),
      validator_(schema_, -1, dds_->participant_id(), cfg.lease),
      started_(Clock::now()) {
  agents_.resize(schema_.agents.size());
  for (std::size_t a = 0; a < agents_.size(); ++a) {
    agents_[a].items.resize(schema_.agents[a].shared.size());
    agents_[a].lease = cfg.lease;
  }
}

void TeamView::poll(Duration max_wait) {
  dds_attach_t trig[2];
  dds_waitset_wait(dds_->waitset(), trig, 2, std::chrono::duration_cast<std::chrono::nanoseconds>(max_wait).count());
  take_beacons();
  take_items();
  const TimePoint now = Clock::now();
  for (std::size_t a = 0; a < agents_.size(); ++a) {
    auto& ag = agents_[a];
    if (ag.alive && now - ag.last_seen > 2 * ag.lease) {  // fallback to DDS liveliness
      ag.alive = false;
      ++ag.losses;
      validator_.release(static_cast<int>(a));
    }
  }
}

void TeamView::take_beacons() {
  take_each<reflex_team_Beacon>(dds_->beacon_reader(), [&](const reflex_team_Beacon& b, const dds_sample_info_t& info, TimePoint rx) {
    if (!info.valid_data) {
      if (info.instance_state != DDS_IST_ALIVE && b.agent < agents_.size() && agents_[b.agent].alive) {
        agents_[b.agent].alive = false;
        ++agents_[b.agent].losses;
        validator_.release(b.agent);
      }
      return;
    }
    const auto m = dds_->meta_of(b, info);
    if (!m || validator_.check(*m, rx)) return;
    auto& ag = agents_[b.agent];
    ag.seen = ag.alive = true;
    ag.last_seen = rx;
    ag.rank = b.rank;
    ag.alive_count = b.alive_count;
    ag.burst = b.burst;
    ag.alive_mask = b.alive_mask;
    ag.lease = std::chrono::microseconds(b.lease_us);
    ag.own_late_us = b.own_late_us;
    ag.accepted = b.accepted;
    for (std::size_t r = 0; r < kRejectKinds; ++r) ag.rejected[r] = b.rejected[r];
    ++ag.bursts_seen;
    // Offset of this send from its ideal slot against the team's phase (latest send of each
    // agent alive within the last round).
    std::vector<ObservedSend> sends;
    std::size_t me = 0;
    for (std::size_t a = 0; a < agents_.size(); ++a) {
      const auto& x = agents_[a];
      if (!x.alive || rx - x.last_seen > cfg_.period) continue;
      if (a == b.agent) me = sends.size();
      sends.push_back({static_cast<int>(a), x.rank, x.alive_count, x.last_seen});
    }
    std::vector<Duration> off(sends.size());
    team_slot_offsets(sends, cfg_.period, off);
    if (sends.size() > 1) {
      ag.offset = off[me];
      ag.abs_offset.add(off[me].count() < 0 ? -off[me] : off[me]);
    }
  });
}

void TeamView::take_items() {
  take_each<reflex_team_RtdbItem>(dds_->item_reader(), [&](const reflex_team_RtdbItem& s, const dds_sample_info_t& info, TimePoint rx) {
    if (!info.valid_data) return;
    const auto m = dds_->meta_of(s, info);
    if (!m || validator_.check(*m, rx)) return;
    auto& ag = agents_[s.agent];
    const auto& shared = schema_.agents[s.agent].shared;
    for (std::size_t k = 0; k < shared.size(); ++k) {
      if (shared[k].id != s.item) continue;
      auto& it = ag.items[k];
      if (it.seen) {
        const double dt = to_ms(rx - it.last_rx);
        it.interval_ewma_ms = it.updates > 1 ? 0.8 * it.interval_ewma_ms + 0.2 * dt : dt;
      }
      it.seen = true;
      it.last_rx = rx;
      it.age_at_rx = std::chrono::milliseconds(s.age_ms) + std::chrono::microseconds(s.age_us_rem);
      ++it.updates;
      if (shared[k].name == "VISION_HEALTH" && s.payload._length == sizeof(ReflexVisionHealth)) {
        std::memcpy(&ag.health, s.payload._buffer, sizeof ag.health);
        ag.health_valid = true;
      }
    }
  });
}

nlohmann::json TeamView::snapshot() const {
  using nlohmann::json;
  const TimePoint now = Clock::now();
  json j;
  j["team"] = cfg_.team;
  j["domain"] = cfg_.domain;
  j["period_ms"] = to_ms(cfg_.period);
  j["uptime_s"] = to_ms(now - started_) / 1000.0;
  json oob = json::array();
  json agents = json::array();
  for (std::size_t a = 0; a < agents_.size(); ++a) {
    const auto& ag = agents_[a];
    const auto& sa = schema_.agents[a];
    json x{{"name", sa.name}, {"number", a}, {"seen", ag.seen}, {"alive", ag.alive}, {"losses", ag.losses}};
    if (ag.seen) {
      const double slot_ms = to_ms(cfg_.period) / std::max(ag.alive_count, 1);
      x["last_seen_ms"] = to_ms(now - ag.last_seen);
      x["lease_ms"] = to_ms(ag.lease);
      x["lease_left_ms"] = std::max(0.0, to_ms(ag.lease - (now - ag.last_seen)));
      x["rank"] = ag.rank;
      x["alive_count"] = ag.alive_count;
      x["slot_ms"] = slot_ms;
      x["burst"] = ag.burst;
      x["bursts_seen"] = ag.bursts_seen;
      x["offset_ms"] = {{"last", to_ms(ag.offset)}, {"mean_abs", ag.abs_offset.mean_ns() / 1e6},
                        {"max_abs", ag.abs_offset.max_ns() / 1e6}, {"n", ag.abs_offset.count()}};
      x["own_late_ms"] = ag.own_late_us / 1000.0;
      json rej;
      std::uint64_t total = 0;
      for (std::size_t r = 0; r < kRejectKinds; ++r) {
        rej[to_string(static_cast<Reject>(r))] = ag.rejected[r];
        total += ag.rejected[r];
      }
      x["rejected"] = rej;
      x["rejected_total"] = total;
      x["accepted"] = ag.accepted;
      if (!ag.alive) oob.push_back({{"agent", sa.name}, {"what", "lost"}});
      else if (std::abs(to_ms(ag.offset)) > bounds_.offset_slot_fraction * slot_ms && ag.abs_offset.count() > 0)
        oob.push_back({{"agent", sa.name}, {"what", "tdma_offset"}, {"value_ms", to_ms(ag.offset)}});
    }
    json items = json::array();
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
        y["rate_hz"] = it.interval_ewma_ms > 0 ? 1000.0 / it.interval_ewma_ms : 0.0;
        const bool stale = !ag.alive || age > limit;
        y["stale"] = stale;
        if (stale) oob.push_back({{"agent", sa.name}, {"what", "item_age"}, {"item", si.name}, {"value_ms", age}, {"limit_ms", limit}});
      }
      items.push_back(std::move(y));
    }
    x["items"] = std::move(items);
    if (ag.health_valid) {
      json tasks = json::array();
      const auto n = std::min<std::uint32_t>(ag.health.task_count, REFLEX_MAX_VISION_TASKS);
      for (std::uint32_t t = 0; t < n; ++t) {
        const auto& th = ag.health.tasks[t];
        const std::string name(bounded(th.name, sizeof th.name));
        json z{{"name", name}, {"activations", th.activations}, {"overruns", th.overruns}, {"skipped_frames", th.skipped_frames},
               {"deadline_misses", th.deadline_misses}, {"max_interval_ms", th.max_interval_us / 1000.0},
               {"last_response_ms", th.last_response_us / 1000.0}};
        if (th.deadline_misses) oob.push_back({{"agent", sa.name}, {"what", "deadline_misses"}, {"task", name}, {"value", th.deadline_misses}});
        if (th.overruns) oob.push_back({{"agent", sa.name}, {"what", "overruns"}, {"task", name}, {"value", th.overruns}});
        if (th.skipped_frames) oob.push_back({{"agent", sa.name}, {"what", "skipped_frames"}, {"task", name}, {"value", th.skipped_frames}});
        if (auto p = bounds_.task_period.find(name); p != bounds_.task_period.end()) {
          const double lim = bounds_.interval_periods * to_ms(p->second);
          z["max_interval_limit_ms"] = lim;
          if (th.max_interval_us / 1000.0 > lim)
            oob.push_back({{"agent", sa.name}, {"what", "max_interval"}, {"task", name}, {"value_ms", th.max_interval_us / 1000.0}, {"limit_ms", lim}});
        }
        tasks.push_back(std::move(z));
      }
      json cams = json::array();  // the robot's cameras (state: off / streaming / lost / ended)
      static const char* const kCamStates[] = {"off", "streaming", "lost", "ended"};
      for (std::uint32_t c = 0; c < std::min<std::uint32_t>(ag.health.camera_count, REFLEX_MAX_VISION_CAMERAS); ++c) {
        const auto& ch = ag.health.cameras[c];
        cams.push_back({{"name", std::string(ch.name, strnlen(ch.name, sizeof ch.name))},
                        {"state", ch.state < 4 ? kCamStates[ch.state] : "?"}, {"frames", ch.frames},
                        {"dropped", ch.dropped}, {"lost", ch.lost}, {"source_errors", ch.source_errors}});
      }
      x["vision_health"] = {{"frame_seq", ag.health.frame_seq}, {"tasks", std::move(tasks)}, {"cameras", std::move(cams)}};
    }
    agents.push_back(std::move(x));
  }
  j["agents"] = std::move(agents);
  const auto& c = validator_.counters();
  json rej;
  for (std::size_t r = 0; r < kRejectKinds; ++r) rej[to_string(static_cast<Reject>(r))] = c.by_reason[r];
  j["monitor_rejected"] = rej;
  j["monitor_last_reject"] = validator_.last_reject();
  j["out_of_bounds"] = std::move(oob);
  return j;
}

std::string TeamView::render(bool color) const {
  const auto j = snapshot();
  auto paint = [&](const char* c, const std::string& s) { return color ? std::string(c) + s + kReset : s; };
  auto flagged = [&](const std::string& agent, const std::string& what, const std::string& key, const std::string& val) {
    for (const auto& o : j["out_of_bounds"])
      if (o["agent"] == agent && o["what"] == what && (key.empty() || (o.contains(key) && o[key] == val))) return true;
    return false;
  };
  std::ostringstream o;
  char b[320];
  int alive = 0;
  for (const auto& a : j["agents"]) alive += a["alive"].get<bool>();
  std::snprintf(b, sizeof b, "reflex-monitor — team %s  domain %d  period %.0f ms  agents alive %d/%zu  up %.1f s  (out of bounds: %zu)\n",
                cfg_.team.c_str(), cfg_.domain, to_ms(cfg_.period), alive, j["agents"].size(), j["uptime_s"].get<double>(),
                j["out_of_bounds"].size());
  o << paint(kBold, b);
  o << paint(kBold, "AGENT         STATE  LEASE(left)   SLOT        LAST SEEN  OFFSET last/mean|abs|/max ms  BURST   REJECTED\n");
  for (const auto& a : j["agents"]) {
    const std::string name = a["name"];
    if (!a["seen"].get<bool>()) {
      std::snprintf(b, sizeof b, "%-12s  %s\n", name.c_str(), "never seen");
      o << (color ? paint("\x1b[2m", b) : std::string(b));
      continue;
    }
    const bool al = a["alive"].get<bool>();
    std::snprintf(b, sizeof b, "%-12s  ", name.c_str());
    o << b << paint(al ? kGreen : kRed, al ? "alive" : "LOST ");
    std::snprintf(b, sizeof b, "  %4.0f(%4.0f) ms  %d/%d %5.1fms  %7.0f ms  ", a["lease_ms"].get<double>(), a["lease_left_ms"].get<double>(),
                  a["rank"].get<int>(), a["alive_count"].get<int>(), a["slot_ms"].get<double>(), a["last_seen_ms"].get<double>());
    o << b;
    std::snprintf(b, sizeof b, "%7.2f /%6.2f /%7.2f", a["offset_ms"]["last"].get<double>(), a["offset_ms"]["mean_abs"].get<double>(),
                  a["offset_ms"]["max_abs"].get<double>());
    o << (flagged(name, "tdma_offset", "", "") ? paint(kYellow, b) : std::string(b));
    std::snprintf(b, sizeof b, "       %6u   %llu\n", a["burst"].get<unsigned>(), static_cast<unsigned long long>(a["rejected_total"].get<std::uint64_t>()));
    o << (a["rejected_total"].get<std::uint64_t>() ? paint(kYellow, b) : std::string(b));
  }
  o << "\n" << paint(kBold, "AGENT         ITEM                SIZE     AGE ms   RATE Hz   UPDATES\n");
  for (const auto& a : j["agents"]) {
    const std::string name = a["name"];
    for (const auto& it : a["items"]) {
      if (!it["seen"].get<bool>()) continue;
      std::snprintf(b, sizeof b, "%-12s  %-18s %5zu  %9.1f  %8.1f  %8llu\n", name.c_str(), it["name"].get<std::string>().c_str(),
                    it["size"].get<std::size_t>(), it["age_ms"].get<double>(), it["rate_hz"].get<double>(),
                    static_cast<unsigned long long>(it["updates"].get<std::uint64_t>()));
      o << (it["stale"].get<bool>() ? paint(kRed, b) : std::string(b));
    }
  }
  bool header = false;
  for (const auto& a : j["agents"]) {
    if (!a.contains("vision_health")) continue;
    if (!header) {
      o << "\n" << paint(kBold, "AGENT         TASK              ACTIVATIONS  OVERRUNS  SKIPPED  MISSES  MAX INTERVAL ms\n");
      header = true;
    }
    const std::string name = a["name"];
    for (const auto& t : a["vision_health"]["tasks"]) {
      const std::string task = t["name"];
      std::snprintf(b, sizeof b, "%-12s  %-16s  %11u  ", name.c_str(), task.c_str(), t["activations"].get<unsigned>());
      o << b;
      auto cell = [&](const char* what, unsigned v, int width) {
        std::snprintf(b, sizeof b, "%*u  ", width, v);
        o << (flagged(name, what, "task", task) ? paint(std::string(what) == "deadline_misses" ? kRed : kYellow, b) : std::string(b));
      };
      cell("overruns", t["overruns"].get<unsigned>(), 8);
      cell("skipped_frames", t["skipped_frames"].get<unsigned>(), 7);
      cell("deadline_misses", t["deadline_misses"].get<unsigned>(), 6);
      std::snprintf(b, sizeof b, "%15.1f", t["max_interval_ms"].get<double>());
      o << (flagged(name, "max_interval", "task", task) ? paint(kRed, b) : std::string(b)) << "\n";
    }
  }
  header = false;
  for (const auto& a : j["agents"]) {
    if (!a.contains("vision_health") || !a["vision_health"].contains("cameras")) continue;
    for (const auto& c : a["vision_health"]["cameras"]) {
      if (!header) {
        o << "\n" << paint(kBold, "AGENT         CAMERA            STATE         FRAMES   DROPPED  LOST  ERRORS\n");
        header = true;
      }
      const std::string st = c["state"];
      std::snprintf(b, sizeof b, "%-12s  %-16s  ", a["name"].get<std::string>().c_str(), c["name"].get<std::string>().c_str());
      o << b;
      std::snprintf(b, sizeof b, "%-9s", st.c_str());
      o << (st == "streaming" ? paint(kGreen, b) : paint(kRed, b));
      std::snprintf(b, sizeof b, "  %10llu  %8llu  %4llu  %6llu\n", c["frames"].get<unsigned long long>(),
                    c["dropped"].get<unsigned long long>(), c["lost"].get<unsigned long long>(),
                    c["source_errors"].get<unsigned long long>());
      o << b;
    }
  }
  if (validator_.counters().total_rejected()) o << "\nmonitor refused " << validator_.counters().total_rejected() << " samples; last: " << validator_.last_reject() << "\n";
  return o.str();
}

}  // namespace reflex::team
