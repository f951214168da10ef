// What both job store engines share: status names, the clock, the choice of
// engine from the database location (see job_store.hpp).
#include "service/job_store.hpp"

#include <chrono>

#include "service/job_store_engines.hpp"

namespace shearfoil::server {

const char* to_string(job_status status) {
  switch (status) {
    case job_status::queued: return "queued";
    case job_status::running: return "running";
    case job_status::succeeded: return "succeeded";
    case job_status::failed: return "failed";
    case job_status::canceled: return "canceled";
  }
  return "unknown";
}

std::optional<job_status> parse_job_status(std::string_view text) {
  for (auto s : {job_status::queued, job_status::running, job_status::succeeded,
                 job_status::failed, job_status::canceled})
    if (text == to_string(s)) return s;
  return std::nullopt;
}

std::int64_t job_store::now_ms() const {
  if (options_.clock) return options_.clock();
  using namespace std::chrono;
  return duration_cast<milliseconds>(system_clock::now().time_since_epoch()).count();
}

std::string windfield_reference_pattern(std::int64_t id) {
  return "%\"id\":\"wf_" + std::to_string(id) + "\"%";
}

completed_and_claimed job_store::complete_and_claim(std::int64_t id, std::string_view owner,
                                                    const std::string& result_json, const result_summary& summary,
                                                    double solve_ms, bool claim_next, std::int64_t lease_ms) {
  completed_and_claimed out;
  out.completed = complete(id, owner, result_json, summary, solve_ms);
  if (claim_next) out.next = claim(owner, lease_ms);
  return out;
}

std::vector<std::int64_t> fair_tags(
    std::span<const new_job> jobs,
    const std::function<std::vector<std::int64_t>(const std::vector<fair_key>& keys)>& first_tag) {
  std::vector<fair_key> keys;
  std::vector<std::size_t> key_of(jobs.size());
  for (std::size_t i = 0; i < jobs.size(); ++i) {
    std::size_t k = 0;
    while (k < keys.size() && !(keys[k].client == jobs[i].client && keys[k].priority == jobs[i].priority)) ++k;
    if (k == keys.size()) keys.push_back({jobs[i].client, jobs[i].priority});
    key_of[i] = k;
  }
  std::vector<std::int64_t> next = keys.empty() ? std::vector<std::int64_t>{} : first_tag(keys);
  std::vector<std::int64_t> tags(jobs.size());
  for (std::size_t i = 0; i < jobs.size(); ++i) tags[i] = next.at(key_of[i])++;
  return tags;
}

bool is_postgres_location(std::string_view location) {
  return location.starts_with("postgresql://") || location.starts_with("postgres://");
}

std::string redact_location(std::string_view location) {
  std::string out(location);
  if (!is_postgres_location(location)) return out;
  // scheme://user:password@host... -> scheme://user:***@host...
  const auto authority = out.find("://") + 3;
  const auto at = out.find('@', authority);
  const auto slash = out.find('/', authority);
  if (at != std::string::npos && (slash == std::string::npos || at < slash)) {
    const auto colon = out.find(':', authority);
    if (colon != std::string::npos && colon < at) out.replace(colon + 1, at - colon - 1, "***");
  }
  // ...?password=secret&... -> ...?password=***&...
  for (auto p = out.find("password="); p != std::string::npos; p = out.find("password=", p + 1)) {
    const auto value = p + 9;
    const auto end = out.find('&', value);
    out.replace(value, (end == std::string::npos ? out.size() : end) - value, "***");
  }
  return out;
}

std::unique_ptr<job_store> open_job_store(store_options options) {
  if (is_postgres_location(options.path)) return open_postgres_store(std::move(options));
  return open_sqlite_store(std::move(options));
}

}  // namespace shearfoil::server
