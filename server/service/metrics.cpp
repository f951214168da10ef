// Prometheus text rendering of the service's metrics (see metrics.hpp).
#include "service/metrics.hpp"

#include <chrono>
#include <cstdio>

namespace shearfoil::server {

namespace {

std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

// Label values are escaped as the exposition format asks: \ " and newline.
std::string label(const std::string& v) {
  std::string out;
  for (char c : v) {
    if (c == '\\') out += "\\\\";
    else if (c == '"') out += "\\\"";
    else if (c == '\n') out += "\\n";
    else out += c;
  }
  return out;
}

}  // namespace

void histogram::observe(double seconds) {
  std::size_t i = 0;
  while (i < bounds.size() && seconds > bounds[i]) ++i;
  std::lock_guard lock(mutex_);
  ++counts_[i];
  sum_ += seconds;
}

void histogram::render(std::string& out, const std::string& name) const {
  std::lock_guard lock(mutex_);
  std::uint64_t cumulative = 0;
  for (std::size_t i = 0; i < bounds.size(); ++i) {
    cumulative += counts_[i];
    out += name + "_bucket{le=\"" + number(bounds[i]) + "\"} " + std::to_string(cumulative) + "\n";
  }
  cumulative += counts_[bounds.size()];
  out += name + "_bucket{le=\"+Inf\"} " + std::to_string(cumulative) + "\n";
  out += name + "_sum " + number(sum_) + "\n";
  out += name + "_count " + std::to_string(cumulative) + "\n";
}

void metrics::observe_http(const std::string& route, const std::string& method, int code, double seconds) {
  {
    std::lock_guard lock(mutex_);
    ++http_[{route, method, code}];
  }
  http_seconds_.observe(seconds);
}

void metrics::observe_solve(const std::string& outcome, double seconds) {
  {
    std::lock_guard lock(mutex_);
    ++finished_[outcome];
  }
  solve_seconds_.observe(seconds);
}

std::string metrics::render(const std::map<job_status, std::int64_t>& counts) const {
  {
    // Let the job outcomes being written right now be counted (finishing()).
    std::unique_lock settle(finishing_, std::defer_lock);
    (void)settle.try_lock_for(std::chrono::milliseconds(50));
  }
  std::string out;
  out += "# HELP shearfoil_jobs Jobs in the database by status.\n# TYPE shearfoil_jobs gauge\n";
  std::int64_t queued = 0;
  for (auto& [status, n] : counts) {
    out += std::string("shearfoil_jobs{status=\"") + to_string(status) + "\"} " + std::to_string(n) + "\n";
    if (status == job_status::queued) queued = n;
  }
  out += "# HELP shearfoil_queue_depth Jobs waiting for a worker.\n# TYPE shearfoil_queue_depth gauge\n";
  out += "shearfoil_queue_depth " + std::to_string(queued) + "\n";
  out += "# HELP shearfoil_workers_busy Workers running a solve now.\n# TYPE shearfoil_workers_busy gauge\n";
  out += "shearfoil_workers_busy " + std::to_string(workers_busy_.load()) + "\n";
  if (processes_) {
    try {
      const auto list = processes_->processes(process_stale_ms);
      const auto now = processes_->now_ms();
      std::map<std::string, int> by_role = {{"api", 0}, {"api+worker", 0}, {"worker", 0}};
      for (auto& p : list) ++by_role[p.role];
      out += "# HELP shearfoil_processes Processes using the job store, heartbeat seen in the last 15 s.\n"
             "# TYPE shearfoil_processes gauge\n";
      for (auto& [role, n] : by_role) out += "shearfoil_processes{role=\"" + label(role) + "\"} " + std::to_string(n) + "\n";
      out += "# HELP shearfoil_process_heartbeat_age_seconds Time since each live process's last heartbeat.\n"
             "# TYPE shearfoil_process_heartbeat_age_seconds gauge\n";
      for (auto& p : list)
        out += "shearfoil_process_heartbeat_age_seconds{process=\"" + label(p.id) + "\",role=\"" + label(p.role) +
               "\",host=\"" + label(p.host) + "\"} " + number(static_cast<double>(now - p.seen_ms) / 1000.0) + "\n";
      out += "# HELP shearfoil_process_workers Solver threads of each live process.\n"
             "# TYPE shearfoil_process_workers gauge\n";
      for (auto& p : list)
        out += "shearfoil_process_workers{process=\"" + label(p.id) + "\"} " + std::to_string(p.workers) + "\n";
      out += "# HELP shearfoil_process_workers_busy Solver threads of each live process running a job.\n"
             "# TYPE shearfoil_process_workers_busy gauge\n";
      for (auto& p : list)
        out += "shearfoil_process_workers_busy{process=\"" + label(p.id) + "\"} " + std::to_string(p.busy) + "\n";
    } catch (const std::exception&) {
      // The database is away: the process lines are simply absent.
    }
  }
  {
    std::lock_guard lock(mutex_);
    out += "# HELP shearfoil_jobs_finished_total Jobs finished by this process, by outcome.\n"
           "# TYPE shearfoil_jobs_finished_total counter\n";
    for (auto& [outcome, n] : finished_)
      out += "shearfoil_jobs_finished_total{outcome=\"" + label(outcome) + "\"} " + std::to_string(n) + "\n";
    out += "# HELP shearfoil_http_requests_total HTTP requests by route, method and status code.\n"
           "# TYPE shearfoil_http_requests_total counter\n";
    for (auto& [key, n] : http_) {
      auto& [route, method, code] = key;
      out += "shearfoil_http_requests_total{route=\"" + label(route) + "\",method=\"" + label(method) +
             "\",code=\"" + std::to_string(code) + "\"} " + std::to_string(n) + "\n";
    }
  }
  out += "# HELP shearfoil_solve_seconds Wall time of each solve.\n# TYPE shearfoil_solve_seconds histogram\n";
  solve_seconds_.render(out, "shearfoil_solve_seconds");
  out += "# HELP shearfoil_http_request_seconds Time to handle each HTTP request.\n"
         "# TYPE shearfoil_http_request_seconds histogram\n";
  http_seconds_.render(out, "shearfoil_http_request_seconds");
  return out;
}

}  // namespace shearfoil::server
