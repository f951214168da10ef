// The sweep routes: the table of a finished polar or flight job as JSON or
// CSV (GET /v1/jobs/{id}/table) and its coefficients plotted against angle or
// position (GET .../plot.svg). A single case answers 404 not-a-sweep, naming
// its result route. A canceled sweep shows the rows it finished.
#include "contract/run_case.hpp"
#include "service/api_support.hpp"
#include "service/http_routes.hpp"
#include "service/problem.hpp"
#include "service/svg_plot.hpp"

namespace shearfoil::server {

using contract::table_to_csv;
using httplib::Response;

namespace {

// The parsed result of a sweep job that has one (succeeded, or canceled
// with rows), or a 404 (unknown job, not a sweep) / 409 (no result yet).
std::optional<nlohmann::json> sweep_result(const api_context& c, Response& res, std::int64_t id) {
  auto record = c.store.get(id);
  if (!record) {
    job_not_found(res, id);
    return std::nullopt;
  }
  if (!is_sweep_kind(record->kind)) {
    const std::string self = "/v1/jobs/" + std::to_string(id);
    write_problem(res, {404, "not-a-sweep", "Not a sweep",
                        "this job is a single case; its coefficients are in " + self + "/result",
                        {{"kind", kind_of(*record)}, {"result", self + "/result"}}});
    return std::nullopt;
  }
  auto text = finished_result(c, res, id);
  if (!text) return std::nullopt;
  auto result = nlohmann::json::parse(*text, nullptr, false);
  if (!result.is_object() || !result.contains("table") || !result["table"].is_object()) {
    write_problem(res, {500, "result-without-table", "Result has no table",
                        "the stored result of job " + std::to_string(id) + " has no table"});
    return std::nullopt;
  }
  return result;
}

void get_table(const route_call& call) {
  const auto& [c, req, res, _] = call;
  auto id = job_id(call);
  if (!id) return;
  bool csv = false;
  if (!wants_csv(req, res, csv)) return;
  auto result = sweep_result(c, res, *id);
  if (!result) return;
  const nlohmann::json& table = (*result)["table"];
  res.set_header("Vary", "Accept");
  if (csv) {
    res.status = 200;
    res.set_header("Content-Disposition", "attachment; filename=\"job-" + std::to_string(*id) + ".csv\"");
    res.set_content(contract::sweep_csv(*result), "text/csv; charset=utf-8");
    return;
  }
  nlohmann::json body = table;
  body["id"] = std::to_string(*id);
  body["kind"] = result->value("kind", std::string());
  body["status"] = result->value("status", std::string("ok"));
  send_json(res, 200, body);
}

void get_plot_svg(const route_call& call) {
  auto id = job_id(call);
  if (!id) return;
  auto result = sweep_result(call.ctx, call.res, *id);
  if (!result) return;
  std::string why;
  auto figure = sweep_figure(*result, "job " + std::to_string(*id), &why);
  if (!figure) {
    write_problem(call.res, {500, "result-without-table", "Result cannot be plotted",
                             "the stored result of job " + std::to_string(*id) + " cannot be plotted: " + why});
    return;
  }
  call.res.status = 200;
  call.res.set_content(render_plot_svg(*figure), "image/svg+xml");
}

}  // namespace

std::vector<route> sweep_routes() {
  return {
      {"/v1/jobs/{id}/table", {{"GET", get_table}}},
      {"/v1/jobs/{id}/plot.svg", {{"GET", get_plot_svg}}},
  };
}

}  // namespace shearfoil::server
