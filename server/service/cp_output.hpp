// The pressure distribution of a result in the forms the API serves it:
// JSON arrays, CSV, and an SVG plot drawn as aerodynamicists draw it (-Cp up,
// x/c from leading edge at the left to trailing edge at the right, upper and
// lower surfaces as two curves, axes with ticks and labels).
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace shearfoil::server {

struct surface_curve {
  std::vector<double> x, y, cp;  // control points, leading edge -> trailing edge
};

struct cp_distribution {
  surface_curve upper, lower;
};

// Reads result["surface"]["upper" | "lower"]["x" | "y" | "cp"]; nullopt when the
// document has no such arrays or their lengths disagree.
std::optional<cp_distribution> cp_from_result(const nlohmann::json& result);

// {"upper": {"x": [...], "y": [...], "cp": [...]}, "lower": {...}}
nlohmann::json cp_json(const cp_distribution& cp);

// "surface,x,y,cp" then one row per control point, upper surface first; numbers
// in shortest round-trip form.
std::string cp_csv(const cp_distribution& cp);

// A self-contained SVG 1.1 document. `title` and `subtitle` are escaped.
std::string cp_svg(const cp_distribution& cp, const std::string& title, const std::string& subtitle);

}  // namespace shearfoil::server
