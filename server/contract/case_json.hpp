// JSON <-> solver types: the case and result contract shared by `shearfoil solve`
// and the HTTP API. The JSON Schemas in schema/ are the normative description;
// parse_case() checks a document against schema/case.schema.json (valijson) and
// then converts it, filling every default, so solver::solve never sees an
// unchecked value.
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "shearfoil/solver.hpp"

namespace shearfoil::server {

// One failing field: a JSON pointer into the submitted document ("/panels",
// "/airfoil/points/3") and a one-line rule ("must be an even integer 4..2000").
struct field_error {
  std::string pointer;
  std::string message;
};

struct parsed_case {
  std::optional<solver::solve_case> value;  // set when errors is empty
  nlohmann::json normalized;                // the case with every default filled in
                                            // (null when there are errors)
  std::vector<field_error> errors;
};

// Validates against the case schema and converts. Never throws for bad input
// (any JSON value is acceptable input); errors come one per failing field,
// at most 100. Safe to call from several threads at once.
parsed_case parse_case(const nlohmann::json& document);

// The result document (schema/result.schema.json); `normalized_case` is echoed
// back under "case".
nlohmann::json result_to_json(const solver::solve_result& result,
                              const nlohmann::json& normalized_case);

// ---------------------------------------------------------------- helpers
// (added by the contract layer; everything valijson lives in case_json.cpp)

// The shearfoil version, e.g. "0.1.0", as written under "solver" in a result.
std::string_view version();

// Checks `document` against an embedded schema, by asset path
// ("schema/case.schema.json", "schema/result.schema.json"), with the same
// error reporting as parse_case (one field_error per failing leaf, JSON
// pointers, oneOf narrowed by the "type" discriminator). Empty when valid.
// Throws std::runtime_error only if the asset is missing or not a schema.
std::vector<field_error> check_against_schema(std::string_view schema_path,
                                              const nlohmann::json& document);

// The points of a .dat file. Selig: an optional name line, then "x y" pairs
// trailing edge -> upper -> leading edge -> lower -> trailing edge. Lednicer:
// a name line, a line with the two counts ("17. 17."), the upper surface
// leading edge -> trailing edge, a blank line, the lower surface leading edge
// -> trailing edge; converted to Selig order (the shared leading-edge point
// kept once). Lines starting with '#' are ignored. On failure `error` names
// the line: "line 7: expected two numbers, found \"0.5\"".
struct dat_airfoil {
  std::string name;                  // the name line, if any
  bool lednicer = false;             // which format was recognised
  std::vector<solver::vec2> points;  // Selig order; empty on error
  std::string error;                 // empty on success
};
dat_airfoil parse_dat(std::string_view text);

// One line for a terminal: the first error as "POINTER: RULE", with
// " (and N more)" when there are more; "(root)" stands for the empty pointer.
std::string summarize(const std::vector<field_error>& errors);

}  // namespace shearfoil::server
