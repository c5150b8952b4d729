// reflex-pman: check a pman.conf, run a PMAN master from one (CAMBADA's master tester's job: create
// the table, add the processes, tick periodically), show a live table, change a process's timing on
// line. Tables for people, --json for machines; exit 0 on success, 1 on errors (file:line: message).
#include <signal.h>
#include <time.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>

#include "linux_side/pman/include/pman.h"
#include "linux_side/pman/pman_conf.hpp"
#include "linux_side/pman/pman_layout.hpp"

namespace pm = reflex::pman;
using nlohmann::json;

namespace {

volatile sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }

int die(const std::string& msg) {
  std::cerr << "reflex-pman: " << msg << "\n";
  return 1;
}

void print_json(const json& j) { std::cout << j.dump(2, ' ', false, json::error_handler_t::replace) << "\n"; }

struct KeyArgs {
  std::string key = "0x9011";  // SHMEM_OCAM_PMAN_KEY
  int agent = -1;              // >= 0: add 2 * agent, as PMAN_init does
};

bool parse_key(const KeyArgs& k, key_t& out, std::string& err) {
  char* end = nullptr;
  const long v = std::strtol(k.key.c_str(), &end, 0);
  if (k.key.empty() || *end != '\0' || v < 0) {
    err = "--key " + k.key + " is not a key (decimal or 0x hex)";
    return false;
  }
  out = static_cast<key_t>(v + (k.agent >= 0 ? 2 * k.agent : 0));
  return true;
}

void add_key_options(CLI::App* app, KeyArgs& k) {
  app->add_option("--key", k.key, "table key (default SHMEM_OCAM_PMAN_KEY 0x9011)");
  app->add_option("--agent", k.agent, "agent number: the key plus 2 * agent, as PMAN_init with $AGENT");
}

const char* status_name(int s) {
  static const char* n[] = {"empty", "due", "running", "idle", "waiting"};
  return s >= 0 && s <= 4 ? n[s] : "?";
}

json table_json() {
  const auto& e = pm::layout_of(p_table)->ext;
  json j{{"key", e.shm_key}, {"master_pid", e.master_pid}, {"ticks", e.ticks}, {"trace_overwritten", e.trace_overwritten},
         {"processes", json::array()}};
  for (int i = 0; i < PROC_TABLE_SIZE; ++i) {
    const auto& p = p_table->proc[i];
    if (!p.PROC_name[0]) continue;
    const auto& x = e.proc[i];
    j["processes"].push_back({{"index", i}, {"name", p.PROC_name}, {"pid", p.PROC_id}, {"period", p.PROC_period},
                              {"phase", p.PROC_phase}, {"deadline_us", p.PROC_deadline}, {"status", status_name(p.PROC_status)},
                              {"activations", p.PROC_nact}, {"deadline_misses", p.PROC_ndm}, {"overruns", x.overruns},
                              {"precedence_waits", x.precedence_waits}, {"timing_changes", x.timing_changes},
                              {"qos_updates", x.qos_updates}, {"pending_change", x.pending.armed != 0},
                              {"predecessors_mask", p.PROC_pred_mask}});
  }
  return j;
}

// Some attached process is running, due, or about to be released by a finished predecessor.
bool busy() {
  for (const auto& p : p_table->proc) {
    if (!p.PROC_name[0] || p.PROC_id == PMAN_NOPID) continue;
    if (p.PROC_status == PROC_S_READY || p.PROC_status == PROC_S_ACTIV) return true;
    if (p.PROC_status == PROC_S_PEND && (p.PROC_pred_met & p.PROC_pred_mask) == p.PROC_pred_mask) return true;
  }
  return false;
}

int cmd_check(const std::string& file, bool as_json) {
  auto v = pm::read_pman_conf(file);
  if (!v) return die(v.error().message);
  if (as_json) {
    json j = json::array();
    for (const auto& e : *v)
      j.push_back({{"name", e.name}, {"period", e.period}, {"phase", e.phase}, {"deadline_us", e.deadline_us},
                   {"priority", e.priority}, {"line", e.line}});
    print_json(j);
    return 0;
  }
  std::cout << file << ": " << v->size() << " processes\n"
            << std::left << std::setw(34) << "name" << std::right << std::setw(8) << "period" << std::setw(8) << "phase"
            << std::setw(12) << "deadline_us" << std::setw(10) << "priority" << "\n";
  for (const auto& e : *v)
    std::cout << std::left << std::setw(34) << e.name << std::right << std::setw(8) << e.period << std::setw(8) << e.phase
              << std::setw(12) << e.deadline_us << std::setw(10) << e.priority << "\n";
  return 0;
}

