// RFC 9457 problem details: every error the service answers is one of these,
// as application/problem+json:
//   {"type": "urn:shearfoil:problem:<slug>", "title": ..., "status": ..., "detail": ...,
//    "errors": [{"pointer": "/panels", "message": "..."}]   (validation errors)
//    ...extension members (e.g. "status_of_job")}
#pragma once

#include <httplib.h>

#include <nlohmann/json.hpp>
#include <string>

namespace shearfoil::server {

struct problem {
  int status = 500;
  std::string slug;    // last part of the type URI, e.g. "validation-error"
  std::string title;   // short, the same for every problem of this type
  std::string detail;  // this occurrence
  nlohmann::json extensions = nlohmann::json::object();  // merged into the document
};

// The standard reason phrase for an HTTP status ("Not Found").
const char* status_title(int status);

nlohmann::json problem_json(const problem& p);
void write_problem(httplib::Response& res, const problem& p);

}  // namespace shearfoil::server
