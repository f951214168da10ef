// Wind-field documents: the JSON body of POST /v1/windfields and the CSV
// upload that becomes the same document, checked field by field, and the
// solver grid they describe.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "contract/schema_check.hpp"
#include "shearfoil/solver/wind_field.hpp"

namespace shearfoil::contract {

// A wind-field document (the body of POST /v1/windfields):
//   {"name", "units": {"length": "m"|"ft", "speed": "m/s"|"ft/s"|"kt"},
//    "x0", "z0", "dx", "dz", "nx", "nz", "u": [nx*nz], "w": [nx*nz]}
// node (i, j) at (x0 + i dx, z0 + j dz), values at j*nx + i (x fastest).
// Limits: 2 <= nx, nz; nx*nz <= 250000; dx, dz > 0; every value finite,
// positions within 1e7 and winds within 1e4 (in the document's units).
struct parsed_windfield {
  nlohmann::json normalized;        // name (default ""), units (defaults m, m/s) and the
                                    // grid; null when there are errors
  std::vector<field_error> errors;  // JSON pointers into the body ("/u/17"), or for CSV
                                    // "/csv/line/N" and "/csv"
};

// Checks a JSON body. The keys "id", "created_at", "links", "x_max" and
// "z_max" (what GET adds) are accepted and dropped; any other unknown key is an
// error. Never throws.
parsed_windfield parse_windfield(const nlohmann::json& body);

// A CSV body: a header naming the columns x, z, u, w (any order, any case,
// optionally quoted), then one line per node in any order; blank lines and
// lines starting with '#' are skipped. The grid is inferred from the distinct
// x and z values, which must be equally spaced (within 1e-6 of the spacing),
// and every (x, z) node must appear exactly once. `length` and `speed` name
// the units the request gives ("" when it gives none). A comment line
// "# units: length ft, speed kt" (as `shearfoil windfield --csv` writes)
// states the file's units: they apply when the request gives none, and a
// request that names another unit is an error at /units/length or
// /units/speed. Without either the units are m and m/s (the default of every
// wind-field document and case). Never throws.
parsed_windfield windfield_from_csv(std::string_view text, const std::string& length, const std::string& speed,
                                    const std::string& name);

// The solver's grid from a document parse_windfield accepted (its normalized
// JSON), converted to SI with the document's own units.
solver::gridded_wind gridded_wind_from_document(const nlohmann::json& normalized);

}  // namespace shearfoil::contract
