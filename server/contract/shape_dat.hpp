// The paneled shape of a single-case result written as a Selig .dat file,
// the format XFOIL's LOAD and airfoiltools.com read: a name line, then one
// "x y" line per panel node from the trailing edge over the upper surface to
// the leading edge and back along the lower surface to the trailing edge.
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>

namespace shearfoil::contract {

// Selig text of result["panels"]["nodes_x" | "nodes_y"] (stored lower
// trailing edge -> leading edge -> upper trailing edge, so written in
// reverse), coordinates in chords with 8 decimals, "\n" line ends. The name
// line is "NACA <code>" for a NACA section by code, else the airfoil type,
// followed by the panel count. Nullopt when the result has no node arrays
// (a sweep, a failed solve) or their lengths disagree.
std::optional<std::string> shape_dat(const nlohmann::json& result);

}  // namespace shearfoil::contract
