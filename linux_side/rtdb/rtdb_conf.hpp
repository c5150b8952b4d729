// rtdb.conf: the CAMBADA RTDB configuration grammar, parsed and checked, plus the item table
// ("id size period s|l" per agent) that `reflex-rtdb generate` writes and the runtime can load.
// Every error names file, line and the offending token or key; ids are declaration order.
//
//   AGENTS = A, B, ...;
//   ITEM ID { datatype = T; [headerfile = F;] [period = N;] }
//   SCHEMA Name { [shared = ID, ...;] [local = ID, ...;] }
//   ASSIGNMENT { schema = Name; agents = A, ...; }
//   # comment to end of line
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "shared/error.hpp"

namespace reflex::rtdb {

class TypeRegistry;

struct ItemDecl {
  std::string name;         // the ITEM id, e.g. BALL
  std::string datatype;     // e.g. ReflexBall, "unsigned int"
  std::string headerfile;   // may be empty
  int period_ms = 0;        // 0: not given (not published periodically)
  std::size_t size = 0;     // resolved by resolve_sizes() or read from a table; 0 = unresolved
  int line = 0;
};

struct SchemaDecl {
  std::string name;
  std::vector<int> shared;  // item ids
  std::vector<int> local;
  int line = 0;
};

struct AgentDecl {
  std::string name;
  int schema = -1;          // index into Config::schemas (-1 when loaded from a table)
  std::vector<int> shared;  // item ids, in schema order
  std::vector<int> local;
  int line = 0;
};

struct Config {
  std::string file;         // as given, for messages
  std::vector<AgentDecl> agents;
  std::vector<ItemDecl> items;
  std::vector<SchemaDecl> schemas;

  /// [non-rt] Index of an agent / item by name, or -1.
  int agent_index(std::string_view name) const noexcept;
  int item_index(std::string_view name) const noexcept;
};

/// [non-rt] Parse and check rtdb.conf text; `file` is used in messages only. Sizes are left 0.
Result<Config> parse_config(std::string_view text, std::string_view file);

/// [non-rt] Read and parse a file. A file whose name ends in ".ini" is read as a generated table
/// (sizes included); anything else as rtdb.conf, whose sizes are then resolved with `types`.
Result<Config> load_config(const std::string& path, const TypeRegistry& types);

/// [non-rt] Fill ItemDecl::size from the registry; the error names the item's line and datatype.
Result<void> resolve_sizes(Config& cfg, const TypeRegistry& types);

/// [non-rt] The item-id header (`#define BALL 0`..., like CAMBADA's xrtdb), including the items'
/// headerfiles.
std::string generate_header(const Config& cfg);

/// [non-rt] The per-agent table: "[agent]" lines, then "id size period s|l  # NAME datatype".
std::string generate_table(const Config& cfg);

/// [non-rt] Parse a generated table back into a Config (schemas empty, items named from comments).
Result<Config> parse_table(std::string_view text, std::string_view file);

/// [non-rt] The config file to use: $REFLEX_RTDB_CONF if set; else the first that exists of
/// ./config/rtdb.conf, <exe dir>/../share/reflex/rtdb.conf, <exe dir>/../config/rtdb.conf,
/// <exe dir>/../../config/rtdb.conf, <exe dir>/../../../config/rtdb.conf (build trees), the
/// installed <sysconfdir>/reflex/rtdb.conf and the source tree's config/rtdb.conf. The error
/// lists what was tried.
Result<std::string> default_config_path();

}  // namespace reflex::rtdb
