// Assembly of the service (app.hpp) and the `shearfoil serve` entry point
// (service.hpp): configuration, signals, start-up, drain and exit.
#include "service/service.hpp"

#include <algorithm>
#include <fcntl.h>
#include <malloc.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <future>
#include <random>
#include <stdexcept>

#include "service/app.hpp"
#include "service/logging.hpp"

namespace shearfoil::server {

namespace {

using steady = std::chrono::steady_clock;

steady::duration seconds(double s) {
  return std::chrono::duration_cast<steady::duration>(std::chrono::duration<double>(s));
}

// "host:pid:random": the lease owner of this process's workers.
std::string process_identity() {
  char host[256] = "host";
  gethostname(host, sizeof host - 1);
  std::random_device rd;
  char buf[320];
  std::snprintf(buf, sizeof buf, "%s:%d:%08x", host, static_cast<int>(getpid()), rd());
  return buf;
}

}  // namespace

// ------------------------------------------------------------------ file_lock

file_lock::file_lock(const std::string& path) {
  fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) throw std::runtime_error("cannot open " + path + ": " + std::strerror(errno));
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    int err = errno;
    if (err == EWOULDBLOCK) {
      ::close(fd_);
      fd_ = -1;
      throw std::runtime_error(path + " is already served by another shearfoil process");
    }
    // A file system without flock (some network mounts): go on, but say that
    // two servers on this file would take each other's running jobs.
    log_event(spdlog::level::warn, "cannot lock the database file; run only one server on it",
              {{"db", path}, {"error", std::strerror(err)}});
  }
}

file_lock::~file_lock() {
  if (fd_ >= 0) ::close(fd_);  // closing releases the flock
}

// ------------------------------------------------------------------ service_app

service_app::service_app(service_config config, service_hooks hooks)
    : config_(std::move(config)), hooks_(std::move(hooks)) {}

service_app::~service_app() {
  try {
    shutdown();
  } catch (...) {
    // Destructors must not throw; shutdown already logged what went wrong.
  }
}

