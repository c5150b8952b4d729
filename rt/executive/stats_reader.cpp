// ExecStatsReader implementation.
#include "rt/executive/stats_reader.hpp"

namespace reflex::exec {

Result<ExecStatsReader> ExecStatsReader::open(const std::string& shm_name) {
  const auto info = shm::Region::inspect(shm_name);
  if (!info.exists)
    return fail(Errc::not_found, "no executive region \"" + shm_name + "\" (is the executive running? its config's shm_name)");
  auto r = shm::Region::open(shm_name, kExecKind, kExecLayoutVersion, info.payload_size);
  if (!r) return Unexpected<Error>{r.error()};
  ExecStatsReader rd(std::move(*r));
  const auto& h = rd.header();
  if (h.task_count > kMaxTasks || exec_payload_bytes(h.task_count, h.trace_capacity) > rd.region_.payload_size())
    return fail(Errc::size_mismatch, "executive region \"" + shm_name + "\": header does not match its size");
  auto* base = static_cast<std::byte*>(rd.region_.payload());
  for (std::uint32_t i = 0; i < h.task_count; ++i) {
    const TaskSlot& s = h.tasks[i];
    TaskInfo ti;
    ti.name.assign(s.name, strnlen(s.name, kNameLen));
    ti.module.assign(s.module, strnlen(s.module, kNameLen));
    ti.priority = s.priority;
    ti.cpu = s.cpu;
    ti.event = s.release == 1;
    ti.best_effort = s.best_effort != 0;
    ti.period = s.period;
    ti.deadline = s.deadline;
    ti.watchdog = s.watchdog;
    rd.infos_.push_back(ti);
    rd.cells_.push_back(LatestCell<TaskStats>::attach(base + s.stats_offset));
    auto ring = SpscRing<TraceRecord>::attach(base + s.trace_offset, s.trace_bytes);
    if (!ring) return fail(Errc::size_mismatch, "executive region \"" + shm_name + "\": trace ring of " + ti.name + " is corrupt");
    rd.rings_.push_back(*ring);
  }
  return rd;
}

bool ExecStatsReader::creator_alive() const { return shm::process_alive(header().pid); }

}  // namespace reflex::exec
