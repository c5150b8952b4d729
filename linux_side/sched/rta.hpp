// Fixed-priority response-time analysis with static offsets and release jitter, for preemptive
// tasks on fixed CPUs (partitioned SCHED_FIFO). Two bounds, the smaller is the answer (both are
// safe upper bounds):
//  * without offsets (Joseph & Pandya; Audsley et al.; Tindell's release jitter): R = J + w, w the
//    least fixed point of w = B + C + sum over higher-priority tasks j on the CPU of
//    ceil((w + J_j) / T_j) C_j — every task released together at the critical instant.
//  * with offsets (Tindell 1994, "Adding time-offsets to schedulability analysis", in the form of
//    Palencia & Gonzalez Harbour 1998, WCDO, without jitter): tasks of one *transaction* are
//    released at offset + k*T on one clock (here: the processes of one camera, released by its
//    frames); transactions have no known phase to each other. The worst case starts a busy period
//    at the release of some task of every transaction: for the analysed task's own transaction
//    every candidate release is tried (and every job of the task in the busy period), for the
//    others the largest demand over their candidates is taken (Tindell's upper bound). A
//    transaction is unrolled over the least common multiple of its periods (its hyperperiod).
//    Tasks with release jitter, or in no transaction, interfere as in the first bound; a task with
//    jitter of its own gets only the first bound.
// A task whose own and higher-priority load exceeds its CPU is unbounded; a response above the
// deadline is the first job's (later ones may be worse): the verdict is what counts then.
// Deadlines <= periods; equal priorities interfere both ways (SCHED_FIFO serves them in arrival
// order, the analysis assumes the worst). simulate() is the schedule itself, for timelines and to
// check the analysis in tests. [non-rt]: the admission check at start-up, reports, the planner.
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
  Duration offset{};          // first release, relative to its transaction's clock
  int transaction = -1;       // tasks with the same id >= 0 share that clock; -1: no known phase
};

struct TaskResult {
  std::string name;
  int cpu = 0;
  Duration response{};        // worst case (Duration::max() when it diverges: the CPU is overloaded)
  Duration deadline{};
  bool meets = false;
  std::string worst_interferer;  // the higher-priority task contributing most to `response`
  Duration interference{};       // what that one contributes
  Duration without_offsets{};    // the first bound alone (== response when offsets do not help)
  bool offsets_used = false;     // the offset bound was smaller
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

/// One stretch of a task running on a CPU in a simulated schedule.
struct Segment {
  std::size_t task = 0;       // index into the input
  int cpu = 0;
  Duration start{}, end{};
};

struct Schedule {
  std::vector<Segment> segments;           // in time order per CPU
  std::vector<Duration> worst_response;    // per input task, over the jobs released in the horizon
};

/// [non-rt] The preemptive fixed-priority schedule of `tasks` over [0, horizon): every transaction
/// starts at time 0 (its offsets on that clock), no jitter or blocking, each job runs its wcet.
/// Equal priorities run in release order. The response of a job that has not finished by the
/// horizon counts up to the horizon.
Schedule simulate(const std::vector<TaskModel>& tasks, Duration horizon);

/// [non-rt] Least common multiple of the periods of `tasks` (Duration::max() past one hour).
Duration hyperperiod(const std::vector<TaskModel>& tasks);

}  // namespace reflex::sched
