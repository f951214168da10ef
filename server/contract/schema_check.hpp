// The contract's schema checks: a JSON document against one of the embedded
// JSON Schemas (schema/case.schema.json, schema/result.schema.json), each
// failure reported as a field_error (a JSON pointer and a one-line rule).
// This layer (server/contract/, namespace shearfoil::contract) turns JSON into
// solver types and back; it knows nothing of HTTP or the job store.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

namespace shearfoil::contract {

// One failing field: a JSON pointer into the submitted document ("/panels",
// "/airfoil/points/3") and a one-line rule ("must be an even integer 4..2000").
struct field_error {
  std::string pointer;
  std::string message;
};

// Checks `document` against an embedded schema, by asset path
// ("schema/case.schema.json", "schema/result.schema.json"), with the same
// error reporting as parse_case (one field_error per failing leaf, JSON
// pointers, oneOf narrowed by the "type" discriminator). Empty when valid.
// Throws std::runtime_error only if the asset is missing or not a schema.
std::vector<field_error> check_against_schema(std::string_view schema_path,
                                              const nlohmann::json& document);

// One line for a terminal: the first error as "POINTER: RULE", with
// " (and N more)" when there are more; "(root)" stands for the empty pointer.
std::string summarize(const std::vector<field_error>& errors);

}  // namespace shearfoil::contract
