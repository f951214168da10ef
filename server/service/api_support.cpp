// Helpers the HTTP route handlers share (see api_support.hpp): integer and
// JSON parsing with their 400 answers, the 422 of a failed validation, the
// job representation and its links, and reading a finished job's result.
#include "service/api_support.hpp"

#include <algorithm>
#include <charconv>
#include <cstdio>
#include <string>
#include <vector>

#include "service/logging.hpp"
#include "service/problem.hpp"

namespace shearfoil::server {

using httplib::Request;
using httplib::Response;

namespace {

constexpr int max_json_depth = 64;

// Deepest nesting of arrays/objects in a JSON text (strings skipped). Bounding
// it before parsing keeps every recursive walk (dump, validation) shallow.
int json_depth(std::string_view text) {
  int depth = 0, deepest = 0;
  bool in_string = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    char c = text[i];
    if (in_string) {
      if (c == '\\') ++i;
      else if (c == '"') in_string = false;
      continue;
    }
    if (c == '"') in_string = true;
    else if (c == '[' || c == '{') deepest = std::max(deepest, ++depth);
    else if (c == ']' || c == '}') --depth;
  }
  return deepest;
}

}  // namespace

std::optional<long long> to_integer(std::string_view text) {
  long long v = 0;
  auto [p, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec != std::errc() || p != text.data() + text.size() || text.empty()) return std::nullopt;
  return v;
}

void send_json(Response& res, int status, const nlohmann::json& j) {
  res.status = status;
  res.set_content(j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace), "application/json");
}

void bad_parameter(Response& res, const char* param, const std::string& message) {
  write_problem(res, {400, "invalid-parameter", "Invalid query parameter", std::string(param) + " " + message,
                      {{"errors", {{{"parameter", param}, {"message", message}}}}}});
}

std::optional<nlohmann::json> parse_body(const Request& req, Response& res) {
  if (json_depth(req.body) > max_json_depth) {
    write_problem(res, {400, "malformed-json", "Malformed JSON",
                        "the body nests deeper than " + std::to_string(max_json_depth) + " levels",
                        {{"errors", {{{"pointer", ""}, {"message", "nesting too deep"}}}}}});
    return std::nullopt;
  }
  try {
    return nlohmann::json::parse(req.body);
  } catch (const nlohmann::json::exception& e) {
    // parse_error, and out_of_range for a number beyond double ("1e400"),
    // whose message echoes the literal: keep the first 120 characters.
    std::string what = e.what();
    if (auto p = what.find("] "); p != std::string::npos) what = what.substr(p + 2);
    if (what.size() > 120) what = what.substr(0, 120) + "... (" + std::to_string(what.size()) + " characters)";
    write_problem(res, {400, "malformed-json", "Malformed JSON", "the body is not valid JSON: " + what,
                        {{"errors", {{{"pointer", ""}, {"message", what}}}}}});
    return std::nullopt;
  }
}

void validation_problem(Response& res, const std::vector<contract::field_error>& errors, const std::string& what,
                        const char* title) {
  // At most the first 100 errors are listed; errors_total counts them all.
  constexpr std::size_t max_listed_errors = 100;
  nlohmann::json list = nlohmann::json::array();
  for (std::size_t i = 0; i < errors.size() && i < max_listed_errors; ++i)
    list.push_back({{"pointer", errors[i].pointer}, {"message", errors[i].message}});
  std::string detail = what + " has " + std::to_string(errors.size()) + " invalid field" +
                       (errors.size() == 1 ? "" : "s");
  if (!errors.empty()) detail += ": " + (errors[0].pointer.empty() ? std::string("(document)") : errors[0].pointer) +
                                 " " + errors[0].message;
  nlohmann::json extra = {{"errors", list}};
  if (errors.size() > max_listed_errors) extra["errors_total"] = errors.size();
  write_problem(res, {422, "validation-error", title, detail, extra});
}

bool wants_csv(const Request& req, Response& res, bool& csv) {
  csv = req.get_header_value("Accept").find("text/csv") != std::string::npos;
  if (!req.has_param("format")) return true;
  const std::string f = req.get_param_value("format");
  if (f == "csv" || f == "json") {
    csv = f == "csv";
    return true;
  }
  bad_parameter(res, "format", "must be csv or json");
  return false;
}

bool is_sweep_kind(std::string_view kind) { return kind == "polar" || kind == "flight"; }

std::string kind_of(const job_record& r) { return r.kind.empty() ? std::string("single") : r.kind; }

nlohmann::json links_for(std::int64_t id, std::string_view kind) {
  const std::string self = "/v1/jobs/" + std::to_string(id);
  if (is_sweep_kind(kind))
    return {{"self", self},
            {"result", self + "/result"},
            {"table", self + "/table"},
            {"table_csv", self + "/table?format=csv"},
            {"plot_svg", self + "/plot.svg"},
            {"cancel", self + "/cancel"}};
  return {{"self", self},
          {"result", self + "/result"},
          {"cp", self + "/cp"},
          {"cp_csv", self + "/cp?format=csv"},
          {"cp_svg", self + "/cp.svg"},
          {"shape_dat", self + "/shape.dat"},
          {"cancel", self + "/cancel"}};
}

