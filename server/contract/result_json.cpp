// The result document of one solve (schema/result.schema.json): coefficients,
// status and residual history, the Cp reference, surface and panel arrays,
// the optional grid field, the echoed case and the solver's name and
// version. No NaN or infinity is written: such numbers become null.
#include "contract/result_json.hpp"
#include "contract/viscous_json.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#ifndef SHEARFOIL_VERSION
#define SHEARFOIL_VERSION "0.0.0-unknown"
#endif

namespace shearfoil::contract {
namespace {

using json = nlohmann::json;

json number_or_null(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

json numbers(const std::vector<double>& v) {
  json a = json::array();
  for (double x : v) a.push_back(number_or_null(x));
  return a;
}

}  // namespace

json result_to_json(const solver::solve_result& r, const json& normalized_case) {
  json j;
  j["cl"] = number_or_null(r.cl);
  j["cd"] = number_or_null(r.cd);
  j["cm_le"] = number_or_null(r.cm_le);
  j["cm_c4"] = number_or_null(r.cm_c4);
  j["zero_lift_angle_deg"] = number_or_null(r.zero_lift_angle_deg);
  j["converged"] = r.converged;
  j["status"] = solver::to_string(r.status);
  j["message"] = r.message;
  j["iterations"] = std::max(0, r.iterations);
  j["residual_history"] = numbers(r.residual_history);
  j["reference"] = {{"kind", r.reference_is_stagnation ? "stagnation_streamline" : "fixed"},
                    {"speed", number_or_null(r.reference_speed)},
                    {"u_upstream", number_or_null(r.u_upstream)},
                    {"x_upstream", number_or_null(r.x_upstream)},
                    {"y_upstream", number_or_null(r.y_upstream)},
                    {"datum", solver::to_string(r.datum_used)},
                    {"datum_height", number_or_null(r.datum_height)}};
  if (r.cl_uncertainty) j["cl_uncertainty"] = number_or_null(*r.cl_uncertainty);
  auto surface = [](const solver::surface_cp& sc) {
    return json{{"x", numbers(sc.x)}, {"y", numbers(sc.y)}, {"cp", numbers(sc.cp)}};
  };
  j["surface"] = {{"upper", surface(r.upper)}, {"lower", surface(r.lower)}};
  std::vector<double> nx, ny;
  for (const auto& p : r.nodes) {
    nx.push_back(p.x);
    ny.push_back(p.y);
  }
  j["panels"] = {{"x", numbers(r.x)},
                 {"y", numbers(r.y)},
                 {"sigma", numbers(r.sigma)},
                 {"gamma", numbers(r.gamma)},
                 {"vs", numbers(r.vs)},
                 {"cp", numbers(r.cp)},
                 {"nodes_x", numbers(nx)},
                 {"nodes_y", numbers(ny)},
                 {"lower_count", std::max(0, r.lower_panels)},
                 {"upper_count", std::max(0, r.upper_panels)}};
  j["case"] = normalized_case.is_object() ? normalized_case : json::object();
  if (r.field) {
    const solver::grid_field& f = *r.field;
    json inside = json::array();
    for (unsigned char b : f.inside) inside.push_back(b != 0);
    j["field"] = {{"n", std::max(0, f.n)},
                  {"x", numbers(f.x)},
                  {"y", numbers(f.y)},
                  {"u", numbers(f.u)},
                  {"v", numbers(f.v)},
                  {"onset_vorticity", numbers(f.onset_vorticity)},
                  {"vorticity", numbers(f.vorticity)},
                  {"stream_function", numbers(f.stream_function)},
                  {"inside", std::move(inside)}};
  }
  if (r.viscous) j["viscous"] = viscous_to_json(*r.viscous);
  j["solver"] = {{"name", "shearfoil"}, {"version", std::string(version())}};
  return j;
}

std::string_view version() { return SHEARFOIL_VERSION; }

}  // namespace shearfoil::contract
