// PmanPublisher (pman_publish.hpp).
#include "linux_side/pipeline/pman_publish.hpp"

namespace reflex::pipeline {

Result<std::unique_ptr<PmanPublisher>> PmanPublisher::create(const RobotConfig& cfg, const std::vector<RuntimeProcess>& table,
                                                            PipelineShm& shm) {
  auto t = pman::HostTable::create(static_cast<key_t>(cfg.pman.key));
  if (!t) return fail(t.error().code, cfg.file + ": pman: " + t.error().message);
  std::unique_ptr<PmanPublisher> p(new PmanPublisher(std::move(*t), shm));
  for (std::size_t i = 0; i < table.size(); ++i) {
    if (table[i].kind != RuntimeKind::soft) continue;
    const auto& pc = cfg.processes[static_cast<std::size_t>(table[i].members.front())];
    const auto fp = frames_of(cfg, pc);
    const auto us = std::chrono::duration_cast<std::chrono::microseconds>(pc.period).count();
    auto e = p->table_.add(pc.name, dispatch::Timing{fp.period, fp.phase, static_cast<std::uint32_t>(us)}, pc.priority);
    if (!e) return fail(e.error().code, cfg.file + ": pman: " + e.error().message);
    p->entries_.push_back(Entry{*e, i, pc.tracker == kExternalTracker});
  }
  return p;
}

void PmanPublisher::tick() {
  for (const auto& e : entries_) {
    auto& b = shm_->process(e.block);
    if (auto r = table_.take_change(e.index)) {
      b.timing.post(r->change.fields, r->at_next_activation, r->change.value.period, r->change.value.phase,
                    r->change.value.deadline);
      ++forwarded_;
    }
    if (!e.external) {  // the host of an external process keeps its entry itself
      ActivationStats st;
      if (shm_->log(e.block).read_stats(st)) table_.mirror(e.index, st.activations, st.deadline_misses);
    }
  }
}

}  // namespace reflex::pipeline
