// ModuleRegistry: a fixed table filled during static initialisation (no allocation, no order
// dependency: the table is constant-initialised, so registering from any translation unit's
// static initialiser is safe).
#include "rt/executive/module.hpp"

#include <array>
#include <cstring>

namespace reflex::exec {
namespace {
struct Table {
  std::array<ModuleDesc, ModuleRegistry::kMaxModules> mods{};
  std::size_t n = 0;
};
constinit Table g_table{};
}  // namespace

bool ModuleRegistry::add(const ModuleDesc& d) noexcept {
  if (d.name == nullptr || d.body == nullptr || g_table.n >= kMaxModules) return false;
  if (find(d.name) != nullptr) return false;  // first registration wins; duplicates are a link-time bug
  g_table.mods[g_table.n++] = d;
  return true;
}

const ModuleDesc* ModuleRegistry::find(std::string_view name) noexcept {
  for (std::size_t i = 0; i < g_table.n; ++i)
    if (name == g_table.mods[i].name) return &g_table.mods[i];
  return nullptr;
}

std::vector<std::string> ModuleRegistry::names() {
  std::vector<std::string> v;
  for (std::size_t i = 0; i < g_table.n; ++i) v.emplace_back(g_table.mods[i].name);
  return v;
}

}  // namespace reflex::exec
