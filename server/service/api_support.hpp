// Helpers the HTTP route handlers share: query and body parsing that answers
// 400 by itself, the 422 of a failed validation, and the job representation
//   job     {id, kind, status, priority, attempts, created_at, updated_at, started_at?,
//            finished_at?, cancel_requested, progress?{iteration, residual, max_iterations?} |
//            {done, total, unit}, error?, name?, summary?{cl, cd, cm_le, cm_c4, converged,
//            iterations} | {kind, rows, failed_rows, converged}, solve_ms?, links, case? (single GET)}
// with its links, shared by the job, result and sweep routes.
#pragma once

#include <httplib.h>

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "contract/case_json.hpp"
#include "service/http_routes.hpp"
#include "service/job_store.hpp"

namespace shearfoil::server {

// A whole decimal integer, or nullopt (empty text, sign only, trailing junk).
std::optional<long long> to_integer(std::string_view text);

void send_json(httplib::Response& res, int status, const nlohmann::json& j);

// 400 invalid-parameter: detail "PARAM MESSAGE", one error {parameter, message}.
void bad_parameter(httplib::Response& res, const char* param, const std::string& message);

// Parses the body as JSON (nesting at most 64 deep), answering 400 when it is not.
std::optional<nlohmann::json> parse_body(const httplib::Request& req, httplib::Response& res);

// 422 validation-error listing every field error; `what` names the document
// ("the case", "the batch", "the wind field").
void validation_problem(httplib::Response& res, const std::vector<contract::field_error>& errors, const std::string& what,
                        const char* title = "Invalid case");

// ?format=csv|json, or Accept: text/csv; false (with a 400) when invalid.
bool wants_csv(const httplib::Request& req, httplib::Response& res, bool& csv);

// A sweep is a polar or a flight; a job stored before kinds existed is a single case.
bool is_sweep_kind(std::string_view kind);
std::string kind_of(const job_record& r);  // "single" for an empty kind

nlohmann::json links_for(std::int64_t id, std::string_view kind);
// One line naming a case for job lists: "NACA 2412 · uniform · α 4°",
// "NACA 0012 · linear shear · α -2 to 2°" for a polar, "... · flight" for a
// flight sweep. Empty for a document that is not an object.
std::string describe_case(const nlohmann::json& c);

// The job resource; every form carries "description" (describe_case of the
// stored case), the full case only `with_case`.
nlohmann::json job_json(const job_record& r, bool with_case);

// The job id of a /v1/jobs/{id} route, or nullopt after answering 404.
std::optional<std::int64_t> job_id(const route_call& call);
void job_not_found(httplib::Response& res, std::int64_t id);

// The stored result text of a succeeded job (or of a canceled one that kept
// rows), or nullopt after answering 404 (no such job) or 409 (no result).
std::optional<std::string> finished_result(const api_context& c, httplib::Response& res, std::int64_t id);

}  // namespace shearfoil::server
