// The HTTP API on cpp-httplib: matching a request against the route table
// (http_routes.hpp), the checks every route shares, in order (see
// http_api.hpp), the exception barrier that turns any failure into a problem
// document, reading POST bodies under their limits, and the access log and
// request metrics. The handlers live in one file per resource (api_*.cpp).
#include "service/http_api.hpp"

#include <strings.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <mutex>

#include "service/browser_guard.hpp"
#include "service/api_support.hpp"
#include "service/http_routes.hpp"
#include "service/logging.hpp"
#include "service/problem.hpp"

namespace shearfoil::server {

using httplib::Request;
using httplib::Response;

namespace {

using steady = std::chrono::steady_clock;

// Set by the pre-routing handler, read by the logger: both run on the thread
// that serves the request.
thread_local steady::time_point request_start{};

// ------------------------------------------------------------------ routing

struct route_match {
  const route* entry = nullptr;  // null: no resource at this path
  std::string id;                // the {id} segment, or the asset path of a static file
};

// Whether `path` fits `templ` segment by segment, "{id}" standing for one
// non-empty segment (captured into `id`).
bool fits(std::string_view templ, std::string_view path, std::string& id) {
  std::string segment;
  while (true) {
    const auto t_end = templ.find('/', 1), p_end = path.find('/', 1);
    const std::string_view t = templ.substr(0, t_end), p = path.substr(0, p_end);
    if (t == "/{id}") {
      if (p.size() < 2) return false;
      segment = std::string(p.substr(1));
    } else if (t != p) {
      return false;
    }
    if (t_end == std::string_view::npos || p_end == std::string_view::npos) {
      const bool whole = t_end == std::string_view::npos && p_end == std::string_view::npos;
      if (whole) id = std::move(segment);
      return whole;
    }
    templ.remove_prefix(t_end);
    path.remove_prefix(p_end);
  }
}

route_match match(const std::string& path) {
  route_match m;
  for (const route& r : route_table())
    if (fits(r.path, path, m.id)) {
      m.entry = &r;
      return m;
    }
  if (auto asset = static_asset_path(path)) {
    m.entry = &static_file_route();
    m.id = std::move(*asset);
  }
  return m;
}

const route_method* find_method(const route& r, std::string_view method) {
  for (const auto& m : r.methods)
    if (m.method == method) return &m;
  return nullptr;
}

bool authorized(const api_context& c, const Request& req) {
  // The scheme is case-insensitive (RFC 9110 11.1): "bearer T" is "Bearer T".
  std::string header = req.get_header_value("Authorization");
  if (header.size() >= 7 && strncasecmp(header.c_str(), "bearer ", 7) == 0) header.replace(0, 7, "Bearer ");
  const std::string expected = "Bearer " + c.config.api_token;
  // Compare in time independent of where the first difference is.
  unsigned diff = header.size() != expected.size();
  for (std::size_t i = 0; i < expected.size(); ++i)
    diff |= static_cast<unsigned char>(i < header.size() ? header[i] : 0) ^
            static_cast<unsigned char>(expected[i]);
  return diff == 0;
}

// Host and Origin (403) -> route (404) -> method (405) -> bearer token (401)
// -> draining (503) -> handler.
void dispatch(const api_context& c, const Request& req, Response& res) {
  if (auto refused = check_browser_request(req, browser_policy{c.config.bind, c.config.public_names})) {
    write_problem(res, *refused);
    return;
  }
  route_match m = match(req.path);
  // Ids are canonical: no leading zeros ("/v1/jobs/00001") and no
  // percent-encoding ("/v1/jobs/%31"): one resource, one URL.
  if (m.entry && !m.id.empty() && std::string_view(m.entry->path).find("{id}") != std::string_view::npos) {
    const std::string raw = req.target.substr(0, req.target.find('?'));
    if (m.id.front() == '0' || raw != req.path) m.entry = nullptr;
  }
  if (!m.entry) {
    write_problem(res, {404, "not-found", "Not Found", "no resource at " + req.path});
    return;
  }
  const std::string allow = allowed_methods(*m.entry);
  const std::string method = req.method == "HEAD" ? std::string("GET") : req.method;
  if (req.method == "OPTIONS") {
    res.status = 204;
    res.set_header("Allow", allow + ", OPTIONS");
    return;
  }
  const route_method* handler = find_method(*m.entry, method);
  if (!handler) {
    res.set_header("Allow", allow);
    write_problem(res, {405, "method-not-allowed", "Method Not Allowed",
                        req.method + " is not allowed on " + std::string(m.entry->path) + "; allowed: " + allow});
    return;
  }
  const bool mutating = method == "POST" || method == "DELETE";
  // --protect-reads: the API's reads and /metrics need the token too; the
  // health probes, the page and the schemas stay open.
  const bool protected_read =
      c.config.protect_reads && (req.path.rfind("/v1/", 0) == 0 || req.path == "/metrics");
  if ((mutating || protected_read) && !c.config.api_token.empty() && !authorized(c, req)) {
    res.set_header("WWW-Authenticate", "Bearer realm=\"shearfoil\"");
    write_problem(res, {401, "unauthorized", "Unauthorized",
                        "this server requires 'Authorization: Bearer <token>' on " + method + " requests"});
    return;
  }
  if (method == "POST" && c.draining) {
    res.set_header("Retry-After", "5");
    write_problem(res, {503, "draining", "Shutting down",
                        "the server is shutting down and accepts no new work; retry against its successor"});
    return;
  }
  handler->handler(route_call{c, req, res, m.id});
}

std::string megabytes(std::int64_t bytes) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f MB", static_cast<double>(bytes) / 1e6);
  return buf;
}

// A warning at most once per `every` for one kind of failure, with the number
// of failures since the last one (a full disk fails every request: one line a
// second at most, not one per request).
class rate_limited_warning {
 public:
  explicit rate_limited_warning(std::chrono::seconds every) : every_(every) {}
  void log(const char* message, const nlohmann::json& fields) {
    std::int64_t count = 0;
    {
      std::lock_guard lock(mutex_);
      ++count_;
      const auto now = steady::now();
      if (logged_ != steady::time_point{} && now - logged_ < every_) return;
      logged_ = now;
      count = count_;
      count_ = 0;
    }
    nlohmann::json f = fields;
    f["failures"] = count;
    log_event(spdlog::level::warn, message, f);
  }

