// Problem details documents (see problem.hpp).
#include "service/problem.hpp"

namespace shearfoil::server {

const char* status_title(int status) {
  switch (status) {
    case 400: return "Bad Request";
    case 401: return "Unauthorized";
    case 403: return "Forbidden";
    case 404: return "Not Found";
    case 405: return "Method Not Allowed";
    case 406: return "Not Acceptable";
    case 408: return "Request Timeout";
    case 409: return "Conflict";
    case 411: return "Length Required";
    case 413: return "Content Too Large";
    case 414: return "URI Too Long";
    case 415: return "Unsupported Media Type";
    case 416: return "Range Not Satisfiable";
    case 422: return "Unprocessable Content";
    case 429: return "Too Many Requests";
    case 431: return "Request Header Fields Too Large";
    case 500: return "Internal Server Error";
    case 501: return "Not Implemented";
    case 503: return "Service Unavailable";
    case 507: return "Insufficient Storage";
    default: return status >= 500 ? "Server Error" : "Client Error";
  }
}

nlohmann::json problem_json(const problem& p) {
  nlohmann::json j = {
      {"type", "urn:shearfoil:problem:" + (p.slug.empty() ? std::string("error") : p.slug)},
      {"title", p.title.empty() ? std::string(status_title(p.status)) : p.title},
      {"status", p.status},
      {"detail", p.detail},
  };
  if (p.extensions.is_object())
    for (auto& [k, v] : p.extensions.items()) j[k] = v;
  return j;
}

void write_problem(httplib::Response& res, const problem& p) {
  res.status = p.status;
  res.set_content(problem_json(p).dump(-1, ' ', false, nlohmann::json::error_handler_t::replace),
                  "application/problem+json");
}

}  // namespace shearfoil::server
