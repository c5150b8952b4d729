// Runtime table, shm names and the pipeline region (see runtime.hpp).
#include "linux_side/pipeline/runtime.hpp"

#include <algorithm>
#include <cctype>
#include <cstring>

#include "shared/frame_pool.hpp"

namespace reflex::pipeline {

std::vector<RuntimeProcess> runtime_table(const RobotConfig& cfg) {
  std::vector<RuntimeProcess> t;
  if (cfg.architecture == Architecture::modular) {
    for (std::size_t i = 0; i < cfg.processes.size(); ++i) {
      const auto& p = cfg.processes[i];
      RuntimeProcess r;
      r.name = p.name;
      r.tracker = p.tracker;
      r.camera = cfg.camera_index(p.camera);
      r.priority = p.priority;
      r.period = p.period;
      r.offset = p.offset;
      r.kind = p.klass == TaskClass::hard ? RuntimeKind::hard : RuntimeKind::soft;
      r.members = {static_cast<int>(i)};
      t.push_back(std::move(r));
    }
    return t;
  }
  for (std::size_t c = 0; c < cfg.cameras.size(); ++c) {
    RuntimeProcess r;
    auto n = cfg.cameras[c].name;
    if (!n.empty()) n[0] = static_cast<char>(std::toupper(static_cast<unsigned char>(n[0])));
    r.name = n + "vision";
    r.tracker = "all";
    r.camera = static_cast<int>(c);
    r.period = cfg.cameras[c].period();
    r.kind = RuntimeKind::monolithic;
    for (std::size_t i = 0; i < cfg.processes.size(); ++i) {
      if (cfg.processes[i].camera != cfg.cameras[c].name) continue;
      r.members.push_back(static_cast<int>(i));
      r.priority = std::max(r.priority, cfg.processes[i].priority);
    }
    t.push_back(std::move(r));
  }
  return t;
}

ShmNames shm_names(const RobotConfig& cfg) {
  ShmNames n;
  n.pipeline = cfg.instance + ".pipeline";
  for (const auto& c : cfg.cameras) n.pools.push_back(cfg.instance + ".frames." + c.name);
  n.exec = cfg.instance + ".exec";
  n.rtdb = cfg.instance == "reflex" ? "" : cfg.instance + ".rtdb." + cfg.agent;
  return n;
}

std::uint32_t pool_readers(const RobotConfig& cfg, int camera) {
  std::uint32_t users = 0;
  for (const auto& p : cfg.processes) users += cfg.camera_index(p.camera) == camera;
  return std::min<std::uint32_t>(users + 3, kFramePoolMaxReaders);
}

PipelineShm::PipelineShm(shm::Region r) noexcept
    : region_(std::move(r)), hdr_(static_cast<PipelineHeader*>(region_.payload())) {}

Result<PipelineShm> PipelineShm::create(const RobotConfig& cfg, const std::vector<RuntimeProcess>& table) {
  if (table.size() > kMaxRuntimeProcesses || cfg.cameras.size() > kMaxRuntimeCameras)
    return fail(Errc::invalid_argument, "too many processes or cameras for the pipeline layout");
  const auto names = shm_names(cfg);
  const auto bytes = pipeline_payload_bytes(table.size(), cfg.trace_ring);
  shm::CreateOptions opts;
  auto region = shm::Region::create(names.pipeline, kPipelineKind, kPipelineLayoutVersion, bytes, opts);
  if (!region) return Unexpected<Error>{region.error()};
  PipelineShm s(std::move(*region));
  auto* base = static_cast<std::byte*>(s.region_.payload());
  std::memset(base, 0, bytes);
  auto& h = *new (base) PipelineHeader{};
  h.camera_count = static_cast<std::uint32_t>(cfg.cameras.size());
  h.process_count = static_cast<std::uint32_t>(table.size());
  h.architecture = static_cast<std::uint8_t>(cfg.architecture);
  for (std::size_t c = 0; c < cfg.cameras.size(); ++c) {
    copy_name(h.cameras[c].name, cfg.cameras[c].name);
    h.cameras[c].period = cfg.cameras[c].period();
  }
  std::size_t off = align64(sizeof(PipelineHeader));
  for (std::size_t i = 0; i < table.size(); ++i) {
    auto& b = h.processes[i];
    const auto& r = table[i];
    copy_name(b.name, r.name);
    copy_name(b.tracker, r.tracker);
    b.camera = r.camera;
    b.priority = r.priority;
    b.period = r.period;
    b.offset = r.offset;
    b.kind = static_cast<std::uint8_t>(r.kind);
    b.wake.init();
    if (r.kind == RuntimeKind::soft) {
      b.activation_ring_offset = off;
      (void)SpscRing<ActivationRecord>::create(base + off, activation_ring_bytes(), kActivationRingCapacity);
    }
    off += activation_ring_bytes();
    b.trace_ring_offset = off;
    b.trace_ring_bytes = trace_ring_bytes(cfg.trace_ring);
    (void)SpscRing<report::TraceRecord>::create(base + off, b.trace_ring_bytes, cfg.trace_ring);
    off += b.trace_ring_bytes;
  }
  return s;
}

Result<PipelineShm> PipelineShm::open(const RobotConfig& cfg) {
  const auto names = shm_names(cfg);
  const auto bytes = pipeline_payload_bytes(runtime_table(cfg).size(), cfg.trace_ring);
  auto region = shm::Region::open(names.pipeline, kPipelineKind, kPipelineLayoutVersion, bytes);
  if (!region) return Unexpected<Error>{region.error()};
  return PipelineShm(std::move(*region));
}

SpscRing<ActivationRecord> PipelineShm::activation_ring(std::size_t i) const noexcept {
  auto* base = static_cast<std::byte*>(region_.payload());
  return *SpscRing<ActivationRecord>::attach(base + hdr_->processes[i].activation_ring_offset, activation_ring_bytes());
}

SpscRing<report::TraceRecord> PipelineShm::trace_ring(std::size_t i) const noexcept {
  auto* base = static_cast<std::byte*>(region_.payload());
  const auto& b = hdr_->processes[i];
  return *SpscRing<report::TraceRecord>::attach(base + b.trace_ring_offset, b.trace_ring_bytes);
}

}  // namespace reflex::pipeline
