// Viscous case options and results as JSON and CSV (viscous_json.hpp).
#include "contract/viscous_json.hpp"

#include <charconv>
#include <cmath>

namespace shearfoil::contract {

using nlohmann::json;

namespace {

json number_or_null(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }
json optional_number(const std::optional<double>& v) { return v ? number_or_null(*v) : json(nullptr); }
json numbers(const std::vector<double>& v) {
  json a = json::array();
  for (double x : v) a.push_back(number_or_null(x));
  return a;
}

const char* state_name(solver::layer_state s) {
  switch (s) {
    case solver::layer_state::laminar: return "laminar";
    case solver::layer_state::laminar_separated: return "laminar_separated";
    case solver::layer_state::turbulent: return "turbulent";
    case solver::layer_state::turbulent_separated: return "turbulent_separated";
  }
  return "laminar";
}

json side_json(const solver::boundary_layer_side& b) {
  json states = json::array();
  for (auto s : b.state) states.push_back(state_name(s));
  return {{"x", numbers(b.x)},
          {"s", numbers(b.s)},
          {"ue", numbers(b.ue)},
          {"ue_inviscid", numbers(b.ue_inviscid)},
          {"dstar", numbers(b.dstar)},
          {"theta", numbers(b.theta)},
          {"h", numbers(b.h)},
          {"cf", numbers(b.cf)},
          {"n", numbers(b.n)},
          {"state", std::move(states)},
          {"transition_x", optional_number(b.transition_x)},
          {"transition_forced", b.transition_forced},
          {"laminar_separation_x", optional_number(b.laminar_separation_x)},
          {"separation_x", optional_number(b.separation_x)},
          {"cd", number_or_null(b.cd)},
          {"cd_friction", number_or_null(b.cd_friction)}};
}

std::string shortest(double v) {
  if (!std::isfinite(v)) return "";
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

}  // namespace

std::optional<solver::viscous_options> viscous_options_of(const json& normalized) {
  if (!normalized.contains("viscous")) return std::nullopt;
  const json& v = normalized.at("viscous");
  solver::viscous_options o;
  o.reynolds = v.at("reynolds").get<double>();
  o.ncrit = v.value("ncrit", 9.0);
  if (v.contains("xtr_upper")) o.xtr_upper = v.at("xtr_upper").get<double>();
  if (v.contains("xtr_lower")) o.xtr_lower = v.at("xtr_lower").get<double>();
  o.coupling = v.value("coupling", std::string("displacement")) == "none" ? solver::viscous_coupling::none
                                                                           : solver::viscous_coupling::displacement;
  return o;
}

json viscous_to_json(const solver::viscous_solution& v) {
  std::string status = !v.ok ? "failed" : v.separated ? "separated" : "ok";
  std::string message = v.message;
  if (!v.coupling_message.empty()) message += (message.empty() ? "" : "; ") + v.coupling_message;
  // A separated (stalled) or failed layer gives no drag number to trust.
  const bool reliable = v.ok && !v.separated;
  auto drag = [&](double x) { return reliable ? number_or_null(x) : json(nullptr); };
  std::optional<double> sep;
  for (const auto* s : {&v.upper, &v.lower})
    if (s->separation_x && (!sep || *s->separation_x < *sep)) sep = s->separation_x;
  return {{"status", status},
          {"message", message},
          {"cd", drag(v.cd)},
          {"cd_friction", drag(v.cd_friction)},
          {"cd_pressure", drag(v.cd_pressure)},
          {"coupling", v.coupling == solver::viscous_coupling::displacement ? "displacement" : "none"},
          {"coupling_iterations", v.coupling_iterations},
          {"transition", {{"upper", optional_number(v.upper.transition_x)}, {"lower", optional_number(v.lower.transition_x)}}},
          {"separation",
           {{"upper", optional_number(v.upper.separation_x)}, {"lower", optional_number(v.lower.separation_x)}}},
          {"upper", side_json(v.upper)},
          {"lower", side_json(v.lower)}};
}

std::string boundary_layer_csv(const json& result) {
  if (!result.is_object() || !result.contains("viscous") || !result.at("viscous").is_object()) return {};
  const json& v = result.at("viscous");
  std::string out = "surface,x,s,ue,dstar,theta,h,cf,n,state\n";
  for (const char* side : {"upper", "lower"}) {
    if (!v.contains(side)) continue;
    const json& b = v.at(side);
    const std::size_t m = b.at("x").size();
    for (std::size_t k = 0; k < m; ++k) {
      out += side;
      for (const char* key : {"x", "s", "ue", "dstar", "theta", "h", "cf", "n"}) {
        const json& a = b.at(key);
        out += ",";
        if (k < a.size() && a[k].is_number()) out += shortest(a[k].get<double>());
      }
      out += ",";
      if (k < b.at("state").size()) out += b.at("state")[k].get<std::string>();
      out += "\n";
    }
  }
  return out;
}

}  // namespace shearfoil::contract
