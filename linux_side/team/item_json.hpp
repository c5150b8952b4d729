// item_to_json: the reflex RTDB items (reflex_items.h) as JSON for the monitor, its web view and
// --json, by item name and checked size. Data-driven on purpose: a field added to a struct is one
// line here, and the web page shows whatever keys arrive.
#pragma once

#include <nlohmann/json.hpp>

#include <cstddef>
#include <span>
#include <string_view>

namespace reflex::team {

/// [non-rt] The decoded item, or null when the name is not one of reflex's structs or the size
/// differs from the struct's (never reads past `bytes`).
nlohmann::json item_to_json(std::string_view name, std::span<const std::byte> bytes);

}  // namespace reflex::team
