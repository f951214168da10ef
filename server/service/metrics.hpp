// Counters and histograms of the service, rendered as Prometheus text
// (exposition format 0.0.4) by GET /metrics:
//   shearfoil_jobs{status}                   gauge, from the database at scrape time
//   shearfoil_queue_depth                    gauge, queued jobs
//   shearfoil_jobs_finished_total{outcome}   counter, by this process
//   shearfoil_solve_seconds                  histogram of solver wall time
//   shearfoil_http_requests_total{route,method,code}
//   shearfoil_http_request_seconds           histogram of request handling time
//   shearfoil_workers_busy                   gauge
//   shearfoil_processes{role}                gauge, processes with a heartbeat in the
//                                            last 15 s (api, api+worker, worker)
//   shearfoil_process_heartbeat_age_seconds{process,role,host}  gauge, per process
//   shearfoil_process_workers{process}, shearfoil_process_workers_busy{process}
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <map>
#include <mutex>
#include <shared_mutex>
#include <string>
#include <tuple>

#include "service/job_store.hpp"

namespace shearfoil::server {

class histogram {
 public:
  static constexpr std::array<double, 14> bounds = {0.0005, 0.001, 0.0025, 0.005, 0.01, 0.025, 0.05,
                                                     0.1,    0.25,  0.5,    1,     2.5,   5,     10};
  void observe(double seconds);
  // Appends the _bucket, _sum and _count lines of metric `name`.
  void render(std::string& out, const std::string& name) const;

 private:
  mutable std::mutex mutex_;
  std::array<std::uint64_t, bounds.size() + 1> counts_{};
  double sum_ = 0;
};

class metrics {
 public:
  void observe_http(const std::string& route, const std::string& method, int code, double seconds);
  void observe_solve(const std::string& outcome, double seconds);
  void set_workers_busy(int n) { workers_busy_ = n; }
  void add_workers_busy(int delta) { workers_busy_ += delta; }

  // The store whose heartbeat rows render() lists (none: no process lines).
  void watch_processes(job_store* store) { processes_ = store; }
  static constexpr std::int64_t process_stale_ms = 15000;

  // Held (shared) by a worker from the store write that finishes a job until
  // its observe_solve(): render() waits (at most 50 ms) for such writes in
  // flight, so that a job a client has seen finished is counted in a
  // /metrics read after that.
  std::shared_lock<std::shared_timed_mutex> finishing() const { return std::shared_lock(finishing_); }

  std::string render(const std::map<job_status, std::int64_t>& counts) const;

 private:
  mutable std::mutex mutex_;
  std::map<std::tuple<std::string, std::string, int>, std::uint64_t> http_;
  std::map<std::string, std::uint64_t> finished_;
  histogram http_seconds_, solve_seconds_;
  std::atomic<int> workers_busy_{0};
  job_store* processes_ = nullptr;
  mutable std::shared_timed_mutex finishing_;
};

}  // namespace shearfoil::server
