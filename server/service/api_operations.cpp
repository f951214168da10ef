// The operational routes and the page: liveness (GET /healthz), readiness
// (GET /readyz: 503 while draining or when the database cannot be written),
// Prometheus metrics (GET /metrics), the embedded OpenAPI description and
// JSON Schemas, the web page at "/" and its static files. Everything served
// from an asset is embedded in the executable at build time (contract/assets.hpp).
#include <map>

#include "contract/assets.hpp"
#include "service/api_support.hpp"
#include "service/http_routes.hpp"
#include "service/problem.hpp"

namespace shearfoil::server {

using contract::find_asset;
using httplib::Response;

namespace {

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

void page(const route_call& call) { serve_asset(call.res, "web/index.html", content_type_for("web/index.html")); }

void static_file(const route_call& call) { serve_asset(call.res, call.id, content_type_for(call.id)); }

void openapi(const route_call& call) { serve_asset(call.res, "schema/openapi.yaml", "application/yaml"); }

void case_schema(const route_call& call) {
  serve_asset(call.res, "schema/case.schema.json", "application/schema+json");
}

void result_schema(const route_call& call) {
  serve_asset(call.res, "schema/result.schema.json", "application/schema+json");
}

void healthz(const route_call& call) { send_json(call.res, 200, {{"status", "ok"}}); }

// How long a write failure for lack of space makes readiness probe for room,
// and how much room it asks for.
constexpr std::int64_t full_memory_ms = 10 * 60 * 1000;
constexpr std::size_t probe_room = 64u << 10;

void readyz(const route_call& call) {
  if (call.ctx.draining) {
    write_problem(call.res, {503, "draining", "Shutting down", "the server is draining"});
    return;
  }
  // After a write failed for lack of space (507) the probe must also find
  // room for a few pages: a tiny write can still fit in a database that
  // refuses every job and upload.
  job_store& store = call.ctx.store;
  const std::int64_t full_ms = store.last_full_ms();
  const bool recently_full = full_ms > 0 && store.now_ms() - full_ms < full_memory_ms;
  try {
    store.probe_writable(recently_full ? probe_room : 0);
  } catch (const store_error& e) {
    call.res.set_header("Retry-After", "5");
    write_problem(call.res, {503, e.disk_full() ? "database-full" : "database-not-writable",
                             e.disk_full() ? "Database full" : "Database not writable", e.what()});
    return;
  }
  send_json(call.res, 200, {{"status", "ready"}});
}

void metrics_text(const route_call& call) {
  std::map<job_status, std::int64_t> counts;
  try {
    counts = call.ctx.store.counts();
  } catch (const store_error&) {
    // Render what this process knows; the job gauges are simply absent.
  }
  call.res.status = 200;
  call.res.set_content(call.ctx.stats.render(counts), "text/plain; version=0.0.4; charset=utf-8");
}

}  // namespace

std::vector<route> operation_routes() {
  return {
      {"/", {{"GET", page}}},
      {"/healthz", {{"GET", healthz}}},
      {"/readyz", {{"GET", readyz}}},
      {"/metrics", {{"GET", metrics_text}}},
      {"/v1/openapi.yaml", {{"GET", openapi}}},
      {"/v1/schema/case", {{"GET", case_schema}}},
      {"/v1/schema/result", {{"GET", result_schema}}},
  };
}

const route& static_file_route() {
  static const route r{"/{asset}", {{"GET", static_file}}};
  return r;
}

std::optional<std::string> static_asset_path(std::string_view path) {
  if (path.starts_with("/v1/") || path.find("..") != std::string_view::npos) return std::nullopt;
  std::string asset = "web" + std::string(path);
  if (asset.ends_with('/')) asset += "index.html";
  if (!find_asset(asset)) return std::nullopt;
  return asset;
}

}  // namespace shearfoil::server
