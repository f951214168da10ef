// JSON <-> solver types: the case and result contract shared by `shearfoil solve`
// and the HTTP API. The JSON Schemas in schema/ are the normative description;
// parse_case() checks a document against schema/case.schema.json (valijson) and
// then converts it, filling every default, so solver::solve never sees an
// unchecked value.
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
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
  std::vector<field_error> errors;
};

// Validates against the case schema and converts. Never throws for bad input.
parsed_case parse_case(const nlohmann::json& document);

// The result document (schema/result.schema.json); `normalized_case` is echoed
// back under "case".
nlohmann::json result_to_json(const solver::solve_result& result,
                              const nlohmann::json& normalized_case);

}  // namespace shearfoil::server
