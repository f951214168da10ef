// The routes of issues 3 and 4 on cpp-httplib (see http_api.hpp for the order
// of checks). Handlers are small: parse and check the request, make one
// job-store call, shape the answer. Representations:
//   job     {id, kind, status, priority, attempts, created_at, started_at?, finished_at?,
//            cancel_requested, progress?{iteration, residual} | {done, total, unit},
//            error?, summary?{cl, cd, cm_le, cm_c4, converged, iterations} |
//            {kind, rows, failed_rows, converged}, solve_ms?, links, case? (single GET)}
//   created {id, status, links}
//   wind field metadata and documents: see windfields.hpp
#include "service/http_api.hpp"

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <strings.h>
#include <ctime>

#include "contract/assets.hpp"
#include "contract/case_json.hpp"
#include "contract/cost_model.hpp"
#include "service/browser_guard.hpp"
#include "service/cp_output.hpp"
#include "service/logging.hpp"
#include "service/problem.hpp"
#include "service/svg_plot.hpp"
#include "service/windfields.hpp"

namespace shearfoil::server {

using httplib::Request;
using httplib::Response;

namespace {

using steady = std::chrono::steady_clock;

// Set by the pre-routing handler, read by the logger: both run on the thread
// that serves the request.
thread_local steady::time_point request_start{};

constexpr int max_json_depth = 64;
constexpr int max_priority = 100;

// ------------------------------------------------------------------ helpers

std::string iso_time(std::int64_t ms) { return iso_time_ms(ms); }

std::optional<long long> to_integer(std::string_view text) {
  long long v = 0;
  auto [p, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec != std::errc() || p != text.data() + text.size() || text.empty()) return std::nullopt;
  return v;
}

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

// Two independent 64-bit FNV-1a digests: identifies a request body for
// Idempotency-Key comparison (not a security boundary).
std::string request_digest(std::string_view text) {
  std::uint64_t a = 14695981039346656037ull, b = 0x84222325cbf29ce4ull;
  for (unsigned char c : text) {
    a = (a ^ c) * 1099511628211ull;
    b = (b ^ (c + 0x9e)) * 0x100000001b3ull;
    b ^= b >> 29;
  }
  char buf[40];
  std::snprintf(buf, sizeof buf, "%016llx%016llx", static_cast<unsigned long long>(a),
                static_cast<unsigned long long>(b));
  return buf;
}

void send_json(Response& res, int status, const nlohmann::json& j) {
  res.status = status;
  res.set_content(j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace), "application/json");
}

// A job stored before kinds existed is a single case.
bool is_sweep_kind(std::string_view kind) { return kind == "polar" || kind == "flight"; }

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
          {"cancel", self + "/cancel"}};
}

std::string kind_of(const job_record& r) { return r.kind.empty() ? std::string("single") : r.kind; }

nlohmann::json job_json(const job_record& r, bool with_case) {
  nlohmann::json j = {
      {"id", std::to_string(r.id)},
      {"kind", kind_of(r)},
      {"status", to_string(r.status)},
      {"priority", r.priority},
      {"attempts", r.attempts},
      {"created_at", iso_time(r.created_ms)},
      {"updated_at", iso_time(r.updated_ms)},
      {"cancel_requested", r.cancel_requested},
  };
  if (r.started_ms) j["started_at"] = iso_time(*r.started_ms);
  if (r.finished_ms) j["finished_at"] = iso_time(*r.finished_ms);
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
  if (with_case && !r.case_json.empty()) {
    auto c = nlohmann::json::parse(r.case_json, nullptr, false);
    if (!c.is_discarded()) {
      if (j.contains("progress") && j["progress"].contains("iteration") && c.contains("iteration") && c["iteration"].is_object() &&
          c["iteration"].contains("max"))
        j["progress"]["max_iterations"] = c["iteration"]["max"];
      j["case"] = std::move(c);
    }
  }
  return j;
}

const char* content_type_for(std::string_view path) {
  struct entry {
    const char* ext;
    const char* type;
  };
  static const entry table[] = {
      {".html", "text/html; charset=utf-8"},  {".htm", "text/html; charset=utf-8"},
      {".css", "text/css; charset=utf-8"},    {".js", "text/javascript; charset=utf-8"},
      {".mjs", "text/javascript; charset=utf-8"}, {".json", "application/json"},
      {".map", "application/json"},           {".svg", "image/svg+xml"},
      {".png", "image/png"},                  {".jpg", "image/jpeg"},
      {".jpeg", "image/jpeg"},                {".gif", "image/gif"},
      {".ico", "image/x-icon"},               {".webp", "image/webp"},
      {".txt", "text/plain; charset=utf-8"},  {".md", "text/markdown; charset=utf-8"},
      {".woff2", "font/woff2"},               {".woff", "font/woff"},
      {".yaml", "application/yaml"},          {".yml", "application/yaml"},
      {".csv", "text/csv; charset=utf-8"},    {".webmanifest", "application/manifest+json"},
      {".wasm", "application/wasm"},
  };
  for (const auto& e : table)
    if (path.ends_with(e.ext)) return e.type;
  return "application/octet-stream";
}

// ------------------------------------------------------------------ routing

enum class route {
  none, root, asset, healthz, readyz, metrics, openapi, schema_case, schema_result,
  jobs, jobs_batch, job, job_result, job_cp, job_cp_svg, job_cancel, job_table, job_plot_svg,
  windfields, windfield
};

struct matched {
  route which = route::none;
  std::string id_text;     // {id} segment
  std::string asset_path;  // "web/..." for static files
};