 private:
  std::chrono::seconds every_;
  std::mutex mutex_;
  steady::time_point logged_{};
  std::int64_t count_ = 0;
};

// Answers every request; nothing escapes (store failures are 503 busy or 507
// disk full, anything else 500, each with a log line; busy and full ones
// rate-limited to one line per 10 s with a count).
void handle(const api_context& c, const Request& req, Response& res) {
  static rate_limited_warning full_warning(std::chrono::seconds(10)), busy_warning(std::chrono::seconds(10));
  try {
    dispatch(c, req, res);
  } catch (const windfield_quota_error& e) {
    write_problem(res, {507, "windfield-quota-exceeded", "Wind-field quota exceeded",
                        "storing this wind field (" + megabytes(e.adding()) + ") would bring the stored wind fields to " +
                            megabytes(e.stored() + e.adding()) + ", over this server's quota of " +
                            megabytes(e.quota()) + " (--windfield-quota-mb); delete fields no longer needed "
                            "(DELETE /v1/windfields/{id}) or ask the operator for a larger quota",
                        {{"stored_bytes", e.stored()}, {"adding_bytes", e.adding()}, {"quota_bytes", e.quota()}}});
  } catch (const store_error& e) {
    if (e.unavailable()) {
      res.set_header("Retry-After", "2");
      write_problem(res, {503, "database-unavailable", "Database unavailable",
                          std::string("the job database cannot be reached; try again: ") + e.what()});
    } else if (e.busy()) {
      res.set_header("Retry-After", "1");
      write_problem(res, {503, "database-busy", "Database busy",
                          std::string("the job database is locked; try again: ") + e.what()});
    } else if (e.disk_full()) {
      write_problem(res, {507, "storage-full", "Storage full",
                          std::string("the job database cannot grow: ") + e.what()});
    } else {
      write_problem(res, {500, "database-error", "Database error", e.what()});
    }
    if (e.disk_full())
      full_warning.log("job store is full: writes fail with 507", {{"path", req.path}, {"error", e.what()}});
    else if (e.busy())
      busy_warning.log("job store busy: requests fail with 503", {{"path", req.path}, {"error", e.what()}});
    else
      log_event(spdlog::level::err, "job store error", {{"path", req.path}, {"error", e.what()}});
  } catch (const std::exception& e) {
    write_problem(res, {500, "internal-error", "Internal error", e.what()});
    log_event(spdlog::level::err, "handler exception", {{"path", req.path}, {"error", e.what()}});
  } catch (...) {
    write_problem(res, {500, "internal-error", "Internal error", "unknown exception"});
    log_event(spdlog::level::err, "handler exception", {{"path", req.path}});
  }
}

}  // namespace

// ------------------------------------------------------------------ public

const std::vector<route>& route_table() {
  static const std::vector<route> table = [] {
    std::vector<route> all;
    for (auto part : {operation_routes(), job_routes(), result_routes(), sweep_routes(), wind_field_routes(),
                      plot_routes()})
      all.insert(all.end(), part.begin(), part.end());
    return all;
  }();
  return table;
}

std::string allowed_methods(const route& r) {
  std::string allow;
  for (const auto& m : r.methods) {
    if (!allow.empty()) allow += ", ";
    allow += m.method;
    if (m.method == "GET") allow += ", HEAD";
  }
  return allow;
}

void job_waiters::notify(std::int64_t id) {
  std::lock_guard lock(mutex_);
  auto it = waiting_.find(id);
  if (it == waiting_.end()) return;
  it->second->fired = true;
  it->second->cv.notify_all();
}

std::string route_label(const std::string& path) {
  const route_match m = match(path);
  return m.entry ? std::string(m.entry->path) : std::string("unmatched");
}

void install_api(httplib::Server& server, api_context ctx) {
  auto handler = std::make_shared<api_context>(ctx);
  auto route_all = [handler](const Request& req, Response& res) { handle(*handler, req, res); };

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
    handle(*handler, req, res);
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
    const route_match m = match(req.path);
    const bool field = m.entry && m.entry->wind_field_upload;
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
    handle(*handler, full, res);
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
        static const char* const known[] = {"GET",     "HEAD",    "POST",  "PUT",   "DELETE",
                                            "CONNECT", "OPTIONS", "TRACE", "PATCH", "PRI"};
        const bool token = !req.method.empty() && req.method.size() <= 32 &&
                           std::all_of(req.method.begin(), req.method.end(), [](char ch) { return ch >= 'A' && ch <= 'Z'; });
        if (res.status == 400 && token && std::find(std::begin(known), std::end(known), req.method) == std::end(known)) {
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
