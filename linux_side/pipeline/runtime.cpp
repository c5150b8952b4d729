// Runtime table, shm names, the pipeline region and the camera dispatchers (see runtime.hpp).
#include "linux_side/pipeline/runtime.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>

#include "shared/frame_pool.hpp"
#include "shared/layout.hpp"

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

FramePeriod frames_of(const RobotConfig& cfg, const ProcessConfig& p) {
  const int cam = std::max(0, cfg.camera_index(p.camera));
  const double cms = to_ms(cfg.cameras[static_cast<std::size_t>(cam)].period());
  const auto pf = std::llround(to_ms(p.period) / cms);
  const auto of = std::llround(to_ms(p.offset) / cms);
  FramePeriod f;
  f.period = static_cast<std::uint32_t>(pf < 1 ? 1 : pf);
  f.phase = static_cast<std::uint32_t>(of < 0 ? 0 : of) % f.period;
  return f;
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
  h.log_capacity = cfg.trace_ring;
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
    b.dispatch.wake.init();
    if (r.kind == RuntimeKind::soft) {
      b.release_ring_offset = off;
      (void)SpscRing<Release>::create(base + off, release_ring_bytes(), kReleaseRingCapacity);
    }
    off += release_ring_bytes();
    b.log_offset = off;
    b.log_bytes = ActivationLog::bytes_for(cfg.trace_ring);
    (void)ActivationLog::create(base + off, b.log_bytes, cfg.trace_ring);
    off += b.log_bytes;
  }
  return s;
}

Result<void> PipelineShm::check() const {
  // Everything below is read from shared memory: checked before any of it is used.
  const auto& h = *hdr_;
  const std::size_t size = region_.payload_size();
  const auto bad = [&](const std::string& what) {
    return fail(Errc::size_mismatch, "pipeline region " + region_.name() + ": " + what + " (a corrupt or foreign region)");
  };
  if (h.camera_count > kMaxRuntimeCameras || h.process_count > kMaxRuntimeProcesses) return bad("camera/process count out of range");
  for (std::uint32_t i = 0; i < h.process_count; ++i) {
    const auto& b = h.processes[i];
    const auto within = [&](std::uint64_t o, std::uint64_t n) { return o % 64 == 0 && o >= sizeof(PipelineHeader) && n <= size && o <= size - n; };
    if (b.kind > static_cast<std::uint8_t>(RuntimeKind::monolithic)) return bad("process " + std::to_string(i) + ": unknown kind");
    if (b.camera < 0 || static_cast<std::uint32_t>(b.camera) >= h.camera_count) return bad("process " + std::to_string(i) + ": camera out of range");
    if (!within(b.log_offset, b.log_bytes) || !ActivationLog::attach(static_cast<std::byte*>(region_.payload()) + b.log_offset, b.log_bytes))
      return bad("process " + std::to_string(i) + ": activation log outside the region or corrupt");
    if (b.kind == static_cast<std::uint8_t>(RuntimeKind::soft) &&
        (!within(b.release_ring_offset, release_ring_bytes()) ||
         !SpscRing<Release>::attach(static_cast<std::byte*>(region_.payload()) + b.release_ring_offset, release_ring_bytes())))
      return bad("process " + std::to_string(i) + ": release ring outside the region or corrupt");
  }
  return {};
}

Result<PipelineShm> PipelineShm::open(const RobotConfig& cfg) {
  const auto names = shm_names(cfg);
  const auto bytes = pipeline_payload_bytes(runtime_table(cfg).size(), cfg.trace_ring);
  auto region = shm::Region::open(names.pipeline, kPipelineKind, kPipelineLayoutVersion, bytes);
  if (!region) return Unexpected<Error>{region.error()};
  PipelineShm s(std::move(*region));
  if (auto c = s.check(); !c) return Unexpected<Error>{c.error()};
  return s;
}

SpscRing<Release> PipelineShm::release_ring(std::size_t i) const noexcept {
  auto* base = static_cast<std::byte*>(region_.payload());
  return *SpscRing<Release>::attach(base + hdr_->processes[i].release_ring_offset, release_ring_bytes());
}

ActivationLog PipelineShm::log(std::size_t i) const noexcept {
  const auto& b = hdr_->processes[i];
  return *ActivationLog::attach(static_cast<std::byte*>(region_.payload()) + b.log_offset, b.log_bytes);
}

ActivationLog PipelineShm::take_over_log(std::size_t i) const noexcept {
  const auto& b = hdr_->processes[i];
  return *ActivationLog::take_over(static_cast<std::byte*>(region_.payload()) + b.log_offset, b.log_bytes);
}

Result<std::unique_ptr<CameraDispatch>> make_camera_dispatch(const RobotConfig& cfg, const std::vector<RuntimeProcess>& table,
                                                              const PipelineShm& shm, int camera) {
  auto d = std::make_unique<CameraDispatch>();
  d->dispatcher = dispatch::Dispatcher(cfg.policy.overload);
  for (std::size_t i = 0; i < table.size(); ++i) {
    if (table[i].camera != camera || table[i].kind != RuntimeKind::soft) continue;
    const auto fp = frames_of(cfg, cfg.processes[static_cast<std::size_t>(table[i].members.front())]);
    d->rings.push_back(std::make_unique<SpscRing<Release>>(shm.release_ring(i)));
    dispatch::Target t;
    t.period = fp.period;
    t.phase = fp.phase;
    t.slot = &shm.process(i).dispatch;
    t.ring = d->rings.back().get();
    t.timing = &shm.process(i).timing;  // on-line changes (PMAN_msgupd on the published table)
    if (!d->dispatcher.add(t))
      return fail(Errc::invalid_argument, "camera " + cfg.cameras[static_cast<std::size_t>(camera)].name + ": more than " +
                                              std::to_string(dispatch::Dispatcher::kMaxTargets) + " soft processes");
    d->processes.push_back(i);
  }
  // Precedences (`after:`), between targets of this dispatcher.
  auto target_of = [&](const std::string& name) -> int {
    for (std::size_t k = 0; k < d->processes.size(); ++k)
      if (table[d->processes[k]].name == name) return static_cast<int>(k);
    return -1;
  };
  for (std::size_t k = 0; k < d->processes.size(); ++k) {
    const auto& pc = cfg.processes[static_cast<std::size_t>(table[d->processes[k]].members.front())];
    for (const auto& a : pc.after) {
      const int pred = target_of(a);
      if (pred < 0 || !d->dispatcher.add_precedence(static_cast<std::size_t>(pred), k))
        return fail(Errc::invalid_argument, cfg.file + ": processes." + pc.name + ".after: '" + a +
                                                "' would close a cycle of precedences (nothing in it would ever run)");
    }
  }
  return d;
}

}  // namespace reflex::pipeline