/// The table's processes that no process has attached to yet ("a, b"; empty: all attached).
std::string unattached() {
  std::string out;
  for (const auto& p : p_table->proc)
    if (p.PROC_name[0] && p.PROC_id == PMAN_NOPID)
      out += (out.empty() ? "" : ", ") + std::string(p.PROC_name, ::strnlen(p.PROC_name, sizeof p.PROC_name));
  return out;
}

/// --wait-attached: hold the first tick until every process has attached (a slave started with
/// the master would otherwise miss the ticks before it gets there); false on timeout or a signal.
bool wait_attached(double seconds) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (!g_stop && !unattached().empty() && std::chrono::steady_clock::now() < until) ::usleep(10000);
  return unattached().empty();
}

struct MasterArgs {
  std::string file;
  KeyArgs key;
  double period_ms = 50;
  double wait_attached = 0;
  long ticks = 0;
  std::vector<std::string> prec;
  bool trace = false;
};

int cmd_master(const MasterArgs& m) {
  auto v = pm::read_pman_conf(m.file);
  if (!v) return die(v.error().message);
  key_t key = 0;
  std::string err;
  if (!parse_key(m.key, key, err)) return die(err);
  const int rc = PMAN_init2(key, key, reinterpret_cast<void*>(&linux_sched_fifo), sizeof(int), PMAN_NEW);
  if (rc != 0 && rc != -3) return die("PMAN_init2 failed (" + std::to_string(rc) + ")");
  for (auto& e : *v) {
    int prio = e.priority;
    if (int r = PMAN_procadd(e.name.data(), PMAN_NOPID, e.period, e.phase, e.deadline_us, &prio, sizeof prio); r != 0)
      return die(m.file + ":" + std::to_string(e.line) + ": PMAN_procadd " + e.name + " failed (" + std::to_string(r) + ")");
  }
  for (const auto& p : m.prec) {
    const auto c = p.find(':');
    std::string a = p.substr(0, c), b = c == std::string::npos ? "" : p.substr(c + 1);
    if (int r = PMAN_prec_add(a.data(), b.data()); r != 0) return die("--prec " + p + ": PMAN_prec_add failed (" + std::to_string(r) + ")");
  }
  ::signal(SIGINT, on_signal);
  ::signal(SIGTERM, on_signal);
  if (m.wait_attached > 0 && !wait_attached(m.wait_attached)) {
    const std::string missing = unattached();
    PMAN_close(PMAN_CLFREE);
    return die("--wait-attached: not attached after " + std::to_string(static_cast<int>(m.wait_attached)) + " s: " + missing);
  }
  std::printf("reflex-pman: master of table 0x%x, %zu processes, tick every %.1f ms\n", static_cast<unsigned>(key), v->size(), m.period_ms);
  std::fflush(stdout);
  timespec next{};
  ::clock_gettime(CLOCK_MONOTONIC, &next);
  const auto step = static_cast<long>(m.period_ms * 1e6);
  for (long t = 0; !g_stop && (m.ticks <= 0 || t < m.ticks); ++t) {
    next.tv_nsec += step;
    while (next.tv_nsec >= 1'000'000'000) {
      next.tv_nsec -= 1'000'000'000;
      ++next.tv_sec;
    }
    while (::clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, nullptr) == EINTR && !g_stop) {
    }
    if (!g_stop) PMAN_tick();
  }
  // Let the last tick's instances (and the successors they release) finish: --ticks N means N
  // complete activations.
  for (int i = 0; i < 200 && busy(); ++i) ::usleep(5000);
  PMAN_print();
  if (m.trace) PMAN_trace_save();
  print_json(table_json());
  PMAN_close(PMAN_CLFREE);
  return 0;
}

