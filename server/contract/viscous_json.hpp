// The viscous parts of the case and result contract: the case's "viscous"
// object to solver::viscous_options, a viscous_solution to the result's
// "viscous" object, and the boundary-layer arrays of a result as CSV.
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "shearfoil/solver/boundary_layer_types.hpp"

namespace shearfoil::contract {

// From a normalized case (defaults filled); nullopt when it has no "viscous".
std::optional<solver::viscous_options> viscous_options_of(const nlohmann::json& normalized_case);

// The result's "viscous" object (schema/result.schema.json#/definitions/viscous).
nlohmann::json viscous_to_json(const solver::viscous_solution& v);

// "surface,x,s,ue,dstar,theta,h,cf,n,state" then one row per station of each
// side (upper first, stagnation point -> trailing edge), from a result
// document's "viscous" object; empty when the result has none.
std::string boundary_layer_csv(const nlohmann::json& result);

}  // namespace shearfoil::contract
