// The RTDB configuration: CAMBADA's rtdb.conf grammar and its generated item table (rtdb.ini), both
// parsed into one Config and checked; every error is "file:line: message" naming the offending token.
// Names become C macros (rtdb_user.h), so agents and items must be C identifiers that are not
// keywords and do not collide. Sizes of datatypes that only a compiler knows (C/C++ structs named
// with `headerfile`) stay unknown here until a table or `reflex-rtdb generate --probe` gives them.
//
//   rtdb.conf                                        rtdb.ini (what xrtdb writes, CAMBADA's format)
//   AGENTS = A, B, ... [;]                            ## comment
//   ITEM ID { datatype = T; [headerfile = F;]         # 0    A          <- agent block: number, name
//             [period = N;] }                         2    260      1   s   <- id size period s|l
//   SCHEMA Name { [shared = ID, ...;] [local = ...;] }
//   ASSIGNMENT { schema = Name; agents = A, ...; }
//   # comment to end of line
// headerfile defaults to T.h and period to 1, as in CAMBADA.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "shared/error.hpp"

namespace reflex::rtdb {

class TypeRegistry;

/// Where an item's size came from.
enum class SizeFrom : std::uint8_t {
  none,       // not known: a datatype of a headerfile, sized at build time (generate --probe)
  builtin,    // TypeRegistry (C scalars, reflex's own item structs)
  probe,      // compiled against its headerfile by generate --probe
  table,      // read from a generated item table
};

struct ItemDecl {
  std::string name;         // the ITEM id, e.g. BALL; a C identifier (it becomes #define BALL 0)
  std::string datatype;     // e.g. ReflexBall, "unsigned int"
  std::string headerfile;   // as written; empty: not given (see effective_headerfile())
  int period_ms = 1;        // CAMBADA's default 1
  std::size_t size = 0;     // bytes; 0 while size_from == none
  SizeFrom size_from = SizeFrom::none;
  int line = 0;

  /// The headerfile, or CAMBADA's default "<datatype>.h" when none was given.
  std::string effective_headerfile() const;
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
  enum class Format : std::uint8_t { conf, table };
  std::string file;         // as given, for messages
  Format format = Format::conf;
  std::vector<AgentDecl> agents;
  std::vector<ItemDecl> items;
  std::vector<SchemaDecl> schemas;

  /// [non-rt] Index of an agent / item by name, or -1.
  int agent_index(std::string_view name) const noexcept;
  int item_index(std::string_view name) const noexcept;
  /// [non-rt] Is item `id` stored for some agent (shared or local)? Only those need a size.
  bool assigned(int id) const noexcept;
};

/// [non-rt] Parse and check rtdb.conf text; `file` is used in messages only. Sizes stay unknown.
Result<Config> parse_config(std::string_view text, std::string_view file);

/// [non-rt] Parse a generated item table (CAMBADA's rtdb.ini format; the "## item" lines reflex adds
/// name the items). Every number is range-checked; sizes come with it (SizeFrom::table).
Result<Config> parse_table(std::string_view text, std::string_view file);

/// [non-rt] Read a file as rtdb.conf or as a table: ".ini" is a table, ".conf" a config, anything
/// else is recognised by its first significant line. Sizes of a config stay unknown.
Result<Config> read_config(const std::string& path);

/// [non-rt] read_config + resolve_sizes: what the runtime loads.
Result<Config> load_config(const std::string& path, const TypeRegistry& types);

/// [non-rt] Size every assigned item whose size is unknown from the registry. The error names the
/// item's line, its datatype and headerfile, and how to size it (generate --probe, then the table).
Result<void> resolve_sizes(Config& cfg, const TypeRegistry& types);

/// [non-rt] Check a size (from a probe or a table) against what this build stores.
Result<void> check_item_size(std::uint64_t size, std::string_view where);

/// [non-rt] rtdb_user.h as CAMBADA's xrtdb writes it: bare agent macros (#define CAMBADA_1 1),
/// N_AGENTS, item ids in declaration order, N_ITEMS; guard _CAMBADA_RTDB_USER_.
std::string generate_user_header(const Config& cfg);

/// [non-rt] rtdb.ini in CAMBADA's format ("# n NAME" blocks, "id size period s|l" lines). The items'
/// names ride in "## item" comment lines, which CAMBADA's reader skips. Every item of an agent must
/// have a size. `basename` names the file in its banner.
Result<std::string> generate_table(const Config& cfg, std::string_view basename = "rtdb.ini");

/// Which rule of default_config_path() found the config.
enum class ConfigFrom : std::uint8_t { named, env, cambada_layout, installed };

struct ConfigChoice {
  std::string path;
  ConfigFrom from = ConfigFrom::named;
};

/// [non-rt] default_config_path() with the rule that found it. A program that found none of its own
/// (ConfigFrom::installed) should say so: that file's item ids are reflex's, not the program's.
Result<ConfigChoice> find_config(std::string_view explicit_path = {});

/// [non-rt] The config a program uses when none is named, in this order:
///   1. `explicit_path` (DB_set_config_file, OpenOptions::config_path), then $REFLEX_RTDB_CONF;
///   2. the program's CAMBADA layout: ../config/rtdb.ini from the working directory (CAMBADA's
///      CONFIG_FILE), then <dir of the executable>/../config/rtdb.ini;
///   3. rtdb.conf in the installed sysconfdir (reflex/rtdb.conf beside the installed library,
///      and the configured absolute one).
/// A named file that does not exist is an error, not a reason to look further. Otherwise the error
/// lists every path tried.
Result<std::string> default_config_path(std::string_view explicit_path = {});

/// [non-rt] Is `s` usable as a generated macro: a C identifier, not a C/C++ keyword, not a name the
/// RTDB headers define (N_AGENTS, SELF, MAX_RECS, ...)? Empty string if so, else why not.
std::string why_not_a_macro_name(std::string_view s);

}  // namespace reflex::rtdb
