// The service assembled: job store + workers + HTTP server, with the start-up
// recovery and the graceful shutdown. run_service() drives one from
// the command line; tests start one in-process on an ephemeral port.
//
// Start: take an exclusive lock on the database file (one server per file, so
// that every job found `running` at start-up belongs to a dead process), open
// the store, requeue abandoned jobs, start the workers, bind and listen.
// Shutdown (SIGTERM/SIGINT or shutdown()): from that moment POST answers 503
// and /readyz 503; workers claim nothing new; running jobs may finish until
// 75% of the grace period, are then interrupted and go back to the queue
// (attempt given back); the HTTP server stops last, so clients can read
// results while the service drains.
#pragma once

#include <httplib.h>

#include <atomic>
#include <condition_variable>
#include <mutex>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <thread>

#include "service/config.hpp"
#include "service/connections.hpp"
#include "service/http_api.hpp"
#include "service/job_store.hpp"
#include "service/metrics.hpp"
#include "service/workers.hpp"

namespace shearfoil::server {

// An exclusive advisory lock (flock) on a file, released when destroyed.
class file_lock {
 public:
  // Throws std::runtime_error when another process holds it.
  explicit file_lock(const std::string& path);
  ~file_lock();
  file_lock(const file_lock&) = delete;
  file_lock& operator=(const file_lock&) = delete;

 private:
  int fd_ = -1;
};

// Test seams of a whole service (none are reachable from the command line).
struct service_hooks {
  // Replaces solver::solve in the workers (see worker_options::solve).
  std::function<solver::solve_result(const solver::solve_case&, const solver::solve_control&)> solve;
};

class service_app {
 public:
  static constexpr int heartbeat_interval_ms = 2000;

  explicit service_app(service_config config, service_hooks hooks = {});
  ~service_app();  // shuts down if still running
  service_app(const service_app&) = delete;
  service_app& operator=(const service_app&) = delete;

  // Opens everything and starts listening; returns the bound port (0 for a
  // worker process, config.http false, which listens nowhere). Throws
  // (std::runtime_error or store_error) when the service cannot start.
  int start();
  // The graceful shutdown described above. Returns true when every step ended
  // within the grace period. Safe to call twice.
  bool shutdown();
  // First step of shutdown only (POST -> 503), for tests.
  void begin_draining() { draining_ = true; }

  int port() const { return port_; }
  bool listening() const { return server_ && server_->is_running(); }
  job_store& store() { return *store_; }
  const service_config& config() const { return config_; }
  connection_counts connections() const { return server_ ? server_->counts() : connection_counts{}; }

 private:
  service_config config_;
  service_hooks hooks_;
  // Declaration order is destruction order in reverse: the lock must outlive
  // the store (closing another descriptor of the database file while SQLite
  // holds POSIX locks on it would drop those locks).
  std::unique_ptr<file_lock> lock_;
  std::unique_ptr<job_store> store_;
  metrics metrics_;
  job_waiters waiters_;
  std::unique_ptr<worker_pool> workers_;
  std::unique_ptr<guarded_server> server_;
  std::thread listener_;
  // This process in the store's heartbeat rows (process_heartbeat), renewed
  // every heartbeat_interval_ms by beat() until shutdown.
  void beat();
  std::string identity_;
  std::thread heartbeat_;
  std::mutex beat_mutex_;
  std::condition_variable beat_cv_;
  bool beat_stop_ = false;
  std::atomic<bool> draining_{false};
  bool stopped_ = false;
  int port_ = 0;
};

}  // namespace shearfoil::server