std::string describe_case(const nlohmann::json& c) {
  if (!c.is_object()) return {};
  auto number = [](const nlohmann::json& v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%g", v.is_number() ? v.get<double>() : 0.0);
    return std::string(buf);
  };
  std::vector<std::string> parts;
  if (auto a = c.find("airfoil"); a != c.end() && a->is_object()) {
    const std::string type = a->value("type", std::string());
    if (auto code = a->find("code"); code != a->end() && code->is_string()) parts.push_back("NACA " + code->get<std::string>());
    else if (type == "naca4") parts.push_back("NACA 4-digit");
    else if (type == "joukowski") parts.push_back("Joukowski");
    else if (auto name = a->find("name"); name != a->end() && name->is_string() && !name->get<std::string>().empty())
      parts.push_back(name->get<std::string>());
    else if (!type.empty()) parts.push_back(type);
  }
  if (auto o = c.find("onset"); o != c.end() && o->is_object()) {
    std::string type = o->value("type", std::string());
    std::replace(type.begin(), type.end(), '_', ' ');
    if (!type.empty()) parts.push_back(type);
  }
  if (c.contains("draft") && c["draft"].is_object()) parts.push_back("draft");
  const nlohmann::json* sweep = c.contains("sweep") && c["sweep"].is_object() ? &c["sweep"] : nullptr;
  if (sweep && sweep->value("type", std::string()) == "polar" && sweep->contains("alpha_deg")) {
    const nlohmann::json& alpha = (*sweep)["alpha_deg"];
    if (alpha.is_object() && alpha.contains("from") && alpha.contains("to"))
      parts.push_back("\xCE\xB1 " + number(alpha["from"]) + " to " + number(alpha["to"]) + "\xC2\xB0");
    else if (alpha.is_array() && !alpha.empty())
      parts.push_back("\xCE\xB1 " + number(alpha.front()) + " to " + number(alpha.back()) + "\xC2\xB0 (" +
                      std::to_string(alpha.size()) + " angles)");
  } else {
    if (auto alpha = c.find("alpha_deg"); alpha != c.end() && alpha->is_number())
      parts.push_back("\xCE\xB1 " + number(*alpha) + "\xC2\xB0");
    if (sweep) parts.push_back("flight");
  }
  std::string text;
  for (const auto& p : parts) text += (text.empty() ? "" : " \xC2\xB7 ") + p;
  return text;
}

nlohmann::json job_json(const job_record& r, bool with_case) {
  nlohmann::json j = {
      {"id", std::to_string(r.id)},
      {"kind", kind_of(r)},
      {"status", to_string(r.status)},
      {"priority", r.priority},
      {"attempts", r.attempts},
      {"created_at", iso_time_ms(r.created_ms)},
      {"updated_at", iso_time_ms(r.updated_ms)},
      {"cancel_requested", r.cancel_requested},
  };
  if (r.started_ms) j["started_at"] = iso_time_ms(*r.started_ms);
  if (r.finished_ms) j["finished_at"] = iso_time_ms(*r.finished_ms);
  if (r.sweep && r.status == job_status::running) {
    j["progress"] = {{"done", r.sweep->done}, {"total", r.sweep->total}, {"unit", r.sweep->unit}};
  } else if (r.progress_iteration) {
    j["progress"] = {{"iteration", *r.progress_iteration}};
    if (r.progress_residual && *r.progress_residual >= 0) j["progress"]["residual"] = *r.progress_residual;
  }
  if (r.status == job_status::failed) j["error"] = r.error;
  if (!r.name.empty()) j["name"] = r.name;
  if (r.summary && r.summary->sweep) {
    j["summary"] = {{"kind", kind_of(r)},
                    {"rows", r.summary->rows},
                    {"failed_rows", r.summary->failed_rows},
                    {"converged", r.summary->converged}};
  } else if (r.summary) {
    j["summary"] = {{"cl", r.summary->cl},       {"cd", r.summary->cd},
                    {"cm_le", r.summary->cm_le}, {"cm_c4", r.summary->cm_c4},
                    {"converged", r.summary->converged}, {"iterations", r.summary->iterations}};
  }
  if (r.solve_ms) j["solve_ms"] = *r.solve_ms;
  j["links"] = links_for(r.id, r.kind);
  if (!r.case_json.empty()) {
    auto c = nlohmann::json::parse(r.case_json, nullptr, false);
    if (!c.is_discarded()) j["description"] = describe_case(c);
    if (with_case && !c.is_discarded()) {
      if (j.contains("progress") && j["progress"].contains("iteration") && c.contains("iteration") && c["iteration"].is_object() &&
          c["iteration"].contains("max"))
        j["progress"]["max_iterations"] = c["iteration"]["max"];
      j["case"] = std::move(c);
    }
  }
  return j;
}

std::optional<std::int64_t> job_id(const route_call& call) {
  auto id = to_integer(call.id);
  if (!id || *id <= 0) {
    write_problem(call.res, {404, "job-not-found", "Job not found", "no job with id '" + call.id + "'"});
    return std::nullopt;
  }
  return *id;
}

void job_not_found(Response& res, std::int64_t id) {
  write_problem(res, {404, "job-not-found", "Job not found", "no job with id '" + std::to_string(id) + "'"});
}

std::optional<std::string> finished_result(const api_context& c, Response& res, std::int64_t id) {
  auto record = c.store.get(id);
  if (!record) {
    job_not_found(res, id);
    return std::nullopt;
  }
  // A canceled sweep keeps the rows it finished (its result says "canceled").
  if (record->status == job_status::succeeded || record->status == job_status::canceled) {
    if (auto text = c.store.result(id)) return text;
  }
  if (!is_terminal(record->status)) res.set_header("Retry-After", "1");
  nlohmann::json ext = {{"job_status", to_string(record->status)}};
  std::string detail = "job " + std::to_string(id) + " is " + to_string(record->status);
  if (record->status == job_status::failed) {
    ext["error"] = record->error;
    detail += ": " + record->error;
  } else if (!is_terminal(record->status)) {
    detail += "; its result is not ready";
  } else {
    detail += " and has no result";
  }
  write_problem(res, {409, "result-not-ready", "Result not available", detail, ext});
  return std::nullopt;
}

}  // namespace shearfoil::server