matched match(const std::string& path) {
  matched m;
  static const std::pair<const char*, route> fixed_routes[] = {
      {"/healthz", route::healthz},
      {"/readyz", route::readyz},
      {"/metrics", route::metrics},
      {"/v1/openapi.yaml", route::openapi},
      {"/v1/schema/case", route::schema_case},
      {"/v1/schema/result", route::schema_result},
      {"/v1/jobs", route::jobs},
      {"/v1/jobs:batch", route::jobs_batch},
      {"/v1/windfields", route::windfields},
  };
  if (path == "/") {
    m.which = route::root;
    m.asset_path = "web/index.html";
    return m;
  }
  for (auto& [p, r] : fixed_routes)
    if (path == p) {
      m.which = r;
      return m;
    }
  static const std::string_view jobs_prefix = "/v1/jobs/";
  if (path.starts_with(jobs_prefix)) {
    std::string_view rest = std::string_view(path).substr(jobs_prefix.size());
    auto slash = rest.find('/');
    std::string_view id = rest.substr(0, slash);
    std::string_view tail = slash == std::string_view::npos ? std::string_view() : rest.substr(slash);
    if (id.empty()) return m;
    m.id_text = std::string(id);
    if (tail.empty()) m.which = route::job;
    else if (tail == "/result") m.which = route::job_result;
    else if (tail == "/cp") m.which = route::job_cp;
    else if (tail == "/cp.svg") m.which = route::job_cp_svg;
    else if (tail == "/cancel") m.which = route::job_cancel;
    else if (tail == "/table") m.which = route::job_table;
    else if (tail == "/plot.svg") m.which = route::job_plot_svg;
    return m;
  }
  static const std::string_view windfields_prefix = "/v1/windfields/";
  if (path.starts_with(windfields_prefix)) {
    std::string_view id = std::string_view(path).substr(windfields_prefix.size());
    if (id.empty() || id.find('/') != std::string_view::npos) return m;
    m.id_text = std::string(id);
    m.which = route::windfield;
    return m;
  }
  if (path.starts_with("/v1/") || path.find("..") != std::string::npos) return m;
  std::string asset = "web" + path;
  if (asset.ends_with('/')) asset += "index.html";
  if (find_asset(asset)) {
    m.which = route::asset;
    m.asset_path = asset;
  }
  return m;
}

const char* template_of(route r) {
  switch (r) {
    case route::none: return "unmatched";
    case route::root: return "/";
    case route::asset: return "/{asset}";
    case route::healthz: return "/healthz";
    case route::readyz: return "/readyz";
    case route::metrics: return "/metrics";
    case route::openapi: return "/v1/openapi.yaml";
    case route::schema_case: return "/v1/schema/case";
    case route::schema_result: return "/v1/schema/result";
    case route::jobs: return "/v1/jobs";
    case route::jobs_batch: return "/v1/jobs:batch";
    case route::job: return "/v1/jobs/{id}";
    case route::job_result: return "/v1/jobs/{id}/result";
    case route::job_cp: return "/v1/jobs/{id}/cp";
    case route::job_cp_svg: return "/v1/jobs/{id}/cp.svg";
    case route::job_cancel: return "/v1/jobs/{id}/cancel";
    case route::job_table: return "/v1/jobs/{id}/table";
    case route::job_plot_svg: return "/v1/jobs/{id}/plot.svg";
    case route::windfields: return "/v1/windfields";
    case route::windfield: return "/v1/windfields/{id}";
  }
  return "unmatched";
}

// Methods a route answers, as for an Allow header (HEAD goes with GET).
const char* allowed_methods(route r) {
  switch (r) {
    case route::jobs:
    case route::windfields: return "GET, HEAD, POST";
    case route::job: return "GET, HEAD, DELETE";
    case route::jobs_batch:
    case route::job_cancel: return "POST";
    default: return "GET, HEAD";
  }
}

bool method_allowed(route r, const std::string& method) {
  std::string_view allow = allowed_methods(r);
  std::string_view m = method;
  std::size_t pos = 0;
  while (pos <= allow.size()) {
    auto comma = allow.find(", ", pos);
    auto item = allow.substr(pos, comma == std::string_view::npos ? std::string_view::npos : comma - pos);
    if (item == m) return true;
    if (comma == std::string_view::npos) break;
    pos = comma + 2;
  }
  return false;
}

// ------------------------------------------------------------------ the API

class api {
 public:
  explicit api(api_context ctx) : c_(ctx) {}

  void handle(const Request& req, Response& res) {
    try {
      dispatch(req, res);
    } catch (const store_error& e) {
      if (e.busy()) {
        res.set_header("Retry-After", "1");
        write_problem(res, {503, "database-busy", "Database busy",
                            std::string("the job database is locked; try again: ") + e.what()});
      } else if (e.disk_full()) {
        write_problem(res, {507, "storage-full", "Storage full",
                            std::string("the job database cannot grow: ") + e.what()});
      } else {
        write_problem(res, {500, "database-error", "Database error", e.what()});
      }
      log_event(spdlog::level::err, "job store error", {{"path", req.path}, {"error", e.what()}});
    } catch (const std::exception& e) {
      write_problem(res, {500, "internal-error", "Internal error", e.what()});
      log_event(spdlog::level::err, "handler exception", {{"path", req.path}, {"error", e.what()}});
    } catch (...) {
      write_problem(res, {500, "internal-error", "Internal error", "unknown exception"});
      log_event(spdlog::level::err, "handler exception", {{"path", req.path}});
    }
  }

 private:
  void dispatch(const Request& req, Response& res) {
    if (auto refused = check_browser_request(req, browser_)) {
      write_problem(res, *refused);
      return;
    }
    matched m = match(req.path);
    // Ids are canonical: no leading zeros ("/v1/jobs/00001") and no
    // percent-encoding ("/v1/jobs/%31"): one resource, one URL.
    if (!m.id_text.empty()) {
      const std::string raw = req.target.substr(0, req.target.find('?'));
      if (m.id_text.front() == '0' || raw != req.path) m.which = route::none;
    }
    if (m.which == route::none) {
      write_problem(res, {404, "not-found", "Not Found", "no resource at " + req.path});
      return;
    }
    const std::string method = req.method == "HEAD" ? std::string("GET") : req.method;
    if (req.method == "OPTIONS") {
      res.status = 204;
      res.set_header("Allow", std::string(allowed_methods(m.which)) + ", OPTIONS");
      return;
    }
    if (!method_allowed(m.which, method)) {
      res.set_header("Allow", allowed_methods(m.which));
      write_problem(res, {405, "method-not-allowed", "Method Not Allowed",
                          req.method + " is not allowed on " + template_of(m.which) + "; allowed: " +
                              allowed_methods(m.which)});
      return;
    }
    const bool mutating = method == "POST" || method == "DELETE";
    // --protect-reads: the API's reads and /metrics need the token too; the
    // health probes, the page and the schemas stay open.
    const bool protected_read = c_.config.protect_reads && (req.path.rfind("/v1/", 0) == 0 || m.which == route::metrics);
    if ((mutating || protected_read) && !c_.config.api_token.empty() && !authorized(req)) {
      res.set_header("WWW-Authenticate", "Bearer realm=\"shearfoil\"");
      write_problem(res, {401, "unauthorized", "Unauthorized",
                          "this server requires 'Authorization: Bearer <token>' on " + method + " requests"});
      return;
    }
    if (method == "POST" && c_.draining) {
      res.set_header("Retry-After", "5");
      write_problem(res, {503, "draining", "Shutting down",
                          "the server is shutting down and accepts no new work; retry against its successor"});
      return;
    }
    switch (m.which) {
      case route::root:
      case route::asset: return serve_asset(res, m.asset_path, content_type_for(m.asset_path));
      case route::healthz: return send_json(res, 200, {{"status", "ok"}});
      case route::readyz: return readyz(res);
      case route::metrics: return metrics_text(res);
      case route::openapi: return serve_asset(res, "schema/openapi.yaml", "application/yaml");
      case route::schema_case: return serve_asset(res, "schema/case.schema.json", "application/schema+json");
      case route::schema_result:
        return serve_asset(res, "schema/result.schema.json", "application/schema+json");
      case route::jobs: return method == "POST" ? submit_one(req, res) : list_jobs(req, res);
      case route::jobs_batch: return submit_batch(req, res);
      case route::windfields: return method == "POST" ? post_windfield(req, res) : list_windfields(req, res);
      case route::windfield: return get_windfield(res, m.id_text);
      default: break;
    }
    // Routes under /v1/jobs/{id}.
    auto id = to_integer(m.id_text);
    if (!id || *id <= 0) {
      write_problem(res, {404, "job-not-found", "Job not found", "no job with id '" + m.id_text + "'"});
      return;
    }
    switch (m.which) {
      case route::job: return method == "DELETE" ? delete_job(res, *id) : get_job(req, res, *id);
      case route::job_result: return get_result(res, *id);
      case route::job_cp: return get_cp(req, res, *id);
      case route::job_cp_svg: return get_cp_svg(res, *id);
      case route::job_cancel: return cancel_job(res, *id);
      case route::job_table: return get_table(req, res, *id);
      case route::job_plot_svg: return get_plot_svg(res, *id);
      default: break;
    }
    write_problem(res, {404, "not-found", "Not Found", "no resource at " + req.path});
  }

