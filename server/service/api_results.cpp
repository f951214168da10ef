// The result routes of a finished single case: its result document (GET
// /v1/jobs/{id}/result, any kind of job), and its surface pressure
// distribution as JSON or CSV (GET .../cp) and as an SVG plot (GET
// .../cp.svg), its paneled shape as a Selig .dat file (GET .../shape.dat), and
// for a viscous case its boundary layers per surface as JSON or CSV (GET
// .../bl; 404 not-viscous when the case had no "viscous").
// Cp and shape routes answer 404 not-a-single-case for sweeps, whose rows are
// in the sweep routes.
#include <cstdio>

#include "contract/shape_dat.hpp"
#include "contract/viscous_json.hpp"
#include "service/api_support.hpp"
#include "service/cp_output.hpp"
#include "service/http_routes.hpp"
#include "service/problem.hpp"

namespace shearfoil::server {

using httplib::Response;

namespace {

void get_result(const route_call& call) {
  auto id = job_id(call);
  if (!id) return;
  auto text = finished_result(call.ctx, call.res, *id);
  if (!text) return;
  call.res.status = 200;
  call.res.set_content(std::move(*text), "application/json");
}

// The Cp distribution of a finished single case (and its parsed result when
// `result_out` is given), or nullopt after answering 404/409/500.
std::optional<cp_distribution> read_cp(const api_context& c, Response& res, std::int64_t id,
                                       nlohmann::json* result_out = nullptr) {
  if (auto record = c.store.get(id); record && is_sweep_kind(record->kind)) {
    const std::string self = "/v1/jobs/" + std::to_string(id);
    write_problem(res, {404, "not-a-single-case", "Not a single case",
                        "this job is a " + record->kind + " sweep; its rows are in " + self + "/table",
                        {{"kind", record->kind}, {"table", self + "/table"}}});
    return std::nullopt;
  }
  auto text = finished_result(c, res, id);
  if (!text) return std::nullopt;
  auto result = nlohmann::json::parse(*text, nullptr, false);
  auto cp = cp_from_result(result);
  if (!cp) {
    write_problem(res, {500, "result-without-cp", "Result has no surface Cp",
                        "the stored result of job " + std::to_string(id) + " has no surface arrays"});
    return std::nullopt;
  }
  if (result_out) *result_out = std::move(result);
  return cp;
}

void get_cp(const route_call& call) {
  const auto& [c, req, res, _] = call;
  auto id = job_id(call);
  if (!id) return;
  bool csv = false;
  if (!wants_csv(req, res, csv)) return;
  auto cp = read_cp(c, res, *id);
  if (!cp) return;
  res.status = 200;
  res.set_header("Vary", "Accept");
  if (csv) {
    res.set_header("Content-Disposition", "inline; filename=\"job-" + std::to_string(*id) + "-cp.csv\"");
    res.set_content(cp_csv(*cp), "text/csv; charset=utf-8");
  } else {
    auto j = cp_json(*cp);
    j["id"] = std::to_string(*id);
    send_json(res, 200, j);
  }
}

std::string describe_number(const nlohmann::json& j, const char* key, const char* label) {
  auto it = j.find(key);
  if (it == j.end() || !it->is_number()) return {};
  char buf[64];
  std::snprintf(buf, sizeof buf, "%s = %.4f", label, it->get<double>());
  return buf;
}

void get_cp_svg(const route_call& call) {
  const auto& [c, req, res, _] = call;
  auto id = job_id(call);
  if (!id) return;
  nlohmann::json result;
  auto cp = read_cp(c, res, *id, &result);
  if (!cp) return;
  std::string title = "Pressure distribution, job " + std::to_string(*id);
  if (auto cs = result.find("case"); cs != result.end() && cs->is_object()) {
    if (auto a = cs->find("airfoil"); a != cs->end() && a->is_object()) {
      std::string label = a->value("type", std::string());
      if (a->contains("code") && (*a)["code"].is_string()) label = "NACA " + (*a)["code"].get<std::string>();
      if (!label.empty()) title += " \xE2\x80\x94 " + label;
    }
    if (auto alpha = cs->find("alpha_deg"); alpha != cs->end() && alpha->is_number()) {
      char buf[48];
      std::snprintf(buf, sizeof buf, ", \xCE\xB1 = %g\xC2\xB0", alpha->get<double>());
      title += buf;
    }
  }
  std::string subtitle;
  for (auto [key, label] : {std::pair{"cl", "Cl"}, std::pair{"cd", "Cd"}, std::pair{"cm_le", "Cm,le"}}) {
    auto part = describe_number(result, key, label);
    if (part.empty()) continue;
    if (!subtitle.empty()) subtitle += ", ";
    subtitle += part;
  }
  res.status = 200;
  res.set_content(cp_svg(*cp, title, subtitle), "image/svg+xml");
}

void get_shape_dat(const route_call& call) {
  const auto& [c, req, res, _] = call;
  auto id = job_id(call);
  if (!id) return;
  nlohmann::json result;
  if (!read_cp(c, res, *id, &result)) return;
  auto dat = contract::shape_dat(result);
  if (!dat) {
    write_problem(res, {500, "result-without-shape", "Result has no panel nodes",
                        "the stored result of job " + std::to_string(*id) + " has no panels.nodes_x / nodes_y"});
    return;
  }
  res.status = 200;
  res.set_header("Content-Disposition", "inline; filename=\"job-" + std::to_string(*id) + "-shape.dat\"");
  res.set_content(std::move(*dat), "text/plain; charset=utf-8");
}

// The boundary layers of a finished viscous single case: JSON (the result's
// viscous.upper / viscous.lower arrays and its summary) or the CSV of
// `shearfoil solve --bl-csv`.
void get_bl(const route_call& call) {
  const auto& [c, req, res, _] = call;
  auto id = job_id(call);
  if (!id) return;
  bool csv = false;
  if (!wants_csv(req, res, csv)) return;
  nlohmann::json result;
  if (!read_cp(c, res, *id, &result)) return;
  auto v = result.find("viscous");
  if (v == result.end() || !v->is_object()) {
    write_problem(res, {404, "not-viscous", "Not a viscous case",
                        "job " + std::to_string(*id) + " was solved inviscid (its case has no \"viscous\")"});
    return;
  }
  res.status = 200;
  res.set_header("Vary", "Accept");
  if (csv) {
    res.set_header("Content-Disposition", "inline; filename=\"job-" + std::to_string(*id) + "-bl.csv\"");
    res.set_content(contract::boundary_layer_csv(result), "text/csv; charset=utf-8");
    return;
  }
  nlohmann::json j = *v;
  j["id"] = std::to_string(*id);
  send_json(res, 200, j);
}

}  // namespace

std::vector<route> result_routes() {
  return {
      {"/v1/jobs/{id}/result", {{"GET", get_result}}},
      {"/v1/jobs/{id}/cp", {{"GET", get_cp}}},
      {"/v1/jobs/{id}/cp.svg", {{"GET", get_cp_svg}}},
      {"/v1/jobs/{id}/shape.dat", {{"GET", get_shape_dat}}},
      {"/v1/jobs/{id}/bl", {{"GET", get_bl}}},
  };
}

}  // namespace shearfoil::server
