// The route table of the HTTP API, and what route handlers share. A route is
// its OpenAPI path template, the methods it answers and the handler of each;
// every resource file (api_jobs.cpp, api_results.cpp, api_sweeps.cpp,
// api_wind_fields.cpp, api_operations.cpp, api_plots.cpp) contributes its routes, and
// http_api.cpp matches a request against the table and applies the checks
// every route shares (404, 405, 401, 503 while draining: see http_api.hpp).
//
// Adding a route: write the handler in its resource's file, add one entry to
// that file's *_routes() list, and document the path in schema/openapi.yaml
// (service_units_test checks that the OpenAPI paths and methods equal this
// table).
#pragma once

#include <httplib.h>

#include <string>
#include <string_view>
#include <vector>

#include "service/http_api.hpp"

namespace shearfoil::server {

// What a handler is given: the service's parts, the request (its body read in
// full), the response to fill, and the text of the path's {id} segment (or,
// for a static file of the page, its asset path "web/app.mjs"; "" otherwise).
struct route_call {
  const api_context& ctx;
  const httplib::Request& req;
  httplib::Response& res;
  const std::string& id;
};
using route_handler = void (*)(const route_call& call);

struct route_method {
  std::string_view method;  // "GET" (which also answers HEAD), "POST", "DELETE"
  route_handler handler;
};

struct route {
  std::string_view path;             // as in schema/openapi.yaml; "{id}" matches one
                                     // non-empty path segment
  std::vector<route_method> methods; // in the order the Allow header lists them
  bool wind_field_upload = false;    // POST body limited by max_windfield_body, not max_body
};

// Each resource's routes, in match order within the resource.
std::vector<route> job_routes();         // api_jobs.cpp: submit, list, read, cancel, delete
std::vector<route> result_routes();      // api_results.cpp: result documents and Cp
std::vector<route> sweep_routes();       // api_sweeps.cpp: sweep tables and plots
std::vector<route> wind_field_routes();  // api_wind_fields.cpp: stored wind fields
std::vector<route> operation_routes();   // api_operations.cpp: health, metrics, schemas, page
std::vector<route> plot_routes();        // api_plots.cpp: overlays of several jobs

// Every route of the API, in match order (built once; never changes).
const std::vector<route>& route_table();

// The page's static files: any path outside /v1/ without "..", naming a file
// embedded under web/ ("/app.mjs" -> "web/app.mjs", "/dir/" -> "web/dir/index.html").
// Not in route_table(): the catch-all is not an OpenAPI path. Label "/{asset}".
const route& static_file_route();
std::optional<std::string> static_asset_path(std::string_view path);

// The Allow header of a route: its methods, HEAD after GET ("GET, HEAD, POST").
std::string allowed_methods(const route& r);

}  // namespace shearfoil::server