  bool authorized(const Request& req) const {
    // The scheme is case-insensitive (RFC 9110 11.1): "bearer T" is "Bearer T".
    std::string header = req.get_header_value("Authorization");
    if (header.size() >= 7 && strncasecmp(header.c_str(), "bearer ", 7) == 0) header.replace(0, 7, "Bearer ");
    const std::string expected = "Bearer " + c_.config.api_token;
    // Compare in time independent of where the first difference is.
    unsigned diff = header.size() != expected.size();
    for (std::size_t i = 0; i < expected.size(); ++i)
      diff |= static_cast<unsigned char>(i < header.size() ? header[i] : 0) ^
              static_cast<unsigned char>(expected[i]);
    return diff == 0;
  }

  void serve_asset(Response& res, const std::string& path, const char* type) {
    auto data = find_asset(path);
    if (!data) {
      write_problem(res, {404, "not-found", "Not Found", path + " is not embedded in this build"});
      return;
    }
    res.status = 200;
    res.set_header("Cache-Control", "no-cache");
    res.set_content(std::string(*data), type);
  }

  void readyz(Response& res) {
    if (c_.draining) {
      write_problem(res, {503, "draining", "Shutting down", "the server is draining"});
      return;
    }
    try {
      c_.store.probe_writable();
    } catch (const store_error& e) {
      write_problem(res, {503, "database-not-writable", "Database not writable", e.what()});
      return;
    }
    send_json(res, 200, {{"status", "ready"}});
  }

  void metrics_text(Response& res) {
    std::map<job_status, std::int64_t> counts;
    try {
      counts = c_.store.counts();
    } catch (const store_error&) {
      // Render what this process knows; the job gauges are simply absent.
    }
    res.status = 200;
    res.set_content(c_.stats.render(counts), "text/plain; version=0.0.4; charset=utf-8");
  }

  // ---------------------------------------------------------------- submit

  double job_budget() const { return c_.config.max_job_cost > 0 ? c_.config.max_job_cost : default_max_job_cost; }
  static constexpr std::size_t max_listed_errors = 100;

  // Parses the body as JSON, answering 400 when it is not.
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

  // The queue priority is the case's own "priority" member (schema: integer
  // -100..100, ignored by the solver); ?priority= overrides it, and is written
  // into the case so that the stored case says what was used.
  static void apply_query_priority(nlohmann::json& doc, const std::optional<int>& priority) {
    if (priority && doc.is_object()) doc["priority"] = *priority;
  }
  static int priority_of(const nlohmann::json& normalized) {
    auto it = normalized.find("priority");
    return it != normalized.end() && it->is_number_integer() ? it->get<int>() : 0;
  }
  static new_job job_of(const parsed_case& parsed) {
    const nlohmann::json& normalized = parsed.normalized;
    auto it = normalized.find("name");
    return {normalized.dump(), priority_of(normalized),
            it != normalized.end() && it->is_string() ? it->get<std::string>() : std::string(),
            to_string(parsed.kind)};
  }

  // Resolves stored wind-field ids for parse_case from the store, each id read
  // and parsed once per request (a batch of cases on one 10 MB field reads it
  // once); `bytes` adds up the text size of every document handed out (the
  // caller resets it per case: a rough memory cost of that parsed case).
  struct request_resolver {
    job_store& store;
    std::map<std::string, std::pair<std::optional<nlohmann::json>, std::size_t>> seen = {};
    std::size_t bytes = 0;
    windfield_resolver get() {
      return [this](const std::string& id) -> std::optional<nlohmann::json> {
        auto it = seen.find(id);
        if (it == seen.end()) {
          std::size_t size = 0;
          auto doc = store_resolver(store, &size)(id);
          it = seen.emplace(id, std::pair{std::move(doc), size}).first;
        }
        bytes += it->second.second;
        return it->second.first;
      };
    }
  };

  // The size to report to worker_pool::remember for a parsed case, which
  // counts ~8 bytes of memory per byte of case text: a resolved wind field is
  // held as doubles, about one byte per byte of its JSON text.
  static std::size_t remembered_size(const new_job& job, std::size_t field_bytes) {
    return job.case_json.size() + field_bytes / 8;
  }
  // Parsed cases kept in memory (roughly, bytes) while a batch is validated;
  // beyond this (cases on large wind fields hold their grids) the rest are
  // parsed again by the worker from the database.
  static constexpr std::size_t max_kept_parsed_bytes = 32u << 20;

  bool query_priority(const Request& req, Response& res, std::optional<int>& priority) {
    if (!req.has_param("priority")) return true;
    auto v = to_integer(req.get_param_value("priority"));
    if (!v || *v < -max_priority || *v > max_priority) {
      write_problem(res, {400, "invalid-parameter", "Invalid query parameter",
                          "priority must be an integer -100..100",
                          {{"errors", {{{"parameter", "priority"}, {"message", "must be an integer -100..100"}}}}}});
      return false;
    }
    priority = static_cast<int>(*v);
    return true;
  }

