// Internal to the contract layer: message and pointer text helpers, the
// schema diagnostics that case checks extend (schema_check.cpp), and the
// wind-field checks shared by the wind-field documents (wind_field.cpp) and
// the inline grid of a case's wind_field onset (case_json.cpp). Not for the
// service: use the public headers (case_json.hpp, wind_field.hpp, ...).
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "contract/schema_check.hpp"
#include "shearfoil/solver/wind_field.hpp"

namespace shearfoil::contract::detail {

inline constexpr std::size_t max_field_nodes = 250000;
inline constexpr int max_field_side = 100000;        // solver::gridded_wind::validate's limit
inline constexpr double max_field_position = 1e7;    // |x0|, |z0|, dx, dz, in the field's unit
inline constexpr double max_field_extent = 1e8;      // |x0 + (nx - 1) dx|, ...
inline constexpr double max_field_wind = 1e4;        // |u|, |w|, in the field's unit

// ---------------------------------------------------------------- text (wind_field.cpp, schema_check.cpp)

// A user-supplied string made safe for a one-line message: control characters
// escaped, cut to `limit` bytes at a UTF-8 boundary (then "…" appended).
std::string printable(std::string_view s, std::size_t limit = 60);

// RFC 6901 escaping of one JSON-pointer reference token ("~" -> "~0", "/" -> "~1").
std::string escape_token(std::string_view t);

// Shortest decimal that round-trips, without an exponent for ordinary
// magnitudes: 0.0001, 10000, -0.95 (1e-09 and 1e+20 for extreme ones).
std::string number_text(double v);

// A JSON value for a message: strings unquoted, floats as number_text.
std::string value_text(const nlohmann::json& v);

// Whether the object `node` has the member "type" equal to `type`.
bool has_type(const nlohmann::json& node, std::string_view type);

// ---------------------------------------------------------------- schema diagnostics (schema_check.cpp)

using tokens = std::vector<std::string>;  // JSON-pointer reference tokens, unescaped

// One diagnostic at a path of the document; becomes a field_error.
struct diag {
  tokens path;
  std::string message;
  bool required = false;  // a missing required property (path ends in its name)
  bool unknown = false;   // a property the schema does not know
};

// The case schema's diagnostics of `document` (empty when it is valid).
std::vector<diag> explain_case(const nlohmann::json& document);

// Fills every default of the case schema into a valid case `document`.
void fill_case_defaults(nlohmann::json& document);

// Field errors of diagnostics: JSON pointers, duplicates dropped, at most 100.
std::vector<field_error> field_errors_of(const std::vector<diag>& diags);

// ---------------------------------------------------------------- wind-field grids (wind_field.cpp)

// "m" / "ft" and "m/s" / "ft/s" / "kt"; false for anything else.
bool length_unit_of(std::string_view name, solver::length_unit& out);
bool speed_unit_of(std::string_view name, solver::speed_unit& out);

// Checks the grid members x0, z0, dx, dz, nx, nz, u, w of the object `g`,
// appending one error per failing member (at most one per array) with
// pointers `prefix` + "/u/17" etc. Accepts integral floats for nx and nz.
void check_grid_members(const nlohmann::json& g, const std::string& prefix, std::vector<field_error>& out);

// The grid of an object check_grid_members accepted, in the object's units.
solver::gridded_wind grid_of(const nlohmann::json& g);

}  // namespace shearfoil::contract::detail