int cmd_show(const KeyArgs& k, bool as_json) {
  key_t key = 0;
  std::string err;
  if (!parse_key(k, key, err)) return die(err);
  if (PMAN_init2(key, key, nullptr, 0, PMAN_ATTACH) != 0) return die("no PMAN table with key " + k.key + " (is its master running?)");
  if (as_json) {
    print_json(table_json());
  } else {
    PMAN_print();
    PMAN_print_prec();
  }
  PMAN_close(PMAN_CLLEAVE);
  return 0;
}

struct UpdArgs {
  KeyArgs key;
  std::string name;
  int period = -1, phase = -1, deadline = -1;
  bool next = false;
};

int cmd_msgupd(const UpdArgs& u) {
  key_t key = 0;
  std::string err;
  if (!parse_key(u.key, key, err)) return die(err);
  char flags = static_cast<char>((u.period >= 0 ? PMAN_UPD_PERIOD : 0) | (u.phase >= 0 ? PMAN_UPD_PHASE : 0) |
                                 (u.deadline >= 0 ? PMAN_UPD_DEADLINE : 0) | (u.next ? PMAN_UPD_ONNEXTACT : PMAN_UPD_IMEDIATE));
  if (PMAN_init2(key, key, nullptr, 0, PMAN_ATTACH) != 0) return die("no PMAN table with key " + u.key.key);
  std::string name = u.name;
  const int rc = PMAN_msgupd(name.data(), u.period, u.phase, u.deadline, flags);
  PMAN_close(PMAN_CLLEAVE);
  if (rc == -2) return die("no process " + u.name + " in the table");
  if (rc != 0) return die("PMAN_msgupd " + u.name + ": give --period >= 1, --phase >= 0 and/or --deadline >= 1 (" + std::to_string(rc) + ")");
  std::cout << "reflex-pman: " << u.name << ": timing change " << (u.next ? "held for its next activation" : "applied") << "\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"reflex-pman: CAMBADA's process manager tables (pman.conf, masters, live tables)"};
  app.require_subcommand(1);

  std::string check_file;
  bool check_json = false;
  auto* check = app.add_subcommand("check", "validate a pman.conf and print its processes");
  check->add_option("FILE", check_file, "pman.conf")->required();
  check->add_flag("--json", check_json, "print JSON");

  MasterArgs m;
  auto* master = app.add_subcommand("master", "be the PMAN master of a pman.conf: create the table, tick it periodically");
  master->add_option("FILE", m.file, "pman.conf")->required();
  add_key_options(master, m.key);
  master->add_option("--period-ms", m.period_ms, "tick period (default 50 ms: 20 fps)")->check(CLI::Range(1.0, 10000.0));
  master->add_option("--wait-attached", m.wait_attached, "hold the first tick until every process has attached (at most this many s)")
      ->check(CLI::Range(0.0, 3600.0));
  master->add_option("--ticks", m.ticks, "stop after this many ticks (default: until SIGINT/SIGTERM)");
  master->add_option("--prec", m.prec, "precedence PRED:SUCC (repeatable)");
  master->add_flag("--trace", m.trace, "save the trace (<time>-trace.txt) at the end");

  KeyArgs show_key;
  bool show_json = false;
  auto* show = app.add_subcommand("show", "print a live table (read-only)");
  add_key_options(show, show_key);
  show->add_flag("--json", show_json, "print JSON");

  UpdArgs u;
  auto* upd = app.add_subcommand("msgupd", "change a process's period / phase / deadline on line (PMAN_msgupd)");
  upd->add_option("NAME", u.name, "process name")->required();
  add_key_options(upd, u.key);
  upd->add_option("--period", u.period, "new period (ticks)");
  upd->add_option("--phase", u.phase, "new phase (ticks)");
  upd->add_option("--deadline", u.deadline, "new deadline (us)");
  upd->add_flag("--next", u.next, "at its next activation (default: now)");

  CLI11_PARSE(app, argc, argv);
  if (*check) return cmd_check(check_file, check_json);
  if (*master) return cmd_master(m);
  if (*show) return cmd_show(show_key, show_json);
  if (*upd) return cmd_msgupd(u);
  return 0;
}
