// Fixed-priority response-time analysis (Joseph & Pandya; Audsley et al.; Tindell's release
// jitter): for each task on a CPU, the worst-case response R = J + w, where w is the least fixed
// point of w = B + C + sum over higher-priority tasks j on the same CPU of ceil((w + J_j) / T_j) C_j.
// A task meets its deadline iff R <= D. Preemptive, independent tasks, deadlines <= periods;
// equal priorities interfere both ways (SCHED_FIFO serves them in arrival order, the analysis
// assumes the worst). Offsets are not used here (ignoring them is safe: it can only add
// interference). [non-rt]: used by the admission check at start-up and by the reports.
#pragma once

#include <string>
#include <vector>

#include "shared/clock.hpp"

namespace reflex::sched {

struct TaskModel {
  std::string name;
  int cpu = 0;
  int priority = 0;           // larger runs first (SCHED_FIFO)
  Duration period{};          // minimum inter-arrival time, > 0
  Duration deadline{};        // relative; 0 = the period
  Duration wcet{};            // worst-case execution time
  Duration jitter{};          // release jitter
  Duration blocking{};        // longest time a lower-priority task can hold it off
  bool analysed = true;       // false: only interferes (e.g. a capture process), no verdict of its own
};

struct TaskResult {
  std::string name;
  int cpu = 0;
  Duration response{};        // worst case (Duration::max() when it diverges: the CPU is overloaded)
  Duration deadline{};
  bool meets = false;
  std::string worst_interferer;  // the higher-priority task contributing most to `response`
  Duration interference{};       // what that one contributes
};

struct CpuLoad {
  int cpu = 0;
  double utilisation = 0;     // sum of C/T of the tasks on it
};

struct Analysis {
  std::vector<TaskResult> tasks;   // the analysed ones, in input order
  std::vector<CpuLoad> cpus;       // every CPU that has a task, ascending
  bool schedulable() const noexcept;
};

/// Analyse a task set. Tasks with a period or cost of 0 are ignored.
Analysis analyse(const std::vector<TaskModel>& tasks);

/// [non-rt] One line per analysed task, for people: name, CPU, R, D, verdict, worst interferer.
std::string describe(const Analysis& a);

}  // namespace reflex::sched
