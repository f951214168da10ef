// Configuration of `shearfoil serve`: command-line flags, each with a matching
// environment variable (the flag wins), and their defaults.
//
//   --port N         SHEARFOIL_PORT         8080 (0 picks a free port)
//   --bind ADDR      SHEARFOIL_BIND         127.0.0.1 (the container uses 0.0.0.0)
//   --db PATH|URI    SHEARFOIL_DB           ./shearfoil.db; a SQLite file, or a
//                                           postgresql:// URI (libpq's syntax)
//   --workers N      SHEARFOIL_WORKERS      2; solver threads, 0..2 (else an error; 0: none,
//                                           an API-only server on PostgreSQL)
//   --db-pool N      SHEARFOIL_DB_POOL      8; PostgreSQL connections at most
//   --lease SECONDS  SHEARFOIL_LEASE        30; how long a claimed job stays with a
//                                           worker that stops renewing it
//   --max-body BYTES SHEARFOIL_MAX_BODY     1048576
//   --api-token T    SHEARFOIL_API_TOKEN    none; when set, mutating requests need
//                                           "Authorization: Bearer T"
//   --grace SECONDS  SHEARFOIL_GRACE        8; how long SIGTERM waits for running jobs
//   --http-threads N SHEARFOIL_HTTP_THREADS 64; requests handled at once
//   --request-timeout S           SHEARFOIL_REQUEST_TIMEOUT           20; a whole request must arrive within
//   --max-client-connections N    SHEARFOIL_MAX_CLIENT_CONNECTIONS    64; open connections per client address
//   --max-connections N           SHEARFOIL_MAX_CONNECTIONS           512; open connections in all
//   --job-time-limit S            SHEARFOIL_JOB_TIME_LIMIT            300; wall time of one run of a job
//   --max-job-cost C              SHEARFOIL_MAX_JOB_COST              see cost_model.hpp
//   --max-batch-cost C            SHEARFOIL_MAX_BATCH_COST            see cost_model.hpp
//   --public-name N[,N...]        SHEARFOIL_PUBLIC_NAMES              none; host names besides the bound address
//   --protect-reads               SHEARFOIL_PROTECT_READS=1           reads need the token too
//   --windfield-quota-mb MB       SHEARFOIL_WINDFIELD_QUOTA_MB        1024; stored wind fields in all (0: none)
//   --db-lock-timeout S           SHEARFOIL_DB_LOCK_TIMEOUT           1; SQLite write-lock wait, then 503
//   log level: SPDLOG_LEVEL (trace, debug, info, warn, error, critical, off)
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace shearfoil::server {

struct service_config {
  std::string bind = "127.0.0.1";
  int port = 8080;
  std::string db_path = "./shearfoil.db";
  int workers = 2;  // 0 only from code (tests that want a queue nobody drains)
  std::size_t max_body = 1 << 20;
  std::string api_token;  // empty: no authentication
  double grace_seconds = 8.0;
  int http_threads = 64;
  double request_timeout_seconds = 20.0;  // connections.hpp
  int max_client_connections = 64;
  int max_connections = 512;
  double job_time_limit_seconds = 300.0;  // a run past it fails (attempts count it)
  double max_job_cost = 0.0;              // 0: cost_model's default
  double max_batch_cost = 0.0;            // 0: cost_model's default
  std::vector<std::string> public_names;  // browser_guard.hpp
  bool protect_reads = false;             // GET needs the token too (when one is set)
  double windfield_quota_mb = 1024.0;     // total size of stored wind-field documents (MB = 10^6 bytes); 0: none
  int db_pool = 8;
  double lease_seconds = 30.0;
  // `shearfoil worker`: solver threads and their supervisor only, no HTTP port.
  bool http = true;
  // Not flags: tuning that tests may change.
  int keep_alive_seconds = 2;
  int max_batch = 1000;
  std::size_t max_windfield_body = 16u << 20;  // POST /v1/windfields: 16 MiB (a 250000-node grid is ~10 MB of JSON)
  int max_attempts = 3;
  int busy_timeout_ms = 1000;  // SQLite: the longest wait for the write lock (--db-lock-timeout), then 503
  std::optional<std::int64_t> max_db_pages;  // SQLite PRAGMA max_page_count: a database that fills up, for tests
  double progress_interval_seconds = 0.2;
};

inline constexpr int max_workers = 2;  // never more than 2 cores of solver work

struct config_result {
  std::optional<service_config> config;  // set on success
  std::vector<std::string> warnings;     // e.g. a worker count that was capped
  std::string error;                     // set on failure: one line for the user
  bool help = false;                     // --help was asked for
};

// Parses the arguments after "serve" (or after "worker", with `worker`
// true: the HTTP flags are then refused). `getenv` is injectable for tests.
config_result parse_config(int argc, const char* const* argv,
                           const std::function<const char*(const char*)>& getenv, bool worker = false);

// The --help text of serve (or worker).
std::string config_usage(bool worker = false);

}  // namespace shearfoil::server
