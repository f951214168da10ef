// Internal to the contract layer: message and pointer text helpers, and the
// wind-field checks shared by the
// wind-field documents (windfield.cpp) and the inline grid of a case's
// wind_field onset (case_json.cpp). Not for the service: use
// parse_windfield / windfield_from_csv from case_json.hpp.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "contract/case_json.hpp"

namespace shearfoil::server::detail {

inline constexpr std::size_t max_field_nodes = 250000;
inline constexpr int max_field_side = 100000;        // solver::gridded_wind::validate's limit
inline constexpr double max_field_position = 1e7;    // |x0|, |z0|, dx, dz, in the field's unit
inline constexpr double max_field_extent = 1e8;      // |x0 + (nx - 1) dx|, ...
inline constexpr double max_field_wind = 1e4;        // |u|, |w|, in the field's unit

// A user-supplied string made safe for a one-line message: control characters
// escaped, cut to `limit` bytes at a UTF-8 boundary (then "…" appended).
std::string printable(std::string_view s, std::size_t limit = 60);

// RFC 6901 escaping of one JSON-pointer reference token ("~" -> "~0", "/" -> "~1").
std::string escape_token(std::string_view t);

// "m" / "ft" and "m/s" / "ft/s" / "kt"; false for anything else.
bool length_unit_of(std::string_view name, solver::length_unit& out);
bool speed_unit_of(std::string_view name, solver::speed_unit& out);

// Checks the grid members x0, z0, dx, dz, nx, nz, u, w of the object `g`,
// appending one error per failing member (at most one per array) with
// pointers `prefix` + "/u/17" etc. Accepts integral floats for nx and nz.
void check_grid_members(const nlohmann::json& g, const std::string& prefix, std::vector<field_error>& out);

// The grid of an object check_grid_members accepted, in the object's units.
solver::gridded_wind grid_of(const nlohmann::json& g);

}  // namespace shearfoil::server::detail