int service_app::start() {
  // One process per SQLite file; a PostgreSQL database is shared by design.
  if (!is_postgres_location(config_.db_path)) lock_ = std::make_unique<file_lock>(config_.db_path);
  if (config_.http) {
    // Bind before anything else runs: a server whose port is taken must stop
    // before its workers claim a single job.
    connection_limits limits;
    limits.threads = config_.http_threads;
    limits.request_seconds = config_.request_timeout_seconds;
    limits.keep_alive_seconds = config_.keep_alive_seconds;
    limits.max_per_client = config_.max_client_connections;
    limits.max_connections = config_.max_connections;
    limits.buffered_body = config_.max_body;
    server_ = std::make_unique<guarded_server>(limits);
    server_->set_keep_alive_timeout(config_.keep_alive_seconds);
    server_->set_keep_alive_max_count(1000);
    server_->set_read_timeout(5, 0);
    server_->set_write_timeout(5, 0);
    // The larger limit; http_api applies each route's own (jobs: max_body,
    // wind fields: max_windfield_body) before reading a body.
    server_->set_payload_max_length(std::max(config_.max_body, config_.max_windfield_body));
    server_->set_tcp_nodelay(true);
    server_->set_default_headers({{"X-Content-Type-Options", "nosniff"}});

    // cpp-httplib 0.11 listens with a backlog of 5: a burst of new connections
    // (32 clients starting at once) overflows it and a dropped SYN costs the
    // client a 1 s retransmission. Linux lets a second listen() raise the
    // backlog of the bound socket. (guarded_server binds it with SO_REUSEADDR
    // only, never SO_REUSEPORT.)
    if (config_.port == 0) {
      port_ = server_->bind_to_any_port(config_.bind);
    } else {
      port_ = server_->bind_to_port(config_.bind, config_.port) ? config_.port : -1;
    }
    if (port_ <= 0) {
      std::string why = bind_failure_reason(config_.bind, config_.port);
      if (why == std::strerror(EADDRINUSE)) why += " (is another server running on this port?)";
      throw std::runtime_error("cannot listen on " + config_.bind + ":" + std::to_string(config_.port) +
                               (why.empty() ? std::string() : ": " + why));
    }
    if (const int listen_fd = server_->listening_socket(); listen_fd >= 0) ::listen(listen_fd, 512);
  }
  store_options so;
  so.path = config_.db_path;
  so.busy_timeout_ms = config_.busy_timeout_ms;
  so.auto_checkpoint = false;  // the workers' supervisor checkpoints, off the commit path
  so.pool_size = config_.db_pool;
  so.max_page_count = config_.max_db_pages;
  so.windfield_quota_bytes = static_cast<std::int64_t>(config_.windfield_quota_mb * 1e6);
  store_ = open_job_store(so);
  if (int n = store_->recover_abandoned(config_.max_attempts); n > 0)
    log_event(spdlog::level::warn, "requeued jobs left running by a previous process",
              {{"jobs", n}, {"db", redact_location(config_.db_path)}});
  identity_ = process_identity();
  metrics_.watch_processes(store_.get());

  worker_options wo;
  wo.count = std::min(config_.workers, max_workers);
  wo.lease_ms = static_cast<std::int64_t>(config_.lease_seconds * 1000);
  wo.progress_interval_ms = static_cast<std::int64_t>(config_.progress_interval_seconds * 1000);
  wo.max_attempts = config_.max_attempts;
  wo.time_limit_seconds = config_.job_time_limit_seconds;
  wo.owner_prefix = identity_;
  wo.solve = hooks_.solve;
  wo.checkpoint = true;
  workers_ = std::make_unique<worker_pool>(*store_, metrics_, wo);
  workers_->on_finished([this](std::int64_t id) { waiters_.notify(id); });
  // Other processes' submissions, cancels and finished jobs (PostgreSQL
  // LISTEN/NOTIFY): wake the workers, stop a running solve, answer ?wait=.
  store_->subscribe({[this] { workers_->notify(); }, [this](std::int64_t id) { workers_->request_cancel(id); },
                     [this](std::int64_t id) { waiters_.notify(id); },
                     [](bool connected) {
                       log_event(connected ? spdlog::level::info : spdlog::level::warn,
                                 connected ? "job store notifications restored" : "job store notifications lost", {});
                     }});
  workers_->start();
  heartbeat_ = std::thread([this] { beat(); });
  if (!config_.http) return 0;

  waiters_.set_limit(std::max(1, config_.http_threads / 4));
  install_api(*server_, api_context{config_, *store_, workers_.get(), metrics_, draining_, waiters_});

  listener_ = std::thread([this] { server_->listen_after_bind(); });
  const auto give_up = steady::now() + std::chrono::seconds(5);
  while (!server_->is_running() && steady::now() < give_up)
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  if (!server_->is_running()) throw std::runtime_error("HTTP server did not start");
  return port_;
}

void service_app::beat() {
  char host[256] = "host";
  gethostname(host, sizeof host - 1);
  process_heartbeat self;
  self.id = identity_;
  self.role = !config_.http ? "worker" : config_.workers > 0 ? "api+worker" : "api";
  self.host = host;
  self.pid = static_cast<int>(getpid());
  self.workers = std::min(config_.workers, max_workers);
  self.started_ms = store_->now_ms();
  std::unique_lock lock(beat_mutex_);
  while (!beat_stop_) {
    self.busy = workers_ ? workers_->busy() : 0;
    lock.unlock();
    try {
      store_->heartbeat(self);
    } catch (const std::exception& e) {
      log_event(spdlog::level::debug, "heartbeat not written", {{"error", e.what()}});
    }
    lock.lock();
    beat_cv_.wait_for(lock, std::chrono::milliseconds(heartbeat_interval_ms), [&] { return beat_stop_; });
  }
}

bool service_app::shutdown() {
  if (stopped_) return true;
  stopped_ = true;
  const auto t0 = steady::now();
  const double grace = config_.grace_seconds;
  draining_ = true;
  bool in_time = true;
  if (workers_) {
    workers_->stop_claiming();
    if (!workers_->wait_idle(t0 + seconds(0.75 * grace))) {
      log_event(spdlog::level::warn, "grace period running out; interrupting running jobs",
                {{"running", workers_->busy()}});
      workers_->interrupt();
    }
    in_time = workers_->join(t0 + seconds(0.9 * grace));
  }
  if (heartbeat_.joinable()) {
    {
      std::lock_guard lock(beat_mutex_);
      beat_stop_ = true;
    }
    beat_cv_.notify_all();
    heartbeat_.join();
    try {
      store_->remove_heartbeat(identity_);
    } catch (const std::exception&) {
      // Its row goes stale and drops out of /metrics by itself.
    }
  }
  if (store_) {
    try {
      store_->checkpoint();
    } catch (const std::exception&) {
      // SQLite checkpoints again when the last connection closes.
    }
  }
  if (store_) store_->unsubscribe();  // its callbacks reach into the workers
  if (server_) {
    server_->stop();
    if (listener_.joinable()) listener_.join();
    server_->close_connections();
  }
  workers_.reset();
  return in_time && steady::now() - t0 <= seconds(grace);
}

