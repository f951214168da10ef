// Overlay plots of several finished jobs in one SVG, so that a user can set
// uniform against sheared flow side by side: GET /v1/plots/cp.svg?jobs=1,2
// (the surface Cp of single cases, upper surfaces solid and lower dashed, one
// colour per job) and GET /v1/plots/polar.svg?jobs=3,4 (Cl, and Cm_c/4 with
// Cm_le dashed, against alpha, of polar sweeps). The legend names each job by
// its one-line description ("job 3: NACA 2412 · uniform · α 4°").
//
// The `jobs` parameter lists 1..max_overlay_jobs distinct ids. Every problem
// names the parameter: malformed, empty, too many or repeated ids are 400;
// an id with no job is 404; a job that has not finished (or failed) is 409
// with its status (Retry-After while it may still finish); a job of the wrong
// kind (a sweep in a Cp overlay, a single case or flight in a polar overlay)
// is 422.
#include <limits>
#include <string>
#include <vector>

#include "service/api_support.hpp"
#include "service/cp_output.hpp"
#include "service/http_routes.hpp"
#include "service/problem.hpp"
#include "service/svg_plot.hpp"

namespace shearfoil::server {

using httplib::Response;

namespace {

// As many curves as the plot palette tells apart.
constexpr std::size_t max_overlay_jobs = 8;

void parameter_problem(Response& res, int status, const char* slug, const char* title,
                       const std::string& message, nlohmann::json extra = nlohmann::json::object()) {
  extra["errors"] = {{{"parameter", "jobs"}, {"message", message}}};
  write_problem(res, {status, slug, title, "jobs: " + message, std::move(extra)});
}

// The ids of ?jobs=1,2,3; nullopt after a 400.
std::optional<std::vector<std::int64_t>> overlay_ids(const httplib::Request& req, Response& res) {
  const std::string text = req.has_param("jobs") ? req.get_param_value("jobs") : std::string();
  if (text.empty()) {
    bad_parameter(res, "jobs",
                  "is required: a comma-separated list of 1 to " + std::to_string(max_overlay_jobs) +
                      " job ids, e.g. ?jobs=1,2");
    return std::nullopt;
  }
  std::vector<std::int64_t> ids;
  std::size_t start = 0;
  while (start <= text.size()) {
    std::size_t comma = text.find(',', start);
    if (comma == std::string::npos) comma = text.size();
    const std::string part = text.substr(start, comma - start);
    auto v = to_integer(part);
    if (!v || *v < 1 || std::to_string(*v) != part) {
      bad_parameter(res, "jobs",
                    "must list job ids separated by commas; '" + part.substr(0, 40) + "' is not one");
      return std::nullopt;
    }
    for (auto seen : ids)
      if (seen == *v) {
        bad_parameter(res, "jobs", "lists job " + part + " twice");
        return std::nullopt;
      }
    ids.push_back(*v);
    if (ids.size() > max_overlay_jobs) {
      bad_parameter(res, "jobs", "may list at most " + std::to_string(max_overlay_jobs) + " jobs");
      return std::nullopt;
    }
    start = comma + 1;
  }
  return ids;
}

struct overlay_job {
  std::int64_t id = 0;
  std::string label;  // "job 3: NACA 2412 · uniform · α 4°"
  nlohmann::json result;
};

// Each job's finished result, when every one is of `kind` ("single" or
// "polar"); nullopt after answering 404, 409, 422 or 500.
std::optional<std::vector<overlay_job>> overlay_jobs(const api_context& c, Response& res,
                                                     const std::vector<std::int64_t>& ids,
                                                     const std::string& kind) {
  std::vector<overlay_job> out;
  for (auto id : ids) {
    const std::string name = "job " + std::to_string(id);
    auto record = c.store.get(id, true);
    if (!record) {
      parameter_problem(res, 404, "job-not-found", "Job not found", "there is no " + name,
                        {{"job", std::to_string(id)}});
      return std::nullopt;
    }
    const std::string job_kind = kind_of(*record);
    const bool fits = kind == "single" ? !is_sweep_kind(job_kind) : job_kind == kind;
    if (!fits) {
      parameter_problem(
          res, 422, "wrong-job-kind", "Job cannot be plotted here",
          name + " is a " + job_kind + (job_kind == "single" ? " case" : " sweep") + "; this overlay takes " +
              (kind == "single" ? "single cases (sweeps: /v1/plots/polar.svg)" : "polar sweeps"),
          {{"job", std::to_string(id)}, {"kind", job_kind}});
      return std::nullopt;
    }
    std::optional<std::string> text;
    if (record->status == job_status::succeeded) text = c.store.result(id);
    if (!text) {
      if (!is_terminal(record->status)) res.set_header("Retry-After", "1");
      parameter_problem(
          res, 409, "result-not-ready", "Result not available",
          name + " is " + to_string(record->status) +
              (is_terminal(record->status) ? " and has no result to plot" : "; its result is not ready"),
          {{"job", std::to_string(id)}, {"job_status", to_string(record->status)}});
      return std::nullopt;
    }
    overlay_job j;
    j.id = id;
    j.result = nlohmann::json::parse(*text, nullptr, false);
    auto cs = nlohmann::json::parse(record->case_json, nullptr, false);
    const std::string description = cs.is_discarded() ? std::string() : describe_case(cs);
    j.label = name + (description.empty() ? std::string() : ": " + description);
    out.push_back(std::move(j));
  }
  return out;
}

std::string ids_text(const std::vector<overlay_job>& jobs) {
  std::string s;
  for (const auto& j : jobs) s += (s.empty() ? "" : ", ") + std::to_string(j.id);
  return s;
}

void get_cp_overlay(const route_call& call) {
  const auto& [c, req, res, _] = call;
  auto ids = overlay_ids(req, res);
  if (!ids) return;
  auto jobs = overlay_jobs(c, res, *ids, "single");
  if (!jobs) return;
  plot_figure f;
  f.title = "Pressure distributions, jobs " + ids_text(*jobs);
  f.subtitle = "upper surfaces solid, lower surfaces dashed";
  f.x_label = "x/c";
  plot_panel panel{"Cp", {}};
  panel.y_reversed = true;  // suction up, as Cp is always drawn
  for (std::size_t k = 0; k < jobs->size(); ++k) {
    const overlay_job& j = (*jobs)[k];
    auto cp = cp_from_result(j.result);
    if (!cp) {
      write_problem(res, {500, "result-without-cp", "Result has no surface Cp",
                          "the stored result of job " + std::to_string(j.id) + " has no surface arrays"});
      return;
    }
    const int colour = static_cast<int>(k);
    plot_series upper{j.label + " upper", cp->upper.x, cp->upper.cp, colour};
    plot_series lower{j.label + " lower", cp->lower.x, cp->lower.cp, colour, true};
    upper.markers = lower.markers = false;
    panel.series.push_back(std::move(upper));
    panel.series.push_back(std::move(lower));
    f.legend.push_back({j.label, colour, false});
  }
  f.panels = {std::move(panel)};
  res.status = 200;
  res.set_content(render_plot_svg(f), "image/svg+xml");
}

// One column of a table (NaN where a row has no number), or empty when absent.
std::vector<double> table_column(const nlohmann::json& table, const char* name) {
  std::vector<double> out;
  const auto& cols = table.value("columns", nlohmann::json::array());
  std::size_t index = cols.size();
  for (std::size_t i = 0; i < cols.size(); ++i)
    if (cols[i] == name) index = i;
  if (index == cols.size()) return out;
  for (const auto& row : table.value("rows", nlohmann::json::array()))
    out.push_back(row.is_array() && index < row.size() && row[index].is_number()
                      ? row[index].get<double>()
                      : std::numeric_limits<double>::quiet_NaN());
  return out;
}

void get_polar_overlay(const route_call& call) {
  const auto& [c, req, res, _] = call;
  auto ids = overlay_ids(req, res);
  if (!ids) return;
  auto jobs = overlay_jobs(c, res, *ids, "polar");
  if (!jobs) return;
  plot_figure f;
  f.title = "Polars, jobs " + ids_text(*jobs);
  f.subtitle = "Cm about the quarter chord solid, about the leading edge dashed";
  f.x_label = "\xCE\xB1 (deg)";
  plot_panel lift{"Cl", {}}, moment{"Cm", {}};
  for (std::size_t k = 0; k < jobs->size(); ++k) {
    const overlay_job& j = (*jobs)[k];
    const nlohmann::json& table = j.result.value("table", nlohmann::json::object());
    const auto a = table_column(table, "alpha_deg"), cl = table_column(table, "cl");
    const auto cm4 = table_column(table, "cm_c4"), cm = table_column(table, "cm_le");
    if (a.empty() || cl.empty() || cm4.empty() || cm.empty()) {
      write_problem(
          res, {500, "result-without-table", "Result cannot be plotted",
                "the stored result of job " + std::to_string(j.id) + " lacks alpha_deg, cl, cm_le or cm_c4"});
      return;
    }
    const int colour = static_cast<int>(k);
    lift.series.push_back({j.label + " Cl", a, cl, colour});
    moment.series.push_back({j.label + " Cm,c/4", a, cm4, colour});
    moment.series.push_back({j.label + " Cm,le", a, cm, colour, true});
    f.legend.push_back({j.label, colour, false});
  }
  f.legend.push_back({"Cm,le", -1, true});
  for (auto* p : {&lift, &moment})
    for (auto& s : p->series) s.markers = s.x.size() <= 60;
  f.panels = {std::move(lift), std::move(moment)};
  res.status = 200;
  res.set_content(render_plot_svg(f), "image/svg+xml");
}

}  // namespace

std::vector<route> plot_routes() {
  return {
      {"/v1/plots/cp.svg", {{"GET", get_cp_overlay}}},
      {"/v1/plots/polar.svg", {{"GET", get_polar_overlay}}},
  };
}

}  // namespace shearfoil::server
