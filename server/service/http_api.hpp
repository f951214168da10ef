// The HTTP API of the service, installed on a cpp-httplib server: jobs and
// their results, Cp, sweep tables and plots, stored wind fields
// (schema/openapi.yaml documents every route; http_routes.hpp holds the
// route table).
//
// Routing is done here rather than by httplib's per-method tables, so that a
// known path with the wrong method answers 405 with an Allow header and an
// unknown path 404, both as problem+json. Order of checks for each request:
// route (404) -> method (405) -> bearer token on mutating methods (401) ->
// draining (503 on POST) -> the handler. A job's POST body is JSON whatever
// its Content-Type says (multipart/form-data excepted: 415); a wind field's is
// JSON or CSV by its Content-Type (anything else 415). Body limits: max_body
// for jobs, max_windfield_body (16 MiB) for wind fields, checked against
// Content-Length before reading and while reading (413). Store failures become
// 503 (busy, with Retry-After) or 507 (disk full); any other exception a 500;
// nothing escapes.
#pragma once

#include <httplib.h>

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <string>

#include "service/config.hpp"
#include "service/job_store.hpp"
#include "service/metrics.hpp"
#include "service/workers.hpp"

namespace shearfoil::server {

// Lets GET /v1/jobs/{id}?wait=S block until the job finishes (long poll)
// instead of the client polling; workers call notify() on every finish. A
// waiting request holds a handler thread, so at most `limit` wait at once
// (a quarter of the handler threads by default); beyond it wait() returns at
// once and the request answers with the job's current status.
class job_waiters {
 public:
  void set_limit(int limit) { limit_ = limit < 1 ? 1 : limit; }
  int waiting() const { return active_.load(); }
  void notify(std::int64_t id);
  // Waits until notify(id) or the deadline; `done` is checked first, under the
  // registration, so a finish between the check and the wait is not missed.
  template <class Done>
  void wait(std::int64_t id, std::chrono::steady_clock::time_point deadline, Done&& done);

 private:
  struct waiter {
    std::condition_variable cv;
    bool fired = false;
    int users = 0;
  };
  std::mutex mutex_;
  std::map<std::int64_t, std::shared_ptr<waiter>> waiting_;
  std::atomic<int> active_{0};
  int limit_ = 16;
};

struct api_context {
  const service_config& config;
  job_store& store;
  worker_pool* workers;  // null when the server runs without workers
  metrics& stats;
  std::atomic<bool>& draining;
  job_waiters& waiters;
};

// Registers every route, the error and exception handlers and the access log.
void install_api(httplib::Server& server, api_context ctx);

// Route template of a request path, for metrics and logs ("/v1/jobs/{id}").
std::string route_label(const std::string& path);

// Opaque pagination cursors (base64url of the last id seen).
std::string encode_cursor(std::int64_t before_id);
std::optional<std::int64_t> decode_cursor(const std::string& cursor);

template <class Done>
void job_waiters::wait(std::int64_t id, std::chrono::steady_clock::time_point deadline, Done&& done) {
  if (active_.fetch_add(1) >= limit_) {  // too many waiting: answer now
    active_.fetch_sub(1);
    return;
  }
  struct leave {
    std::atomic<int>& n;
    ~leave() { n.fetch_sub(1); }
  } on_exit{active_};
  std::shared_ptr<waiter> w;
  {
    std::lock_guard lock(mutex_);
    auto& slot = waiting_[id];
    if (!slot) slot = std::make_shared<waiter>();
    w = slot;
    ++w->users;
  }
  if (!done()) {
    std::unique_lock lock(mutex_);
    w->cv.wait_until(lock, deadline, [&] { return w->fired; });
  }
  std::lock_guard lock(mutex_);
  if (--w->users == 0) {
    auto it = waiting_.find(id);
    if (it != waiting_.end() && it->second == w) waiting_.erase(it);
  }
}

}  // namespace shearfoil::server
