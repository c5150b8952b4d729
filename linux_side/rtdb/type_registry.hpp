// TypeRegistry: datatype name -> size in bytes, for resolving rtdb.conf item sizes at run time.
// Sizes path: the runtime resolves sizes with this registry (the C scalars and reflex's own item
// structs of include/reflex_items.h, all compiled in, so sizes are exact for this build and no
// generator step is needed for reflex's items). Datatypes from other headers (CAMBADA-style
// foreign structs) go through the generator path instead: `reflex-rtdb generate --probe` compiles
// a tiny probe against their headerfiles to learn sizeof (as CAMBADA's xrtdb did) and writes the
// table that the runtime then loads with REFLEX_RTDB_CONF=<table>.ini.
#pragma once

#include <cstddef>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace reflex::rtdb {

class TypeRegistry {
 public:
  /// [non-rt] C scalars (char..double, <stdint.h> types, bool) and the Reflex* item structs.
  static const TypeRegistry& builtin();

  /// [non-rt] Add or replace a datatype (e.g. for tests and benchmarks).
  void add(std::string name, std::size_t size);
  /// [non-rt] Size of a datatype; whitespace inside the name is normalised ("unsigned  int").
  std::optional<std::size_t> size_of(std::string_view datatype) const;
  std::vector<std::string> names() const;

 private:
  std::map<std::string, std::size_t, std::less<>> sizes_;
};

/// [non-rt] "unsigned   int " -> "unsigned int".
std::string normalise_datatype(std::string_view s);

}  // namespace reflex::rtdb
