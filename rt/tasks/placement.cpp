// Placement of the camera tasks (see placement.hpp).
#include "rt/tasks/placement.hpp"

namespace reflex::tasks {

std::vector<int> hard_task_cpus(const pipeline::RobotConfig& cfg, std::size_t cameras, long online) {
  std::vector<int> pool = cfg.policy.rt_cpus;
  if (pool.empty())
    for (long c = 0; c < online; ++c) pool.push_back(static_cast<int>(c));
  if (pool.empty()) pool.push_back(0);
  std::vector<int> out;
  for (std::size_t c = 0; c < cameras; ++c) out.push_back(pool[c % pool.size()]);
  return out;
}

}  // namespace reflex::tasks
