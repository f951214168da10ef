// Files embedded in the executable at build time (web page, JSON Schemas,
// OpenAPI description), looked up by their repository path, e.g. "web/index.html".
#pragma once
#include <optional>
#include <string_view>

namespace shearfoil::contract {
struct asset {
  std::string_view path;
  std::string_view data;
};
std::optional<std::string_view> find_asset(std::string_view path);
}  // namespace shearfoil::contract
