// ExecStatsReader implementation.
#include "rt/executive/stats_reader.hpp"

#include "shared/layout.hpp"

namespace reflex::exec {

Result<ExecStatsReader> ExecStatsReader::open(const std::string& shm_name) {
  const auto info = shm::Region::inspect(shm_name);
  if (!info.exists)
    return fail(Errc::not_found, "no executive region \"" + shm_name + "\" (is the executive running? its config's shm_name)");
  auto r = shm::Region::open(shm_name, kExecKind, kExecLayoutVersion, info.payload_size);
  if (!r) return Unexpected<Error>{r.error()};
  ExecStatsReader rd(std::move(*r));
  const auto& h = rd.header();
  const std::size_t size = rd.region_.payload_size();
  if (h.task_count > kMaxTasks || align64(sizeof(ExecHeader)) > size)
    return fail(Errc::size_mismatch, "executive region \"" + shm_name + "\": header does not match its size");
  auto* base = static_cast<std::byte*>(rd.region_.payload());
  for (std::uint32_t i = 0; i < h.task_count; ++i) {
    const TaskSlot& s = h.tasks[i];
    TaskInfo ti;
    ti.name = read_name(s.name);
    ti.module = read_name(s.module);
    ti.priority = s.priority;
    ti.cpu = s.cpu;
    ti.event = s.release == 1;
    ti.best_effort = s.best_effort != 0;
    ti.period = s.period;
    ti.deadline = s.deadline;
    ti.watchdog = s.watchdog;
    ti.hosted = s.log_offset == 0;
    rd.infos_.push_back(ti);
    if (ti.hosted) {
      rd.logs_.emplace_back();
      continue;
    }
    // Offsets and sizes come from shared memory: checked before use.
    if (s.log_offset % 64 != 0 || s.log_offset < align64(sizeof(ExecHeader)) || s.log_bytes > size ||
        s.log_offset > size - s.log_bytes)
      return fail(Errc::size_mismatch, "executive region \"" + shm_name + "\": log of " + ti.name + " lies outside the region");
    auto log = ActivationLog::attach(base + s.log_offset, s.log_bytes);
    if (!log) return fail(Errc::size_mismatch, "executive region \"" + shm_name + "\": activation log of " + ti.name + " is corrupt");
    rd.logs_.emplace_back(*log);
  }
  return rd;
}

bool ExecStatsReader::creator_alive() const { return shm::process_alive(header().pid); }

}  // namespace reflex::exec
