// The result document of one solve (schema/result.schema.json), as
// `shearfoil solve` prints it and GET /v1/jobs/{id}/result returns it.
#pragma once

#include <nlohmann/json.hpp>
#include <string_view>

#include "shearfoil/solver.hpp"

namespace shearfoil::contract {

// The result document (schema/result.schema.json); `normalized_case` is echoed
// back under "case".
nlohmann::json result_to_json(const solver::solve_result& result,
                              const nlohmann::json& normalized_case);

// The shearfoil version, e.g. "0.1.0", as written under "solver" in a result.
std::string_view version();

}  // namespace shearfoil::contract
