// The job routes: submit one case (POST /v1/jobs) or a batch (POST
// /v1/jobs:batch), list jobs (GET /v1/jobs, cursor pages), read one (GET
// /v1/jobs/{id}, with ?wait= long polling), cancel (POST .../cancel) and
// delete (DELETE /v1/jobs/{id}). Submission parses and checks every case
// before the store sees any, honours Idempotency-Key, and hands the parsed
// case to the workers so they need not parse it again. Representations:
//   job      see api_support.hpp
//   created  {id, status, links}
#include <chrono>
#include <cstdio>
#include <cstring>
#include <map>
#include <span>
#include <strings.h>

#include "contract/cost_model.hpp"
#include "service/api_support.hpp"
#include "service/connections.hpp"
#include "service/http_routes.hpp"
#include "service/problem.hpp"
#include "service/stored_wind_fields.hpp"

namespace shearfoil::server {

using contract::field_error;
using contract::parse_case;
using contract::parsed_case;
using contract::wind_field_resolver;
using httplib::Request;
using httplib::Response;

namespace {

using steady = std::chrono::steady_clock;

constexpr int max_priority = 100;

// ---------------------------------------------------------------- submit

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

// The queue priority is the case's own "priority" member (schema: integer
// -100..100, ignored by the solver); ?priority= overrides it, and is written
// into the case so that the stored case says what was used.
void apply_query_priority(nlohmann::json& doc, const std::optional<int>& priority) {
  if (priority && doc.is_object()) doc["priority"] = *priority;
}

int priority_of(const nlohmann::json& normalized) {
  auto it = normalized.find("priority");
  return it != normalized.end() && it->is_number_integer() ? it->get<int>() : 0;
}

// Who is submitting, for the fair queue (new_job::client): the bearer token
// the request carried (a short digest of it: the database does not need the
// secret), else the client's address. Behind one shared --api-token every
// holder of it is one client.
std::string client_of(const httplib::Request& req) {
  const std::string header = req.get_header_value("Authorization");
  if (header.size() > 7 && strncasecmp(header.c_str(), "bearer ", 7) == 0)
    return "token:" + request_digest(std::string_view(header).substr(7)).substr(0, 8);
  return "addr:" + req.remote_addr;
}

new_job job_of(const parsed_case& parsed) {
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
  wind_field_resolver get() {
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
std::size_t remembered_size(const new_job& job, std::size_t field_bytes) {
  return job.case_json.size() + field_bytes / 8;
}

// Parsed cases kept in memory (roughly, bytes) while a batch is validated;
// beyond this (cases on large wind fields hold their grids) the rest are
// parsed again by the worker from the database.
constexpr std::size_t max_kept_parsed_bytes = 32u << 20;

bool query_priority(const Request& req, Response& res, std::optional<int>& priority) {
  if (!req.has_param("priority")) return true;
  auto v = to_integer(req.get_param_value("priority"));
  if (!v || *v < -max_priority || *v > max_priority) {
    bad_parameter(res, "priority", "must be an integer -100..100");
    return false;
  }
  priority = static_cast<int>(*v);
  return true;
}

// Reads the Idempotency-Key header; false (with a 400) when it is malformed.
bool idempotency_key(const Request& req, Response& res, std::optional<std::string>& key) {
  if (!req.has_header("Idempotency-Key") && !request_had_empty_header("idempotency-key")) return true;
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

nlohmann::json created_json(std::int64_t id, job_status status, std::string_view kind) {
  return {{"id", std::to_string(id)}, {"status", to_string(status)}, {"links", links_for(id, kind)}};
}

// `jobs` are the submitted jobs in request order (their kinds label new
// jobs; a replay reads status and kind from the store).
void respond_submitted(const api_context& c, Response& res, const submit_outcome& out,
                       std::span<const new_job> jobs, bool batch) {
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
  else if (c.workers) c.workers->notify();
  auto created = [&](std::size_t i) {
    const auto id = out.ids.at(i);
    if (!replay) return created_json(id, job_status::queued, i < jobs.size() ? jobs[i].kind : std::string());
    auto r = c.store.get(id);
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

// The per-job cost budget (--max-job-cost; contract/cost_model.hpp).
double job_budget(const api_context& c) {
  return c.config.max_job_cost > 0 ? c.config.max_job_cost : contract::default_max_job_cost;
}

// What every submission reads before its case: the JSON body, the ?priority=
// query and the Idempotency-Key header; nullopt when one of them was already
// answered with a problem.
struct submission {
  nlohmann::json doc;
  std::optional<int> priority;
  std::optional<std::string> key;
};
std::optional<submission> read_submission(const httplib::Request& req, httplib::Response& res) {
  auto doc = parse_body(req, res);
  if (!doc) return std::nullopt;
  submission out{std::move(*doc), std::nullopt, std::nullopt};
  if (!query_priority(req, res, out.priority) || !idempotency_key(req, res, out.key)) return std::nullopt;
  return out;
}

void submit_one(const route_call& call) {
  const auto& [c, req, res, _] = call;
  auto sub = read_submission(req, res);
  if (!sub) return;
  auto& [doc_value, priority, key] = *sub;
  nlohmann::json* doc = &doc_value;
  apply_query_priority(*doc, priority);
  const std::string digest = request_digest("job\n" + doc->dump());

  request_resolver fields{c.store};
  parsed_case parsed = parse_case(*doc, fields.get());
  if (!parsed.errors.empty() || !parsed.value) {
    auto errors = parsed.errors;
    if (errors.empty()) errors.push_back({"", "invalid case"});
    validation_problem(res, errors, "the case");
    return;
  }
  if (auto over = contract::over_budget(parsed, contract::estimate_cost(parsed), job_budget(c)); !over.empty()) {
    validation_problem(res, over, "the case");
    return;
  }
  new_job job = job_of(parsed);
  job.client = client_of(req);
  std::optional<idempotency> idem;
  if (key) idem = idempotency{*key, digest};
  auto out = c.store.submit(std::span<const new_job>(&job, 1), idem);
  if (out.outcome == submit_outcome::created && c.workers)
    c.workers->remember(out.ids.at(0), std::move(parsed), remembered_size(job, fields.bytes));
  respond_submitted(c, res, out, std::span<const new_job>(&job, 1), false);
}

void submit_batch(const route_call& call) {
  const auto& [c, req, res, _] = call;
  auto sub = read_submission(req, res);
  if (!sub) return;
  auto& [doc_value, priority, key] = *sub;
  nlohmann::json* doc = &doc_value;
  if (doc->is_array())
    for (auto& item : *doc) apply_query_priority(item, priority);
  const std::string digest = request_digest("batch\n" + doc->dump());

  std::vector<field_error> errors;
  if (!doc->is_array() || doc->empty() || static_cast<int>(doc->size()) > c.config.max_batch) {
    errors.push_back({"", "must be an array of 1.." + std::to_string(c.config.max_batch) + " cases"});
    validation_problem(res, errors, "the batch");
    return;
  }
  std::vector<new_job> jobs;
  std::vector<std::optional<parsed_case>> parsed_all;
  std::vector<std::size_t> costs;
  std::size_t kept = 0;
  double total_cost = 0.0;
  jobs.reserve(doc->size());
  request_resolver fields{c.store};
  for (std::size_t i = 0; i < doc->size(); ++i) {
    // Appended, not "/" + std::to_string(i): GCC 12 reports a false
    // -Wrestrict for operator+(const char*, std::string&&) (GCC bug 105329).
    std::string prefix = "/";
    prefix += std::to_string(i);
    fields.bytes = 0;
    parsed_case parsed = parse_case((*doc)[i], fields.get());
    for (auto& e : parsed.errors) errors.push_back({prefix + e.pointer, e.message});
    if (parsed.errors.empty() && !parsed.value) errors.push_back({prefix, "invalid case"});
    if (parsed.value) {
      const contract::cost_estimate cost = contract::estimate_cost(parsed);
      total_cost += cost.seconds;
      for (auto& e : contract::over_budget(parsed, cost, job_budget(c), prefix)) errors.push_back(std::move(e));
    }
    if (errors.size() > 1000) break;  // enough to report (the first 100 are listed)
    if (errors.empty()) {
      jobs.push_back(job_of(parsed));
      jobs.back().client = client_of(req);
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
  const double batch_budget =
      c.config.max_batch_cost > 0 ? c.config.max_batch_cost : contract::default_max_batch_cost;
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
  auto out = c.store.submit(jobs, idem);
  if (out.outcome == submit_outcome::created && c.workers)
    for (std::size_t i = 0; i < out.ids.size() && i < parsed_all.size(); ++i)
      if (parsed_all[i]) c.workers->remember(out.ids[i], std::move(*parsed_all[i]), costs[i]);
  respond_submitted(c, res, out, jobs, true);
}

// ---------------------------------------------------------------- read

void list_jobs(const route_call& call) {
  const auto& [c, req, res, _] = call;
  std::optional<job_status> status;
  if (req.has_param("status") && !req.get_param_value("status").empty()) {
    status = parse_job_status(req.get_param_value("status"));
    if (!status) return bad_parameter(res, "status", "must be one of queued, running, succeeded, failed, canceled");
  }
  int limit = 50;
  if (req.has_param("limit")) {
    auto v = to_integer(req.get_param_value("limit"));
    if (!v || *v < 1 || *v > 200) return bad_parameter(res, "limit", "must be an integer 1..200");
    limit = static_cast<int>(*v);
  }
  std::optional<std::int64_t> before;
  if (req.has_param("cursor") && !req.get_param_value("cursor").empty()) {
    before = decode_cursor(req.get_param_value("cursor"));
    if (!before) return bad_parameter(res, "cursor", "is not a cursor this server issued");
  }
  auto page = c.store.list(status, limit, before);
  nlohmann::json jobs = nlohmann::json::array();
  for (auto& r : page.jobs) {
    // The page is read without the cases; each listed job's description
    // needs its own (one primary-key read per listed job).
    if (r.case_json.empty())
      if (auto full = c.store.get(r.id, true)) r.case_json = std::move(full->case_json);
    jobs.push_back(job_json(r, false));
  }
  nlohmann::json body = {{"jobs", std::move(jobs)}};
  if (page.next_before) body["next_cursor"] = encode_cursor(*page.next_before);
  send_json(res, 200, body);
}

void get_job(const route_call& call) {
  const auto& [c, req, res, _] = call;
  auto id = job_id(call);
  if (!id) return;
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
  auto record = c.store.get(*id, true);
  if (record && wait > 0 && !is_terminal(record->status)) {
    const auto deadline = steady::now() + std::chrono::duration_cast<steady::duration>(
                                              std::chrono::duration<double>(wait));
    c.waiters.wait(*id, deadline, [&] {
      auto r = c.store.get(*id);
      return !r || is_terminal(r->status);
    });
    record = c.store.get(*id, true);
  }
  if (!record) return job_not_found(res, *id);
  if (!is_terminal(record->status)) res.set_header("Retry-After", "1");
  send_json(res, 200, job_json(*record, true));
}

// ---------------------------------------------------------------- change

void cancel_job(const route_call& call) {
  const auto& [c, req, res, _] = call;
  auto id = job_id(call);
  if (!id) return;
  auto outcome = c.store.cancel(*id);
  if (outcome == cancel_outcome::not_found) return job_not_found(res, *id);
  if (outcome == cancel_outcome::requested && c.workers) c.workers->request_cancel(*id);
  if (outcome == cancel_outcome::canceled) {
    c.waiters.notify(*id);
    if (c.workers) c.workers->forget(*id);
  }
  auto record = c.store.get(*id);
  if (!record) return job_not_found(res, *id);
  if (outcome == cancel_outcome::finished) {
    write_problem(res, {409, "job-finished", "Job already finished",
                        "job " + std::to_string(*id) + " is " + to_string(record->status) + " and cannot be canceled",
                        {{"job_status", to_string(record->status)}}});
    return;
  }
  if (!is_terminal(record->status)) res.set_header("Retry-After", "1");
  send_json(res, outcome == cancel_outcome::requested ? 202 : 200, job_json(*record, false));
}

void delete_job(const route_call& call) {
  const auto& [c, req, res, _] = call;
  auto id = job_id(call);
  if (!id) return;
  job_status status = job_status::queued;
  auto outcome = c.store.remove(*id, &status);
  if (outcome == remove_outcome::not_found) return job_not_found(res, *id);
  if (outcome == remove_outcome::not_finished) {
    res.set_header("Retry-After", "1");
    write_problem(res, {409, "job-not-finished", "Job not finished",
                        "job " + std::to_string(*id) + " is " + to_string(status) +
                            "; cancel it first, or wait until it finishes",
                        {{"job_status", to_string(status)}}});
    return;
  }
  res.status = 204;
}

const char* const b64 = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789-_";

}  // namespace

std::vector<route> job_routes() {
  return {
      {"/v1/jobs", {{"GET", list_jobs}, {"POST", submit_one}}},
      {"/v1/jobs:batch", {{"POST", submit_batch}}},
      {"/v1/jobs/{id}", {{"GET", get_job}, {"DELETE", delete_job}}},
      {"/v1/jobs/{id}/cancel", {{"POST", cancel_job}}},
  };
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

}  // namespace shearfoil::server