// ------------------------------------------------------------------ run_service

int run_service(int argc, char** argv, bool worker) {
  setup_logging();
  const char* const command = worker ? "worker" : "serve";
  auto parsed = parse_config(argc, argv, [](const char* name) { return std::getenv(name); }, worker);
  if (parsed.help) {
    std::fputs(config_usage(worker).c_str(), stdout);
    return 0;
  }
  if (!parsed.config) {
    std::fprintf(stderr, "shearfoil %s: %s\n", command, parsed.error.c_str());
    return 2;
  }
  for (auto& w : parsed.warnings) log_event(spdlog::level::warn, w, {});
  const service_config cfg = *parsed.config;

  // glibc's malloc returns freed memory at the top of each thread arena to the
  // kernel once it exceeds 128 KiB, so every solve (a few hundred KiB of
  // matrices) faulted its pages in again: with two workers that cost more than
  // the solve itself (1000 uniform 100-panel jobs: 3.5 s -> 1.0 s). Keep up to
  // 32 MiB per arena, serve blocks below 16 MiB from the heap, and use few
  // arenas (the HTTP threads allocate little).
  mallopt(M_TRIM_THRESHOLD, 32 << 20);
  mallopt(M_MMAP_THRESHOLD, 16 << 20);
  mallopt(M_ARENA_MAX, 4);

  // Signals are taken synchronously by this thread; every thread started
  // from here on inherits the blocked mask.
  sigset_t stop_signals;
  sigemptyset(&stop_signals);
  sigaddset(&stop_signals, SIGTERM);
  sigaddset(&stop_signals, SIGINT);
  pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);
  std::signal(SIGPIPE, SIG_IGN);

  service_app app(cfg);
  int port = 0;
  try {
    port = app.start();
  } catch (const std::exception& e) {
    // One line on stderr (no JSON log line besides): the operator reads it.
    std::fprintf(stderr, "shearfoil %s: %s\n", command, e.what());
    return 1;
  }
  if (worker)
    log_event(spdlog::level::info, "working",
              {{"db", redact_location(cfg.db_path)}, {"workers", cfg.workers}, {"grace_seconds", cfg.grace_seconds}});
  else
    log_event(spdlog::level::info, "listening",
              {{"bind", cfg.bind}, {"port", port}, {"url", "http://" + cfg.bind + ":" + std::to_string(port) + "/"},
               {"db", redact_location(cfg.db_path)}, {"workers", cfg.workers}, {"http_threads", cfg.http_threads},
               {"auth", !cfg.api_token.empty()}, {"grace_seconds", cfg.grace_seconds}});

  int signal_number = 0;
  while (signal_number == 0) {
    timespec tick{0, 250 * 1000 * 1000};
    int sig = sigtimedwait(&stop_signals, nullptr, &tick);
    if (sig == SIGTERM || sig == SIGINT) signal_number = sig;
    else if (!worker && !app.listening()) {
      log_event(spdlog::level::critical, "HTTP server stopped unexpectedly", {});
      return 1;
    }
  }
  log_event(spdlog::level::info, "draining", {{"signal", signal_number == SIGTERM ? "SIGTERM" : "SIGINT"},
                                              {"grace_seconds", cfg.grace_seconds}});
  auto done = std::async(std::launch::async, [&app] { return app.shutdown(); });
  if (done.wait_for(seconds(cfg.grace_seconds)) != std::future_status::ready) {
    // Everything acknowledged is already committed: leaving now loses nothing.
    log_event(spdlog::level::warn, "grace period over; exiting without waiting for the HTTP server", {});
    spdlog::default_logger_raw()->flush();
    std::fflush(nullptr);
    std::_Exit(0);
  }
  log_event(spdlog::level::info, "stopped", {{"in_time", done.get()}});
  return 0;
}

}  // namespace shearfoil::server
