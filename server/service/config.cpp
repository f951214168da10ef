// Flag and environment parsing for `shearfoil serve` (see config.hpp).
#include "service/config.hpp"

#include "service/browser_guard.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <string_view>

namespace shearfoil::server {

namespace {

struct option_spec {
  const char* flag;
  const char* env;
};

bool parse_int(std::string_view text, long long& out) {
  auto [p, ec] = std::from_chars(text.data(), text.data() + text.size(), out);
  return ec == std::errc() && p == text.data() + text.size() && !text.empty();
}

bool parse_double(const std::string& text, double& out) {
  try {
    std::size_t used = 0;
    out = std::stod(text, &used);
    return used == text.size() && std::isfinite(out);
  } catch (...) {
    return false;
  }
}

}  // namespace

std::string config_usage(bool worker) {
  if (worker)
    return "usage: shearfoil worker --db URI [options]\n"
           "  runs solver threads that claim jobs from a PostgreSQL job store shared with\n"
           "  'shearfoil serve' processes; no HTTP port (liveness: its heartbeat row,\n"
           "  shown in /metrics of every API server)\n"
           "  --db URI          postgresql://user@host:port/dbname (SHEARFOIL_DB)\n"
           "  --workers N       solver threads, 1 or 2 (SHEARFOIL_WORKERS, default 2)\n"
           "  --db-pool N       PostgreSQL connections at most (SHEARFOIL_DB_POOL, default 8)\n"
           "  --lease SECONDS   lease of a claimed job, renewed while it runs (SHEARFOIL_LEASE, default 30)\n"
           "  --grace SECONDS   on SIGTERM/SIGINT, how long running jobs may finish\n"
           "                    (SHEARFOIL_GRACE, default 8)\n"
           "  log level from SPDLOG_LEVEL (default info); logs are JSON lines on stderr\n";
  return "usage: shearfoil serve [options]\n"
         "  --port N          listen port (SHEARFOIL_PORT, default 8080; 0 = any free port)\n"
         "  --bind ADDR       listen address (SHEARFOIL_BIND, default 127.0.0.1)\n"
         "  --db PATH|URI     SQLite database file, or a postgresql:// URI shared with other\n"
         "                    serve and worker processes (SHEARFOIL_DB, default ./shearfoil.db)\n"
         "  --workers N       solver threads, 0 to 2 (SHEARFOIL_WORKERS, default 2; 0: API only)\n"
         "  --db-pool N       PostgreSQL connections at most (SHEARFOIL_DB_POOL, default 8)\n"
         "  --lease SECONDS   lease of a claimed job, renewed while it runs (SHEARFOIL_LEASE, default 30)\n"
         "  --max-body BYTES  largest request body (SHEARFOIL_MAX_BODY, default 1048576)\n"
         "  --api-token T     require 'Authorization: Bearer T' on POST and DELETE\n"
         "                    (SHEARFOIL_API_TOKEN, default none)\n"
         "  --grace SECONDS   on SIGTERM/SIGINT, how long running jobs may finish\n"
         "                    (SHEARFOIL_GRACE, default 8)\n"
         "  --http-threads N  requests handled at once (SHEARFOIL_HTTP_THREADS, default 64)\n"
         "  --request-timeout SECONDS  a whole request (head and body) must arrive within\n"
         "                    this time of its first byte, or 408 (SHEARFOIL_REQUEST_TIMEOUT, default 20)\n"
         "  --max-client-connections N  open connections per client address; at the cap a new\n"
         "                    one closes that client's oldest idle one (SHEARFOIL_MAX_CLIENT_CONNECTIONS, default 64)\n"
         "  --max-connections N  open connections in all (SHEARFOIL_MAX_CONNECTIONS, default 512)\n"
         "  --job-time-limit SECONDS  wall time of one run of a job; past it the job fails\n"
         "                    (SHEARFOIL_JOB_TIME_LIMIT, default 300)\n"
         "  --max-job-cost C  largest estimated cost of one job, 422 beyond\n"
         "                    (SHEARFOIL_MAX_JOB_COST, default 600, about seconds of one core)\n"
         "  --max-batch-cost C  largest total estimated cost of one jobs:batch request\n"
         "                    (SHEARFOIL_MAX_BATCH_COST, default 3000)\n"
         "  --public-name N[,N...]  host names clients use besides the bound address; other\n"
         "                    Host headers get 403 (SHEARFOIL_PUBLIC_NAMES, default none)\n"
         "  --protect-reads   with --api-token, GET needs the token too (SHEARFOIL_PROTECT_READS=1)\n"
         "  --windfield-quota-mb MB  largest total size of the stored wind fields; an upload\n"
         "                    beyond it is 507 (SHEARFOIL_WINDFIELD_QUOTA_MB, default 1024; 0: none)\n"
         "  --db-lock-timeout SECONDS  SQLite: how long a write waits for the database's write\n"
         "                    lock before answering 503 + Retry-After (SHEARFOIL_DB_LOCK_TIMEOUT, default 1)\n"
         "  log level from SPDLOG_LEVEL (default info); logs are JSON lines on stderr\n";
}

config_result parse_config(int argc, const char* const* argv,
                           const std::function<const char*(const char*)>& getenv, bool worker) {
  static const option_spec specs[] = {
      {"--port", "SHEARFOIL_PORT"},       {"--bind", "SHEARFOIL_BIND"},
      {"--db", "SHEARFOIL_DB"},           {"--workers", "SHEARFOIL_WORKERS"},
      {"--max-body", "SHEARFOIL_MAX_BODY"}, {"--api-token", "SHEARFOIL_API_TOKEN"},
      {"--grace", "SHEARFOIL_GRACE"},     {"--http-threads", "SHEARFOIL_HTTP_THREADS"},
      {"--request-timeout", "SHEARFOIL_REQUEST_TIMEOUT"},
      {"--max-client-connections", "SHEARFOIL_MAX_CLIENT_CONNECTIONS"},
      {"--max-connections", "SHEARFOIL_MAX_CONNECTIONS"},
      {"--job-time-limit", "SHEARFOIL_JOB_TIME_LIMIT"},
      {"--max-job-cost", "SHEARFOIL_MAX_JOB_COST"},
      {"--max-batch-cost", "SHEARFOIL_MAX_BATCH_COST"},
      {"--public-name", "SHEARFOIL_PUBLIC_NAMES"},
      {"--db-pool", "SHEARFOIL_DB_POOL"}, {"--lease", "SHEARFOIL_LEASE"},
      {"--windfield-quota-mb", "SHEARFOIL_WINDFIELD_QUOTA_MB"},
      {"--db-lock-timeout", "SHEARFOIL_DB_LOCK_TIMEOUT"},
  };
  // What `shearfoil worker` takes (it has no HTTP side).
  auto applies = [worker](std::size_t i) {
    return !worker || i == 2 || i == 3 || i == 6 || i == 11 || i == 15 || i == 16;
  };
  const char* const command = worker ? "worker" : "serve";
  config_result out;
  service_config cfg;

  if (const char* v = getenv ? getenv("SHEARFOIL_PROTECT_READS") : nullptr; v && *v && std::string_view(v) != "0")
    cfg.protect_reads = true;
  // Collect values: environment first, then flags override.
  std::vector<std::optional<std::string>> values(std::size(specs));
  for (std::size_t i = 0; i < std::size(specs); ++i)
    if (const char* v = getenv && applies(i) ? getenv(specs[i].env) : nullptr; v && *v) values[i] = v;

  for (int a = 0; a < argc; ++a) {
    std::string_view arg = argv[a];
    if (arg == "--help" || arg == "-h") {
      out.help = true;
      return out;
    }
    if (arg == "--protect-reads") {  // a switch: takes no value
      cfg.protect_reads = true;
      continue;
    }
    std::string_view name = arg, inline_value;
    bool has_inline = false;
    if (auto eq = arg.find('='); eq != std::string_view::npos && arg.starts_with("--")) {
      name = arg.substr(0, eq);
      inline_value = arg.substr(eq + 1);
      has_inline = true;
    }
    std::size_t i = 0;
    while (i < std::size(specs) && name != specs[i].flag) ++i;
    if (i == std::size(specs) || !applies(i)) {
      out.error = "unknown option '" + std::string(arg) + "' (see shearfoil " + command + " --help)";
      return out;
    }
    if (has_inline) {
      values[i] = std::string(inline_value);
    } else if (a + 1 < argc) {
      values[i] = argv[++a];
    } else {
      out.error = std::string(specs[i].flag) + ": needs a value";
      return out;
    }
  }

  auto where = [&](std::size_t i) { return std::string(specs[i].flag) + "/" + specs[i].env; };
  auto int_value = [&](std::size_t i, long long lo, long long hi, long long& v) {
    if (!values[i]) return true;
    if (!parse_int(*values[i], v) || v < lo || v > hi) {
      out.error = where(i) + ": must be an integer " + std::to_string(lo) + ".." + std::to_string(hi) +
                  ", got '" + *values[i] + "'";
      return false;
    }
    return true;
  };

  long long v = cfg.port;
  if (!int_value(0, 0, 65535, v)) return out;
  cfg.port = static_cast<int>(v);
  if (values[1]) cfg.bind = *values[1];
  if (cfg.bind.empty()) {
    out.error = where(1) + ": must not be empty";
    return out;
  }
  if (values[2]) cfg.db_path = *values[2];
  if (cfg.db_path.empty()) {
    out.error = where(2) + ": must not be empty";
    return out;
  }
  // One rule for the worker count, as --help and the README state it: 1 or 2
  // (the solver may use at most 2 cores); anything else is an error.
  v = cfg.workers;
  if (!int_value(3, worker ? 1 : 0, max_workers, v)) return out;
  cfg.workers = static_cast<int>(v);
  v = static_cast<long long>(cfg.max_body);
  if (!int_value(4, 1024, 1LL << 30, v)) return out;
  cfg.max_body = static_cast<std::size_t>(v);
  if (values[5]) cfg.api_token = *values[5];
  if (values[6]) {
    double g = 0;
    if (!parse_double(*values[6], g) || g < 0 || g > 3600) {
      out.error = where(6) + ": must be a number of seconds 0..3600, got '" + *values[6] + "'";
      return out;
    }
    cfg.grace_seconds = g;
  }
  v = cfg.http_threads;
  if (!int_value(7, 4, 1024, v)) return out;
  cfg.http_threads = static_cast<int>(v);
  auto seconds_value = [&](std::size_t i, double lo, double hi, double& target) {
    if (!values[i]) return true;
    double x = 0;
    if (!parse_double(*values[i], x) || x < lo || x > hi) {
      char range[64];
      std::snprintf(range, sizeof range, "%g..%g", lo, hi);
      out.error = where(i) + ": must be a number " + range + ", got '" + *values[i] + "'";
      return false;
    }
    target = x;
    return true;
  };
  if (!seconds_value(8, 0.5, 3600, cfg.request_timeout_seconds)) return out;
  v = cfg.max_client_connections;
  if (!int_value(9, 1, 100000, v)) return out;
  cfg.max_client_connections = static_cast<int>(v);
  v = cfg.max_connections;
  if (!int_value(10, 1, 100000, v)) return out;
  cfg.max_connections = static_cast<int>(v);
  if (!seconds_value(11, 0.1, 7 * 86400, cfg.job_time_limit_seconds)) return out;
  if (!seconds_value(12, 0.001, 1e12, cfg.max_job_cost)) return out;
  if (!seconds_value(13, 0.001, 1e15, cfg.max_batch_cost)) return out;
  if (values[14]) cfg.public_names = split_names(*values[14]);
  v = cfg.db_pool;
  if (!int_value(15, 1, 256, v)) return out;
  cfg.db_pool = static_cast<int>(v);
  if (values[16]) {
    double l = 0;
    if (!parse_double(*values[16], l) || l < 0.2 || l > 3600) {
      out.error = where(16) + ": must be a number of seconds 0.2..3600, got '" + *values[16] + "'";
      return out;
    }
    cfg.lease_seconds = l;
  }
  if (!seconds_value(17, 0, 1e9, cfg.windfield_quota_mb)) return out;
  if (values[18]) {
    double t = 0;
    if (!seconds_value(18, 0.01, 60, t)) return out;
    cfg.busy_timeout_ms = static_cast<int>(std::lround(t * 1000));
  }
  const bool postgres = cfg.db_path.starts_with("postgresql://") || cfg.db_path.starts_with("postgres://");
  if (worker) {
    cfg.http = false;
    if (!postgres) {
      out.error = where(2) + ": shearfoil worker needs a postgresql:// URI (a SQLite file is served by one "
                  "process: use shearfoil serve), got '" + cfg.db_path + "'";
      return out;
    }
  } else if (cfg.workers == 0 && !postgres) {
    out.error = where(3) + ": 0 needs a postgresql:// --db, where shearfoil worker processes run the jobs "
                "(a SQLite file is served by one process)";
    return out;
  }

  out.config = cfg;
  return out;
}

}  // namespace shearfoil::server
