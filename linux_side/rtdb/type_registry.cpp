// Built-in datatypes: C scalars and reflex's item structs, sized by this compiler.
#include "linux_side/rtdb/type_registry.hpp"

#include <cstdint>
#include <sstream>

#include "linux_side/rtdb/include/reflex_items.h"

namespace reflex::rtdb {

std::string normalise_datatype(std::string_view s) {
  std::istringstream in{std::string(s)};
  std::string w, out;
  while (in >> w) {
    if (!out.empty()) out += ' ';
    out += w;
  }
  return out;
}

const TypeRegistry& TypeRegistry::builtin() {
  static const TypeRegistry reg = [] {
    TypeRegistry r;
    r.add("char", sizeof(char));
    r.add("signed char", sizeof(signed char));
    r.add("unsigned char", sizeof(unsigned char));
    r.add("short", sizeof(short));
    r.add("unsigned short", sizeof(unsigned short));
    r.add("int", sizeof(int));
    r.add("unsigned", sizeof(unsigned));
    r.add("unsigned int", sizeof(unsigned int));
    r.add("long", sizeof(long));
    r.add("unsigned long", sizeof(unsigned long));
    r.add("long long", sizeof(long long));
    r.add("unsigned long long", sizeof(unsigned long long));
    r.add("float", sizeof(float));
    r.add("double", sizeof(double));
    r.add("bool", sizeof(bool));
    r.add("_Bool", sizeof(bool));
    r.add("int8_t", 1);
    r.add("uint8_t", 1);
    r.add("int16_t", 2);
    r.add("uint16_t", 2);
    r.add("int32_t", 4);
    r.add("uint32_t", 4);
    r.add("int64_t", 8);
    r.add("uint64_t", 8);
    r.add("size_t", sizeof(std::size_t));
    r.add("ReflexBall", sizeof(ReflexBall));
    r.add("ReflexGoal", sizeof(ReflexGoal));
    r.add("ReflexPost", sizeof(ReflexPost));
    r.add("ReflexGoals", sizeof(ReflexGoals));
    r.add("ReflexPosts", sizeof(ReflexPosts));
    r.add("ReflexLinePoint", sizeof(ReflexLinePoint));
    r.add("ReflexFieldLines", sizeof(ReflexFieldLines));
    r.add("ReflexObstacles", sizeof(ReflexObstacles));
    r.add("ReflexTaskHealth", sizeof(ReflexTaskHealth));
    r.add("ReflexVisionHealth", sizeof(ReflexVisionHealth));
    r.add("ReflexPose", sizeof(ReflexPose));
    r.add("ReflexWorldBall", sizeof(ReflexWorldBall));
    r.add("ReflexWorldObstacles", sizeof(ReflexWorldObstacles));
    r.add("ReflexSimTruth", sizeof(ReflexSimTruth));
    return r;
  }();
  return reg;
}

void TypeRegistry::add(std::string name, std::size_t size) { sizes_[normalise_datatype(name)] = size; }

std::optional<std::size_t> TypeRegistry::size_of(std::string_view datatype) const {
  auto it = sizes_.find(normalise_datatype(datatype));
  if (it == sizes_.end()) return std::nullopt;
  return it->second;
}

std::vector<std::string> TypeRegistry::names() const {
  std::vector<std::string> v;
  for (const auto& [k, s] : sizes_) v.push_back(k);
  return v;
}

}  // namespace reflex::rtdb