  // Reads the Idempotency-Key header; false (with a 400) when it is malformed.
  bool idempotency_key(const Request& req, Response& res, std::optional<std::string>& key) {
    if (!req.has_header("Idempotency-Key")) return true;
    std::string k = req.get_header_value("Idempotency-Key");
    bool ok = !k.empty() && k.size() <= 255;
    for (unsigned char ch : k) ok = ok && ch >= 0x20 && ch < 0x7f;
    if (!ok) {
      write_problem(res, {400, "invalid-idempotency-key", "Invalid Idempotency-Key",
                          "Idempotency-Key must be 1..255 printable ASCII characters"});
      return false;
    }
    key = k;
    return true;
  }

  void validation_problem(Response& res, const std::vector<field_error>& errors, const std::string& what,
                          const char* title = "Invalid case") {
    // At most the first 100 errors are listed; errors_total counts them all.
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

  nlohmann::json created_json(std::int64_t id, job_status status, std::string_view kind) {
    return {{"id", std::to_string(id)}, {"status", to_string(status)}, {"links", links_for(id, kind)}};
  }

  void submit_one(const Request& req, Response& res) {
    auto doc = parse_body(req, res);
    if (!doc) return;
    std::optional<int> priority;
    if (!query_priority(req, res, priority)) return;
    std::optional<std::string> key;
    if (!idempotency_key(req, res, key)) return;
    apply_query_priority(*doc, priority);
    const std::string digest = request_digest("job\n" + doc->dump());

    request_resolver fields{c_.store};
    parsed_case parsed = parse_case(*doc, fields.get());
    if (!parsed.errors.empty() || !parsed.value) {
      auto errors = parsed.errors;
      if (errors.empty()) errors.push_back({"", "invalid case"});
      validation_problem(res, errors, "the case");
      return;
    }
    if (auto over = over_budget(parsed, estimate_cost(parsed), job_budget()); !over.empty()) {
      validation_problem(res, over, "the case");
      return;
    }
    const new_job job = job_of(parsed);
    std::optional<idempotency> idem;
    if (key) idem = idempotency{*key, digest};
    auto out = c_.store.submit(std::span<const new_job>(&job, 1), idem);
    if (out.outcome == submit_outcome::created && c_.workers)
      c_.workers->remember(out.ids.at(0), std::move(parsed), remembered_size(job, fields.bytes));
    respond_submitted(res, out, std::span<const new_job>(&job, 1), false);
  }

  void submit_batch(const Request& req, Response& res) {
    auto doc = parse_body(req, res);
    if (!doc) return;
    std::optional<int> priority;
    if (!query_priority(req, res, priority)) return;
    std::optional<std::string> key;
    if (!idempotency_key(req, res, key)) return;
    if (doc->is_array())
      for (auto& item : *doc) apply_query_priority(item, priority);
    const std::string digest = request_digest("batch\n" + doc->dump());

    std::vector<field_error> errors;
    if (!doc->is_array() || doc->empty() || static_cast<int>(doc->size()) > c_.config.max_batch) {
      errors.push_back({"", "must be an array of 1.." + std::to_string(c_.config.max_batch) + " cases"});
      validation_problem(res, errors, "the batch");
      return;
    }
    std::vector<new_job> jobs;
    std::vector<std::optional<parsed_case>> parsed_all;
    std::vector<std::size_t> costs;
    std::size_t kept = 0;
    double total_cost = 0.0;
    jobs.reserve(doc->size());
    request_resolver fields{c_.store};
    for (std::size_t i = 0; i < doc->size(); ++i) {
      const std::string prefix = "/" + std::to_string(i);
      fields.bytes = 0;
      parsed_case parsed = parse_case((*doc)[i], fields.get());
      for (auto& e : parsed.errors) errors.push_back({prefix + e.pointer, e.message});
      if (parsed.errors.empty() && !parsed.value) errors.push_back({prefix, "invalid case"});
      if (parsed.value) {
        const cost_estimate cost = estimate_cost(parsed);
        total_cost += cost.seconds;
        for (auto& e : over_budget(parsed, cost, job_budget(), prefix)) errors.push_back(std::move(e));
      }
      if (errors.size() > 10 * max_listed_errors) break;  // enough to report
      if (errors.empty()) {
        jobs.push_back(job_of(parsed));
        const std::size_t size = remembered_size(jobs.back(), fields.bytes);
        costs.push_back(size);
        if (kept + 8 * size <= max_kept_parsed_bytes) {
          kept += 8 * size;
          parsed_all.push_back(std::move(parsed));
        } else {
          parsed_all.push_back(std::nullopt);
        }
      }
    }
    const double batch_budget = c_.config.max_batch_cost > 0 ? c_.config.max_batch_cost : default_max_batch_cost;
    if (errors.empty() && total_cost > batch_budget) {
      char text[200];
      std::snprintf(text, sizeof text,
                    "estimated total cost %.0f core-seconds of %zu cases exceeds the budget of %.0f per batch "
                    "(--max-batch-cost); submit fewer or lighter cases",
                    total_cost, doc->size(), batch_budget);
      errors.push_back({"", text});
    }
    if (!errors.empty()) {
      validation_problem(res, errors, "the batch");
      return;
    }
    std::optional<idempotency> idem;
    if (key) idem = idempotency{*key, digest};
    auto out = c_.store.submit(jobs, idem);
    if (out.outcome == submit_outcome::created && c_.workers)
      for (std::size_t i = 0; i < out.ids.size() && i < parsed_all.size(); ++i)
        if (parsed_all[i]) c_.workers->remember(out.ids[i], std::move(*parsed_all[i]), costs[i]);
    respond_submitted(res, out, jobs, true);
  }

  // `jobs` are the submitted jobs in request order (their kinds label new
  // jobs; a replay reads status and kind from the store).
  void respond_submitted(Response& res, const submit_outcome& out, std::span<const new_job> jobs, bool batch) {
    if (out.outcome == submit_outcome::conflict) {
      write_problem(res, {409, "idempotency-conflict", "Idempotency-Key reused",
                          "this Idempotency-Key was used before with a different request body",
                          {{"jobs", [&] {
                              nlohmann::json ids = nlohmann::json::array();
                              for (auto id : out.ids) ids.push_back(std::to_string(id));
                              return ids;
                            }()}}});
      return;
    }
    const bool replay = out.outcome == submit_outcome::replayed;
    if (replay) res.set_header("Idempotent-Replayed", "true");
    else if (c_.workers) c_.workers->notify();
    auto created = [&](std::size_t i) {
      const auto id = out.ids.at(i);
      if (!replay) return created_json(id, job_status::queued, i < jobs.size() ? jobs[i].kind : std::string());
      auto r = c_.store.get(id);
      return created_json(id, r ? r->status : job_status::canceled, r ? r->kind : std::string());
    };
    const int code = replay ? 200 : 202;
    if (!batch) {
      res.set_header("Location", "/v1/jobs/" + std::to_string(out.ids.at(0)));
      send_json(res, code, created(0));
      return;
    }
    nlohmann::json list = nlohmann::json::array();
    for (std::size_t i = 0; i < out.ids.size(); ++i) list.push_back(created(i));
    send_json(res, code, {{"jobs", list}});
  }

  // ---------------------------------------------------------------- read

  void not_found(Response& res, std::int64_t id) {
    write_problem(res, {404, "job-not-found", "Job not found", "no job with id '" + std::to_string(id) + "'"});
  }

  void get_job(const Request& req, Response& res, std::int64_t id) {
    double wait = 0;
    if (req.has_param("wait")) {
      try {
        std::size_t used = 0;
        const std::string text = req.get_param_value("wait");
        wait = std::stod(text, &used);
        if (used != text.size() || !(wait >= 0 && wait <= 30)) throw std::invalid_argument("range");
      } catch (const std::exception&) {
        write_problem(res, {400, "invalid-parameter", "Invalid query parameter", "wait must be 0..30 seconds",
                            {{"errors", {{{"parameter", "wait"}, {"message", "must be a number 0..30"}}}}}});
        return;
      }
    }
    auto record = c_.store.get(id, true);
    if (record && wait > 0 && !is_terminal(record->status)) {
      const auto deadline = steady::now() + std::chrono::duration_cast<steady::duration>(
                                                std::chrono::duration<double>(wait));
      c_.waiters.wait(id, deadline, [&] {
        auto r = c_.store.get(id);
        return !r || is_terminal(r->status);
      });
      record = c_.store.get(id, true);
    }
    if (!record) return not_found(res, id);
    if (!is_terminal(record->status)) res.set_header("Retry-After", "1");
    send_json(res, 200, job_json(*record, true));
  }

  // The stored result text of a succeeded job, or a 404/409 answer.
  std::optional<std::string> finished_result(Response& res, std::int64_t id) {
    auto record = c_.store.get(id);
    if (!record) {
      not_found(res, id);
      return std::nullopt;
    }
    // A canceled sweep keeps the rows it finished (its result says "canceled").
    if (record->status == job_status::succeeded || record->status == job_status::canceled) {
      if (auto text = c_.store.result(id)) return text;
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

  void get_result(Response& res, std::int64_t id) {
    auto text = finished_result(res, id);
    if (!text) return;
    res.status = 200;
    res.set_content(std::move(*text), "application/json");
  }

  std::optional<cp_distribution> read_cp(Response& res, std::int64_t id, nlohmann::json* result_out = nullptr) {
    if (auto record = c_.store.get(id); record && is_sweep_kind(record->kind)) {
      const std::string self = "/v1/jobs/" + std::to_string(id);
      write_problem(res, {404, "not-a-single-case", "Not a single case",
                          "this job is a " + record->kind + " sweep; its rows are in " + self + "/table",
                          {{"kind", record->kind}, {"table", self + "/table"}}});
      return std::nullopt;
    }
    auto text = finished_result(res, id);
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

  void get_cp(const Request& req, Response& res, std::int64_t id) {
    bool csv = req.get_header_value("Accept").find("text/csv") != std::string::npos;
    if (req.has_param("format")) {
      const std::string f = req.get_param_value("format");
      if (f == "csv") csv = true;
      else if (f == "json") csv = false;
      else {
        write_problem(res, {400, "invalid-parameter", "Invalid query parameter", "format must be csv or json",
                            {{"errors", {{{"parameter", "format"}, {"message", "must be csv or json"}}}}}});
        return;
      }
    }
    auto cp = read_cp(res, id);
    if (!cp) return;
    res.status = 200;
    res.set_header("Vary", "Accept");
    if (csv) {
      res.set_header("Content-Disposition", "inline; filename=\"job-" + std::to_string(id) + "-cp.csv\"");
      res.set_content(cp_csv(*cp), "text/csv; charset=utf-8");
    } else {
      auto j = cp_json(*cp);
      j["id"] = std::to_string(id);
      send_json(res, 200, j);
    }
  }

  static std::string describe_number(const nlohmann::json& j, const char* key, const char* label) {
    auto it = j.find(key);
    if (it == j.end() || !it->is_number()) return {};
    char buf[64];
    std::snprintf(buf, sizeof buf, "%s = %.4f", label, it->get<double>());
    return buf;
  }

  void get_cp_svg(Response& res, std::int64_t id) {
    nlohmann::json result;
    auto cp = read_cp(res, id, &result);
    if (!cp) return;
    std::string title = "Pressure distribution, job " + std::to_string(id);
    if (auto c = result.find("case"); c != result.end() && c->is_object()) {
      if (auto a = c->find("airfoil"); a != c->end() && a->is_object()) {
        std::string label = a->value("type", std::string());
        if (a->contains("code") && (*a)["code"].is_string()) label = "NACA " + (*a)["code"].get<std::string>();
        if (!label.empty()) title += " \xE2\x80\x94 " + label;
      }
      if (auto alpha = c->find("alpha_deg"); alpha != c->end() && alpha->is_number()) {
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

  void list_jobs(const Request& req, Response& res) {
    auto bad = [&](const char* param, const std::string& message) {
      write_problem(res, {400, "invalid-parameter", "Invalid query parameter",
                          std::string(param) + " " + message,
                          {{"errors", {{{"parameter", param}, {"message", message}}}}}});
    };
    std::optional<job_status> status;
    if (req.has_param("status") && !req.get_param_value("status").empty()) {
      status = parse_job_status(req.get_param_value("status"));
      if (!status) return bad("status", "must be one of queued, running, succeeded, failed, canceled");
    }
    int limit = 50;
    if (req.has_param("limit")) {
      auto v = to_integer(req.get_param_value("limit"));
      if (!v || *v < 1 || *v > 200) return bad("limit", "must be an integer 1..200");
      limit = static_cast<int>(*v);
    }
    std::optional<std::int64_t> before;
    if (req.has_param("cursor") && !req.get_param_value("cursor").empty()) {
      before = decode_cursor(req.get_param_value("cursor"));
      if (!before) return bad("cursor", "is not a cursor this server issued");
    }
    auto page = c_.store.list(status, limit, before);
    nlohmann::json jobs = nlohmann::json::array();
    for (auto& r : page.jobs) jobs.push_back(job_json(r, false));
    nlohmann::json body = {{"jobs", std::move(jobs)}};
    if (page.next_before) body["next_cursor"] = encode_cursor(*page.next_before);
    send_json(res, 200, body);
  }

  // ---------------------------------------------------------------- sweeps

  // The parsed result of a sweep job that has one (succeeded, or canceled
  // with rows), or a 404 (unknown job, not a sweep) / 409 (no result yet).
  std::optional<nlohmann::json> sweep_result(Response& res, std::int64_t id) {
    auto record = c_.store.get(id);
    if (!record) {
      not_found(res, id);
      return std::nullopt;
    }
    if (!is_sweep_kind(record->kind)) {
      const std::string self = "/v1/jobs/" + std::to_string(id);
      write_problem(res, {404, "not-a-sweep", "Not a sweep",
                          "this job is a single case; its coefficients are in " + self + "/result",
                          {{"kind", kind_of(*record)}, {"result", self + "/result"}}});
      return std::nullopt;
    }
    auto text = finished_result(res, id);
    if (!text) return std::nullopt;
    auto result = nlohmann::json::parse(*text, nullptr, false);
    if (!result.is_object() || !result.contains("table") || !result["table"].is_object()) {
      write_problem(res, {500, "result-without-table", "Result has no table",
                          "the stored result of job " + std::to_string(id) + " has no table"});
      return std::nullopt;
    }
    return result;
  }

  // ?format=csv|json, or Accept: text/csv; false (with a 400) when invalid.
  bool wants_csv(const Request& req, Response& res, bool& csv) {
    csv = req.get_header_value("Accept").find("text/csv") != std::string::npos;
    if (!req.has_param("format")) return true;
    const std::string f = req.get_param_value("format");
    if (f == "csv" || f == "json") {
      csv = f == "csv";
      return true;
    }
    write_problem(res, {400, "invalid-parameter", "Invalid query parameter", "format must be csv or json",
                        {{"errors", {{{"parameter", "format"}, {"message", "must be csv or json"}}}}}});
    return false;
  }

  void get_table(const Request& req, Response& res, std::int64_t id) {
    bool csv = false;
    if (!wants_csv(req, res, csv)) return;
    auto result = sweep_result(res, id);
    if (!result) return;
    const nlohmann::json& table = (*result)["table"];
    res.set_header("Vary", "Accept");
    if (csv) {
      res.status = 200;
      res.set_header("Content-Disposition", "attachment; filename=\"job-" + std::to_string(id) + ".csv\"");
      res.set_content(table_to_csv(table), "text/csv; charset=utf-8");
      return;
    }
    nlohmann::json body = table;
    body["id"] = std::to_string(id);
    body["kind"] = result->value("kind", std::string());
    body["status"] = result->value("status", std::string("ok"));
    send_json(res, 200, body);
  }

  void get_plot_svg(Response& res, std::int64_t id) {
    auto result = sweep_result(res, id);
    if (!result) return;
    std::string why;
    auto figure = sweep_figure(*result, "job " + std::to_string(id), &why);
    if (!figure) {
      write_problem(res, {500, "result-without-table", "Result cannot be plotted",
                          "the stored result of job " + std::to_string(id) + " cannot be plotted: " + why});
      return;
    }
    res.status = 200;
    res.set_content(render_plot_svg(*figure), "image/svg+xml");
  }

  // ---------------------------------------------------------------- wind fields

  // The media type of the request without parameters, lower case ("" when absent).
  static std::string media_type(const Request& req) {
    std::string t = req.get_header_value("Content-Type");
    if (auto semi = t.find(';'); semi != std::string::npos) t.erase(semi);
    while (!t.empty() && (t.back() == ' ' || t.back() == '\t')) t.pop_back();
    std::size_t start = t.find_first_not_of(" \t");
    t = start == std::string::npos ? std::string() : t.substr(start);
    for (auto& ch : t) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
    return t;
  }

  // Why a CSV body is not text at all (empty, NUL bytes, invalid UTF-8, an
  // unterminated quoted field), answered 400; everything the body says about
  // the grid is the contract's to judge (422).
  static std::optional<std::string> csv_syntax_error(std::string_view text) {
    if (text.find_first_not_of(" \t\r\n") == std::string_view::npos) return "the body is empty";
    std::size_t line = 1;
    bool quoted = false;
    std::size_t quote_line = 0;
    for (std::size_t i = 0; i < text.size();) {
      const auto c = static_cast<unsigned char>(text[i]);
      if (c == 0) return "line " + std::to_string(line) + ": a NUL byte (not a text file?)";
      if (c < 0x80) {
        if (c == '\n') ++line;
        if (c == '"') {
          quoted = !quoted;  // a doubled quote toggles twice
          quote_line = line;
        }
        ++i;
        continue;
      }
      // One UTF-8 sequence: lead byte, then 1..3 continuation bytes.
      const int extra = (c & 0xE0) == 0xC0 ? 1 : (c & 0xF0) == 0xE0 ? 2 : (c & 0xF8) == 0xF0 ? 3 : -1;
      bool ok = extra > 0 && c != 0xC0 && c != 0xC1 && c <= 0xF4;
      for (int k = 1; ok && k <= extra; ++k)
        ok = i + k < text.size() && (static_cast<unsigned char>(text[i + k]) & 0xC0) == 0x80;
      if (!ok) return "line " + std::to_string(line) + ": not UTF-8 text";
      i += static_cast<std::size_t>(extra) + 1;
    }
    if (quoted) return "line " + std::to_string(quote_line) + ": a quoted field is not closed";
    return std::nullopt;
  }

  void post_windfield(const Request& req, Response& res) {
    const std::string type = media_type(req);
    parsed_windfield parsed;
    if (type.empty() || type == "application/json" || type.ends_with("+json")) {
      auto doc = parse_body(req, res);
      if (!doc) return;
      parsed = parse_windfield(*doc);
    } else if (type == "text/csv" || type == "application/csv") {
      if (auto why = csv_syntax_error(req.body)) {
        write_problem(res, {400, "malformed-csv", "Malformed CSV", "the body is not CSV text: " + *why,
                            {{"errors", {{{"pointer", "/csv"}, {"message", *why}}}}}});
        return;
      }
      auto param = [&](const char* name) { return req.has_param(name) ? req.get_param_value(name) : std::string(); };
      parsed = windfield_from_csv(req.body, param("length"), param("speed"), param("name"));
    } else {
      write_problem(res, {415, "unsupported-media-type", "Unsupported Media Type",
                          "send a wind field as application/json or text/csv" +
                              (type.empty() ? std::string() : ", not " + type)});
      return;
    }
    if (!parsed.errors.empty() || parsed.normalized.is_null()) {
      auto errors = parsed.errors;
      if (errors.empty()) errors.push_back({"", "invalid wind field"});
      validation_problem(res, errors, "the wind field", "Invalid wind field");
      return;
    }
    auto meta = windfield_meta_of(parsed.normalized);
    if (!meta) {
      write_problem(res, {500, "internal-error", "Internal error", "the normalized wind field lacks its grid"});
      return;
    }
    for (const char* added : {"id", "created_at", "links"}) parsed.normalized.erase(added);
    const auto stored = c_.store.insert_windfield(
        *meta, parsed.normalized.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace));
    res.set_header("Location", "/v1/windfields/" + windfield_id_text(stored.id));
    send_json(res, 201, windfield_meta_json(stored));
  }

  void list_windfields(const Request& req, Response& res) {
    auto bad = [&](const char* param, const std::string& message) {
      write_problem(res, {400, "invalid-parameter", "Invalid query parameter", std::string(param) + " " + message,
                          {{"errors", {{{"parameter", param}, {"message", message}}}}}});
    };
    int limit = 50, offset = 0;
    if (req.has_param("limit")) {
      auto v = to_integer(req.get_param_value("limit"));
      if (!v || *v < 1 || *v > 200) return bad("limit", "must be an integer 1..200");
      limit = static_cast<int>(*v);
    }
    if (req.has_param("offset")) {
      auto v = to_integer(req.get_param_value("offset"));
      if (!v || *v < 0 || *v > 1000000000) return bad("offset", "must be an integer 0..1000000000");
      offset = static_cast<int>(*v);
    }
    auto page = c_.store.list_windfields(limit, offset);
    nlohmann::json items = nlohmann::json::array();
    for (auto& m : page.items) items.push_back(windfield_meta_json(m));
    nlohmann::json body = {{"items", std::move(items)}, {"total", page.total}, {"limit", limit}, {"offset", offset}};
    if (offset + static_cast<std::int64_t>(page.items.size()) < page.total) body["next_offset"] = offset + limit;
    send_json(res, 200, body);
  }

  void get_windfield(Response& res, const std::string& id_text) {
    auto id = parse_windfield_id(id_text);
    auto record = id ? c_.store.get_windfield(*id, true) : std::nullopt;
    if (!record) {
      write_problem(res, {404, "windfield-not-found", "Wind field not found",
                          "no wind field with id '" + id_text + "'"});
      return;
    }
    res.status = 200;
    res.set_content(windfield_document_text(*record), "application/json");
  }

  // ---------------------------------------------------------------- change

  void cancel_job(Response& res, std::int64_t id) {
    auto outcome = c_.store.cancel(id);
    if (outcome == cancel_outcome::not_found) return not_found(res, id);
    if (outcome == cancel_outcome::requested && c_.workers) c_.workers->request_cancel(id);
    if (outcome == cancel_outcome::canceled) {
      c_.waiters.notify(id);
      if (c_.workers) c_.workers->forget(id);
    }
    auto record = c_.store.get(id);
    if (!record) return not_found(res, id);
    if (outcome == cancel_outcome::finished) {
      write_problem(res, {409, "job-finished", "Job already finished",
                          "job " + std::to_string(id) + " is " + to_string(record->status) + " and cannot be canceled",
                          {{"job_status", to_string(record->status)}}});
      return;
    }
    if (!is_terminal(record->status)) res.set_header("Retry-After", "1");
    send_json(res, outcome == cancel_outcome::requested ? 202 : 200, job_json(*record, false));
  }

  void delete_job(Response& res, std::int64_t id) {
    job_status status = job_status::queued;
    auto outcome = c_.store.remove(id, &status);
    if (outcome == remove_outcome::not_found) return not_found(res, id);
    if (outcome == remove_outcome::not_finished) {
      res.set_header("Retry-After", "1");
      write_problem(res, {409, "job-not-finished", "Job not finished",
                          "job " + std::to_string(id) + " is " + to_string(status) +
                              "; cancel it first, or wait until it finishes",
                          {{"job_status", to_string(status)}}});
      return;
    }
    res.status = 204;
  }

  api_context c_;
  browser_policy browser_{c_.config.bind, c_.config.public_names};
};

}  // namespace

// ------------------------------------------------------------------ public

void job_waiters::notify(std::int64_t id) {
  std::lock_guard lock(mutex_);
  auto it = waiting_.find(id);
  if (it == waiting_.end()) return;
  it->second->fired = true;
  it->second->cv.notify_all();
}

std::string route_label(const std::string& path) { return template_of(match(path).which); }

namespace {
const char* const b64 = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789-_";
}

std::string encode_cursor(std::int64_t before_id) {
  const std::string plain = "j1:" + std::to_string(before_id);
  std::string out;
  unsigned value = 0;
  int bits = 0;
  for (unsigned char c : plain) {
    value = (value << 8) | c;
    bits += 8;
    while (bits >= 6) {
      out += b64[(value >> (bits - 6)) & 63];
      bits -= 6;
    }
  }
  if (bits > 0) out += b64[(value << (6 - bits)) & 63];
  return out;
}

std::optional<std::int64_t> decode_cursor(const std::string& cursor) {
  if (cursor.size() > 64) return std::nullopt;
  std::string plain;
  unsigned value = 0;
  int bits = 0;
  for (char c : cursor) {
    const char* p = std::strchr(b64, c);
    if (!p || c == '\0') return std::nullopt;
    value = (value << 6) | static_cast<unsigned>(p - b64);
    bits += 6;
    if (bits >= 8) {
      plain += static_cast<char>((value >> (bits - 8)) & 0xff);
      bits -= 8;
    }
  }
  if (!plain.starts_with("j1:")) return std::nullopt;
  auto id = to_integer(std::string_view(plain).substr(3));
  if (!id || *id <= 0) return std::nullopt;
  return *id;
}

void install_api(httplib::Server& server, api_context ctx) {
  auto handler = std::make_shared<api>(ctx);
  auto route_all = [handler](const Request& req, Response& res) { handler->handle(req, res); };

  server.set_pre_routing_handler([handler](const Request& req, Response& res) {
    request_start = steady::now();
    // httplib reads a POST/PUT/PATCH body until the connection closes when it
    // has neither Content-Length nor Transfer-Encoding (`curl -X POST`
    // without data): answer those now, with an empty body, instead of after
    // the read timeout. Methods with no handler table (CONNECT, TRACE) too.
    const bool body_method = req.method == "POST" || req.method == "PUT" || req.method == "PATCH";
    const bool framed = req.has_header("Content-Length") || req.has_header("Transfer-Encoding");
    const bool table = body_method || req.method == "GET" || req.method == "HEAD" || req.method == "DELETE" ||
                       req.method == "OPTIONS";
    if (table && (!body_method || framed)) return httplib::Server::HandlerResponse::Unhandled;
    handler->handle(req, res);
    return httplib::Server::HandlerResponse::Handled;
  });
  server.Get(".*", route_all);
  // POST bodies are read here rather than by httplib, which would parse an
  // application/x-www-form-urlencoded body (what `curl -d` sends) as form
  // fields and refuse it above 8 KiB with 413: a case is JSON whatever the
  // client calls it. The --max-body limit still applies.
  // Wind fields have a limit of their own (max_windfield_body, 16 MiB).
  const std::size_t body_limit = ctx.config.max_body;
  const std::size_t field_limit = ctx.config.max_windfield_body;
  server.Post(".*", [handler, body_limit, field_limit](const Request& req, Response& res,
                                                       const httplib::ContentReader& reader) {
    const bool field = match(req.path).which == route::windfields;
    const std::size_t post_limit = field ? field_limit : body_limit;
    if (req.is_multipart_form_data()) {
      res.set_header("Connection", "close");  // the body is left unread
      write_problem(res, {415, "unsupported-media-type", "Unsupported Media Type",
                          field ? "send a wind field as application/json or text/csv, not as multipart/form-data"
                                : "send the case as application/json, not as multipart/form-data"});
      return;
    }
    // A declared length over the limit is refused before reading (httplib's
    // own limit is the larger of the two).
    if (req.has_header("Content-Length")) {
      auto declared = to_integer(req.get_header_value("Content-Length"));
      if (declared && *declared > 0 && static_cast<unsigned long long>(*declared) > post_limit) {
        res.set_header("Connection", "close");
        write_problem(res, {413, "body-too-large", "Content Too Large",
                            "the request body is larger than " + std::to_string(post_limit) + " bytes"});
        return;
      }
    }
    Request full = req;
    bool too_large = false;
    const bool complete = reader([&](const char* data, std::size_t n) {
      if (full.body.size() + n > post_limit) {
        too_large = true;
        return false;
      }
      full.body.append(data, n);
      return true;
    });
    if (!complete || too_large) {
      res.set_header("Connection", "close");
      const bool over = too_large || res.status == 413;
      write_problem(res, {over ? 413 : 400, over ? "body-too-large" : "bad-request",
                          over ? "Content Too Large" : "Bad Request",
                          over ? "the request body is larger than " + std::to_string(post_limit) + " bytes"
                               : std::string("the request body could not be read")});
      return;
    }
    handler->handle(full, res);
  });
  server.Put(".*", route_all);
  server.Patch(".*", route_all);
  server.Delete(".*", route_all);
  server.Options(".*", route_all);

  // Answers httplib produces itself (unparsable request, body too large, ...)
  // arrive here with an empty body; ours already carry a problem document.
  const std::size_t max_body = std::max(ctx.config.max_body, ctx.config.max_windfield_body);
  server.set_error_handler(httplib::Server::HandlerWithResponse(
      [max_body](const Request& req, Response& res) {
        if (!res.body.empty()) return httplib::Server::HandlerResponse::Unhandled;
        std::string detail = "the request could not be handled";
        std::string slug = "http-error";
        // cpp-httplib answers 400 to a method outside its fixed set (PROPFIND,
        // MKCOL, ...): that is 501 Not Implemented.
        static const char* const known[] = {"GET", "HEAD", "POST", "PUT", "DELETE", "CONNECT", "OPTIONS", "TRACE", "PATCH", "PRI"};
        const bool token = !req.method.empty() && req.method.size() <= 32 &&
                           std::all_of(req.method.begin(), req.method.end(), [](char ch) { return ch >= 'A' && ch <= 'Z'; });
        if (res.status == 400 && token && std::find(std::begin(known), std::end(known), req.method) == std::end(known)) {
          res.status = 501;
          write_problem(res, {501, "method-not-implemented", "Not Implemented",
                              "the method " + req.method + " is not implemented by this server"});
          return httplib::Server::HandlerResponse::Handled;
        }
        if (res.status == 413) {
          detail = "the request body is larger than " + std::to_string(max_body) + " bytes";
          slug = "body-too-large";
        } else if (res.status == 400) {
          detail = "the request is malformed (or its chunked body exceeds " + std::to_string(max_body) + " bytes)";
          slug = "bad-request";
        } else if (res.status == 404) {
          slug = "not-found";
          detail = "no such resource";
        }
        write_problem(res, {res.status, slug, status_title(res.status), detail});
        return httplib::Server::HandlerResponse::Handled;
      }));
  server.set_exception_handler([](const Request&, Response& res, std::exception_ptr ep) {
    std::string what = "unknown exception";
    try {
      if (ep) std::rethrow_exception(ep);
    } catch (const std::exception& e) {
      what = e.what();
    } catch (...) {
    }
    log_event(spdlog::level::err, "unhandled exception in HTTP layer", {{"error", what}});
    write_problem(res, {500, "internal-error", "Internal error", what});
  });

  // Requests are counted in the post-routing handler, which cpp-httplib runs
  // before it writes the response: counted in the logger (after the write), a
  // client could read /metrics before its previous request was counted.
  metrics* stats = &ctx.stats;
  server.set_post_routing_handler([stats](const Request& req, Response& res) {
    double seconds = 0;
    if (request_start != steady::time_point{})
      seconds = std::chrono::duration<double>(steady::now() - request_start).count();
    stats->observe_http(route_label(req.path), req.method, res.status, seconds);
  });
  server.set_logger([](const Request& req, const Response& res) {
    double seconds = 0;
    if (request_start != steady::time_point{})
      seconds = std::chrono::duration<double>(steady::now() - request_start).count();
    request_start = {};
    const auto level = res.status >= 500   ? spdlog::level::warn
                       : res.status >= 400 ? spdlog::level::info
                                           : spdlog::level::debug;
    if (!log_enabled(level)) return;
    log_event(level, "http request",
              {{"method", req.method}, {"path", req.path}, {"route", route_label(req.path)}, {"status", res.status},
               {"ms", std::round(seconds * 1e5) / 100}, {"remote", req.remote_addr}});
  });
}

}  // namespace shearfoil::server
