// RoleContext and the children's signal set-up (see role.hpp).
#include "linux_side/pipeline/role.hpp"

#include <sys/prctl.h>

#include <csignal>
#include <cstdio>

namespace reflex::pipeline {

std::atomic<bool> g_child_stop{false};

namespace {
void on_term(int) { g_child_stop.store(true, std::memory_order_relaxed); }
}  // namespace

void child_signals() {
  std::signal(SIGINT, SIG_IGN);
  std::signal(SIGTERM, on_term);
  ::prctl(PR_SET_PDEATHSIG, SIGTERM);
}

int role_failed(const std::string& who, const Error& e) {
  std::fprintf(stderr, "%s: %s\n", who.c_str(), e.message.c_str());
  return 1;
}

Result<rtdb::Rtdb> open_rtdb(const RobotConfig& cfg, bool create) {
  rtdb::OpenOptions o;
  o.config_path = cfg.rtdb_conf;
  o.agent = cfg.agent;
  o.region_name = shm_names(cfg).rtdb;
  o.create = create;
  return rtdb::Rtdb::open(o);
}

Result<std::unique_ptr<RoleContext>> RoleContext::open(const RoleArgs& a, const std::string& who, const RoleNeeds& n) {
  std::unique_ptr<RoleContext> c(new RoleContext(a, who));
  auto shm = PipelineShm::open(a.cfg);
  if (!shm) return Unexpected<Error>{shm.error()};
  c->shm_.emplace(std::move(*shm));
  if (n.camera >= 0) {
    auto pool = FramePool::open(shm_names(a.cfg).pools[static_cast<std::size_t>(n.camera)]);
    if (!pool) return Unexpected<Error>{pool.error()};
    c->pool_.emplace(std::move(*pool));
    if (n.pool_writer) {
      if (auto w = c->pool_->become_writer(); !w) return Unexpected<Error>{w.error()};
    } else {
      auto r = c->pool_->register_reader();
      if (!r) return Unexpected<Error>{r.error()};
      c->reader_ = *r;
      c->registered_ = true;
    }
  }
  if (n.rtdb) {
    auto db = open_rtdb(a.cfg, false);
    if (!db) return Unexpected<Error>{db.error()};
    c->db_.emplace(std::move(*db));
  }
  if (n.assets) {
    if (a.assets) {
      c->assets_ = a.assets;
    } else {
      auto l = VisionAssets::load(a.cfg);
      if (!l) return Unexpected<Error>{l.error()};
      c->own_assets_ = std::move(*l);
      c->assets_ = c->own_assets_.get();
    }
  }
  return c;
}

RoleContext::~RoleContext() {
  if (registered_ && pool_) (void)pool_->unregister_reader(reader_);
}

bool RoleContext::stopping() const noexcept {
  return g_child_stop.load(std::memory_order_relaxed) || shm_->header().stop.load(std::memory_order_acquire);
}

}  // namespace reflex::pipeline
