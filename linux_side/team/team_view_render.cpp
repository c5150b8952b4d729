// TeamView::render: the monitor's terminal tables from snapshot(). Every line fits 80 columns
// unless RenderOptions::wide (then more columns per table).
#include <cstdio>
#include <sstream>

#include "linux_side/team/team_view.hpp"

namespace reflex::team {
namespace {
const char* kRed = "\x1b[1;31m";
const char* kYellow = "\x1b[33m";
const char* kGreen = "\x1b[32m";
const char* kBold = "\x1b[1m";
const char* kDim = "\x1b[2m";
const char* kReset = "\x1b[0m";

struct Painter {
  bool color;
  std::string operator()(const char* c, const std::string& s) const { return color ? std::string(c) + s + kReset : s; }
};

bool flagged(const nlohmann::json& j, const std::string& agent, const std::string& what, const char* key = nullptr,
             const std::string& val = {}) {
  for (const auto& o : j["out_of_bounds"])
    if (o["agent"] == agent && o["what"] == what && (!key || (o.contains(key) && o[key] == val))) return true;
  return false;
}
std::string num(const nlohmann::json& v, const char* fmt) {
  if (v.is_null()) return "-";
  char b[32];
  std::snprintf(b, sizeof b, fmt, v.get<double>());
  return b;
}

void agents_table(std::ostringstream& o, const nlohmann::json& j, const Painter& paint, bool wide) {
  char b[256];
  o << paint(kBold, wide ? "AGENT        STATE  SLOT   SEEN ms  OFFSET ms  |AVG|  LATE ms  LOSS % REFUSED  LEASE(LEFT) ms   BURST  SMP/B ACCEPTED\n"
                         : "AGENT        STATE  SLOT   SEEN ms  OFFSET ms  |AVG|  LATE ms  LOSS % REFUSED\n");
  for (const auto& a : j["agents"]) {
    const std::string name = a["name"];
    if (!a["seen"].get<bool>()) {
      std::snprintf(b, sizeof b, "%-12s never seen\n", name.c_str());
      o << paint(kDim, b);
      continue;
    }
    const bool al = a["alive"].get<bool>();
    std::snprintf(b, sizeof b, "%-12s ", name.c_str());
    o << b << paint(al ? kGreen : kRed, al ? "alive" : "LOST ");
    char slot[16] = "-";
    if (al) std::snprintf(slot, sizeof slot, "%d/%d", a["rank"].get<int>(), a["alive_count"].get<int>());
    std::snprintf(b, sizeof b, "  %-5s %8.0f  ", slot, a["last_seen_ms"].get<double>());
    o << b;
    std::snprintf(b, sizeof b, "%9.2f %6.2f", a["offset_ms"]["last"].get<double>(), a["offset_ms"]["recent_abs"].get<double>());
    o << (flagged(j, name, "tdma_offset") ? paint(kYellow, b) : std::string(b));
    std::snprintf(b, sizeof b, "  %7.2f  %6.1f", a["own_late_ms"]["mean"].get<double>(), 100 * a["rx"]["loss_recent"].get<double>());
    o << b;
    const auto refused = a["rejected_total"].get<std::uint64_t>();
    std::snprintf(b, sizeof b, " %7llu", static_cast<unsigned long long>(refused));
    o << (refused ? paint(kYellow, b) : std::string(b));
    if (wide) {
      std::snprintf(b, sizeof b, "  %5.0f(%5.0f)  %8u  %5.1f %8llu", a["lease_ms"].get<double>(), a["lease_left_ms"].get<double>(),
                    a["burst"].get<unsigned>(), a["rx"]["samples_per_burst"].get<double>(),
                    static_cast<unsigned long long>(a["accepted"].get<std::uint64_t>()));
      o << b;
    }
    o << "\n";
  }
}

void links_table(std::ostringstream& o, const nlohmann::json& j, const Painter& paint) {
  char b[160];
  bool header = false;
  for (const auto& a : j["agents"]) {
    if (!a.contains("links")) continue;
    for (const auto& l : a["links"]) {
      if (!header) {
        o << "\n" << paint(kBold, "LINK (as the receiver reports it)    RTT ms  LOSS %  OFFSET ms\n");
        header = true;
      }
      const std::string from = l["to"], to = a["name"];
      std::snprintf(b, sizeof b, "%-12s <- %-17s  %8s  %6.1f  %9.2f\n", to.c_str(), from.c_str(), num(l["rtt_ms"], "%.2f").c_str(),
                    100 * l["loss"].get<double>(), l["offset_ms"].get<double>());
      o << (flagged(j, to, "link_loss", "to", from) ? paint(kYellow, b) : std::string(b));
    }
  }
  header = false;
  for (const auto& a : j["agents"]) {
    if (!a["seen"].get<bool>()) continue;
    if (!header) {
      o << "\n" << paint(kBold, "MONITOR <- AGENT   BEACONS    LOST  LOSS %  SAMPLES/SLOT\n");
      header = true;
    }
    std::snprintf(b, sizeof b, "monitor <- %-7s %8llu %7llu  %6.1f  %12.1f\n", a["name"].get<std::string>().c_str(),
                  static_cast<unsigned long long>(a["rx"]["beacons"].get<std::uint64_t>()),
                  static_cast<unsigned long long>(a["rx"]["lost"].get<std::uint64_t>()), 100 * a["rx"]["loss_recent"].get<double>(),
                  a["rx"]["samples_per_burst"].get<double>());
    o << b;
  }
}

void items_table(std::ostringstream& o, const nlohmann::json& j, const Painter& paint, bool wide) {
  char b[200];
  o << "\n" << paint(kBold, wide ? "AGENT        ITEM              SIZE    AGE ms  RATE Hz  UPDATES  RESENDS  RECEIVED\n"
                                 : "AGENT        ITEM              SIZE    AGE ms  RATE Hz  UPDATES  RESENDS\n");
  for (const auto& a : j["agents"]) {
    const std::string name = a["name"];
    for (const auto& it : a["items"]) {
      if (!it["seen"].get<bool>()) continue;
      int n = std::snprintf(b, sizeof b, "%-12s %-16s %5zu %9.1f %8.1f %8llu %8llu", name.c_str(), it["name"].get<std::string>().c_str(),
                            it["size"].get<std::size_t>(), it["age_ms"].get<double>(), it["rate_hz"].get<double>(),
                            static_cast<unsigned long long>(it["updates"].get<std::uint64_t>()),
                            static_cast<unsigned long long>(it["resends"].get<std::uint64_t>()));
      if (wide && n > 0 && static_cast<std::size_t>(n) < sizeof b)
        std::snprintf(b + n, sizeof b - static_cast<std::size_t>(n), "  %8llu", static_cast<unsigned long long>(it["receptions"].get<std::uint64_t>()));
      o << (it["stale"].get<bool>() ? paint(kRed, b) : std::string(b)) << "\n";
    }
  }
}

void health_tables(std::ostringstream& o, const nlohmann::json& j, const Painter& paint, bool wide) {
  char b[200];
  bool header = false;
  for (const auto& a : j["agents"]) {
    if (!a.contains("vision_health")) continue;
    const auto& vh = a["vision_health"];
    if (!header) {
      o << "\n" << paint(kBold, wide ? "AGENT        TASK            ACTIVATN OVERRUNS SKIPPED MISSES MAX INT WORST ms  STATE      RESTARTS WATCHDOG LAST ms\n"
                                     : "AGENT        TASK            ACTIVATN OVERRUNS SKIPPED MISSES MAX INT WORST ms\n");
      header = true;
    }
    const std::string name = a["name"];
    if (vh.contains("degraded") && (!vh["degraded"].empty() || vh.value("hard_misses", 0u) || vh.value("exec_stalls", 0u))) {
      std::string d;
      for (const auto& x : vh["degraded"]) d += (d.empty() ? "" : ",") + x.get<std::string>();
      std::snprintf(b, sizeof b, "%-12s DEGRADED %s  hard misses %u  executive stalls %u\n", name.c_str(), d.empty() ? "-" : d.c_str(),
                    vh.value("hard_misses", 0u), vh.value("exec_stalls", 0u));
      o << paint(kRed, b);
    }
    for (const auto& t : a["vision_health"]["tasks"]) {
      const std::string task = t["name"];
      std::snprintf(b, sizeof b, "%-12s %-15s %8u ", name.c_str(), task.c_str(), t["activations"].get<unsigned>());
      o << b;
      auto cell = [&](const char* what, unsigned v, int width) {
        std::snprintf(b, sizeof b, "%*u ", width, v);
        o << (flagged(j, name, what, "task", task) ? paint(std::string(what) == "deadline_misses" ? kRed : kYellow, b) : std::string(b));
      };
      cell("overruns", t["overruns"].get<unsigned>(), 8);
      cell("skipped_frames", t["skipped_frames"].get<unsigned>(), 7);
      cell("deadline_misses", t["deadline_misses"].get<unsigned>(), 6);
      std::snprintf(b, sizeof b, "%7.1f", t["max_interval_ms"].get<double>());
      o << (flagged(j, name, "max_interval", "task", task) ? paint(kRed, b) : std::string(b));
      std::snprintf(b, sizeof b, " %8.1f", t.value("worst_response_ms", t["last_response_ms"].get<double>()));
      o << b;
      if (wide) {
        const std::string st = t.value("state", std::string("-"));
        std::snprintf(b, sizeof b, "  %-10s %8u %8u %7.1f", st.c_str(), t.value("restarts", 0u), t.value("watchdog", 0u),
                      t["last_response_ms"].get<double>());
        o << (st == "running" || st == "-" ? std::string(b) : paint(kRed, b));
      }
      o << "\n";
    }
  }
  header = false;
  for (const auto& a : j["agents"]) {
    if (!a.contains("vision_health")) continue;
    for (const auto& c : a["vision_health"]["cameras"]) {
      if (!header) {
        o << "\n" << paint(kBold, "AGENT        CAMERA           STATE          FRAMES  DROPPED   LOST  ERRORS\n");
        header = true;
      }
      const std::string st = c["state"];
      std::snprintf(b, sizeof b, "%-12s %-16s ", a["name"].get<std::string>().c_str(), c["name"].get<std::string>().c_str());
      o << b;
      std::snprintf(b, sizeof b, "%-9s", st.c_str());
      o << (st == "streaming" ? paint(kGreen, b) : paint(kRed, b));
      std::snprintf(b, sizeof b, " %11llu %8llu %6llu %7llu\n", c["frames"].get<unsigned long long>(), c["dropped"].get<unsigned long long>(),
                    c["lost"].get<unsigned long long>(), c["source_errors"].get<unsigned long long>());
      o << b;
    }
  }
}
}  // namespace

std::string TeamView::render(RenderOptions opt) const {
  const auto j = snapshot();
  const Painter paint{opt.color};
  std::ostringstream o;
  char b[200];
  int alive = 0;
  for (const auto& a : j["agents"]) alive += a["alive"].get<bool>();
  std::snprintf(b, sizeof b, "reflex-monitor  team %s  domain %d  alive %d/%zu  up %.0f s  flagged %zu\n", cfg_.team.c_str(), cfg_.domain,
                alive, j["agents"].size(), j["uptime_s"].get<double>(), j["out_of_bounds"].size());
  o << paint(kBold, b);
  agents_table(o, j, paint, opt.wide);
  links_table(o, j, paint);
  items_table(o, j, paint, opt.wide);
  health_tables(o, j, paint, opt.wide);
  if (validator_.counters().total_rejected()) {
    std::snprintf(b, sizeof b, "\nmonitor refused %llu samples; last:\n  ", static_cast<unsigned long long>(validator_.counters().total_rejected()));
    o << b << validator_.last_reject().substr(0, opt.wide ? std::string::npos : 76) << "\n";
  }
  return o.str();
}

}  // namespace reflex::team
