// Helpers shared by the service tests: temporary directories, the real
// service started in-process on an ephemeral 127.0.0.1 port, `shearfoil serve`
// as a subprocess, and a few cases. Traffic goes to 127.0.0.1 only.
#pragma once

#include <gtest/gtest.h>
#include <httplib.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "service/app.hpp"
#include "service/logging.hpp"
#include "test_database.hpp"

namespace shearfoil::server::testing {

using json = nlohmann::json;
namespace fs = std::filesystem;

// A fresh directory under the system temp dir, removed with its contents,
// and the job database of the tests that use it: a SQLite file in it, or a
// fresh PostgreSQL database when the suite runs on that engine
// (test_database.hpp), dropped with it.
class temp_dir {
 public:
  temp_dir() {
    std::string tmpl = (fs::temp_directory_path() / "shearfoil-service-XXXXXX").string();
    if (!mkdtemp(tmpl.data())) throw std::runtime_error("mkdtemp failed");
    path_ = tmpl;
  }
  ~temp_dir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  const fs::path& path() const { return path_; }
  std::string file(const std::string& name) const { return (path_ / name).string(); }
  // What --db names: created on first use, the same on every call.
  std::string db() const {
    if (!engine_is_postgres()) return file("jobs.db");
    if (!pg_) pg_ = std::make_unique<pg_database>();
    return pg_->uri();
  }

 private:
  fs::path path_;
  mutable std::unique_ptr<pg_database> pg_;
};

// For tests of what only a SQLite file does (its lock, its bytes on disk).
#define SKIP_UNLESS_SQLITE() \
  if (::shearfoil::server::testing::engine_is_postgres()) GTEST_SKIP() << "SQLite file behaviour"

// Quiet logs unless the developer asks for them with SPDLOG_LEVEL.
inline void quiet_logs() {
  static bool once = [] {
    setup_logging();
    if (!std::getenv("SPDLOG_LEVEL")) spdlog::set_level(spdlog::level::err);
    return true;
  }();
  (void)once;
}

// ------------------------------------------------------------------ cases

inline json uniform_case(double alpha = 4.0, int panels = 100) {
  return {{"airfoil", {{"type", "naca4"}, {"code", "2412"}}},
          {"panels", panels},
          {"alpha_deg", alpha},
          {"onset", {{"type", "uniform"}, {"speed", 1.0}}}};
}

// A rotational case that iterates (Gaussian jet) on a small grid: tens of ms.
inline json gaussian_case(int grid = 21) {
  return {{"airfoil", {{"type", "naca4"}, {"code", "2412"}}},
          {"panels", 60},
          {"alpha_deg", 4.0},
          {"onset", {{"type", "gaussian"}, {"speed", 1.0}, {"amplitude", 0.5}, {"width", 1.0}}},
          {"domain", {{"grid", grid}}}};
}

// A case that iterates for many seconds: a strong narrow jet (amplitude 3,
// width 0.2 chord) on a fine grid converges slowly (about 650 iterations of
// ~20 ms to a tolerance of 1e-14; a mild jet now converges in ~25).
inline json slow_case() {
  json c = gaussian_case(161);
  c["onset"]["amplitude"] = 3.0;
  c["onset"]["width"] = 0.2;
  c["iteration"] = {{"max", 1000}, {"tolerance", 1e-14}};
  return c;
}

// ------------------------------------------------------------------ in-process

// The real service (store, workers, HTTP) on 127.0.0.1 and an ephemeral port,
// with its database in a temporary directory; shut down when destroyed.
class test_server {
 public:
  explicit test_server(const std::function<void(service_config&)>& adjust = {}, const temp_dir* shared = nullptr,
                       service_hooks hooks = {}) {
    quiet_logs();
    if (!shared) {
      own_ = std::make_unique<temp_dir>();
      shared = own_.get();
    }
    config_.bind = "127.0.0.1";
    config_.port = 0;
    config_.db_path = shared->db();
    config_.grace_seconds = 5;
    config_.http_threads = 16;
    if (adjust) adjust(config_);
    app_ = std::make_unique<service_app>(config_, std::move(hooks));
    port_ = app_->start();
  }
  ~test_server() { stop(); }

  void stop() {
    if (app_) app_->shutdown();
    app_.reset();
  }

  httplib::Client client() const {
    httplib::Client c("127.0.0.1", port_);
    c.set_tcp_nodelay(true);  // else Nagle holds the body behind the headers' delayed ACK (40 ms)
    c.set_connection_timeout(5);
    c.set_read_timeout(60);
    c.set_write_timeout(10);
    return c;
  }
  int port() const { return port_; }
  service_app& app() { return *app_; }
  job_store& store() { return app_->store(); }
  const service_config& config() const { return config_; }

 private:
  std::unique_ptr<temp_dir> own_;
  service_config config_;
  std::unique_ptr<service_app> app_;
  int port_ = 0;
};

inline httplib::Headers json_headers(const std::string& token = {}) {
  httplib::Headers h;
  if (!token.empty()) h.emplace("Authorization", "Bearer " + token);
  return h;
}

// POSTs a JSON document; returns the response (ASSERTs that one came back).
inline httplib::Result post_json(httplib::Client& c, const std::string& path, const json& body,
                                 const httplib::Headers& headers = {}) {
  return c.Post(path.c_str(), headers, body.dump(), "application/json");
}

inline json body_json(const httplib::Result& r) { return json::parse(r->body, nullptr, false); }

// An application/problem+json response with the given status and the members
// every problem has.
inline void expect_problem(const httplib::Result& r, int status, const std::string& what = {}) {
  ASSERT_TRUE(r) << "no response (" << what << ")";
  EXPECT_EQ(r->status, status) << what << ": " << r->body;
  EXPECT_EQ(r->get_header_value("Content-Type"), "application/problem+json") << what;
  auto j = json::parse(r->body, nullptr, false);
  ASSERT_TRUE(j.is_object()) << r->body;
  EXPECT_TRUE(j["type"].is_string()) << r->body;
  EXPECT_TRUE(j["title"].is_string()) << r->body;
  EXPECT_EQ(j["status"], status) << r->body;
  EXPECT_TRUE(j["detail"].is_string()) << r->body;
}

// The JSON pointers of a problem's `errors`.
inline std::vector<std::string> error_pointers(const httplib::Result& r) {
  std::vector<std::string> out;
  auto j = json::parse(r->body, nullptr, false);
  if (j.is_object() && j.contains("errors"))
    for (auto& e : j["errors"]) out.push_back(e.value("pointer", "?"));
  return out;
}

// POST /v1/jobs, expecting 202; the job's id ("" on failure).
inline std::string submit(httplib::Client& c, const json& body) {
  auto r = post_json(c, "/v1/jobs", body);
  EXPECT_TRUE(r);
  if (!r) return {};
  EXPECT_EQ(r->status, 202) << r->body;
  return body_json(r).value("id", "");
}

// Polls GET /v1/jobs/{id} until the job is terminal or `timeout` passes.
inline json wait_terminal(httplib::Client& c, const std::string& id,
                          std::chrono::milliseconds timeout = std::chrono::seconds(60)) {
  const auto give_up = std::chrono::steady_clock::now() + timeout;
  json job;
  while (std::chrono::steady_clock::now() < give_up) {
    auto r = c.Get(("/v1/jobs/" + id + "?wait=5").c_str());
    if (r && r->status == 200) {
      job = json::parse(r->body);
      const std::string s = job["status"];
      if (s == "succeeded" || s == "failed" || s == "canceled") return job;
    } else {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  }
  return job;
}

// ------------------------------------------------------------------ subprocess

// `shearfoil serve` as a child process on an ephemeral port; stderr (the JSON
// log) goes to a file, from which the port is read.
class serve_process {
 public:
  serve_process(const std::string& db, const std::vector<std::string>& extra_args, const std::string& log_path)
      : log_path_(log_path) {
    std::vector<std::string> args = {SHEARFOIL_EXE, "serve", "--port", "0", "--db", db};
    args.insert(args.end(), extra_args.begin(), extra_args.end());
    // Everything the child needs is prepared before fork(): after it, only
    // async-signal-safe calls.
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    std::vector<std::string> env_store = {"SPDLOG_LEVEL=info"};
    for (char** e = environ; *e; ++e)
      if (std::string_view(*e).substr(0, 13) != "SPDLOG_LEVEL=") env_store.emplace_back(*e);
    std::vector<char*> envp;
    for (auto& e : env_store) envp.push_back(e.data());
    envp.push_back(nullptr);
    const int log_fd = ::open(log_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    const int null_fd = ::open("/dev/null", O_WRONLY | O_CLOEXEC);
    pid_ = fork();
    if (pid_ == 0) {
      if (log_fd >= 0) dup2(log_fd, 2);
      if (null_fd >= 0) dup2(null_fd, 1);
      execve(argv[0], argv.data(), envp.data());
      _exit(127);
    }
    if (log_fd >= 0) ::close(log_fd);
    if (null_fd >= 0) ::close(null_fd);
    // Wait for the "listening" line; each process has a log file of its own.
    const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(20);
    while (std::chrono::steady_clock::now() < give_up && port_ == 0) {
      std::ifstream in(log_path);
      std::string line;
      while (std::getline(in, line)) {
        auto j = json::parse(line, nullptr, false);
        if (j.is_object() && j.value("msg", "") == "listening" && j.contains("port")) port_ = j["port"].get<int>();
      }
      if (port_ == 0) {
        int status = 0;
        if (waitpid(pid_, &status, WNOHANG) == pid_) {
          pid_ = -1;
          break;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
      }
    }
  }
  ~serve_process() {
    if (pid_ > 0) {
      ::kill(pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
    }
  }

  int port() const { return port_; }
  pid_t pid() const { return pid_; }

  void kill_hard() {
    ::kill(pid_, SIGKILL);
    waitpid(pid_, nullptr, 0);
    pid_ = -1;
  }
  void send(int sig) { ::kill(pid_, sig); }
  // Waits for the process to exit; returns its exit status, or nullopt on timeout.
  std::optional<int> wait_exit(std::chrono::milliseconds timeout) {
    const auto give_up = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < give_up) {
      int status = 0;
      if (waitpid(pid_, &status, WNOHANG) == pid_) {
        pid_ = -1;
        return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return std::nullopt;
  }
  httplib::Client client() const {
    httplib::Client c("127.0.0.1", port_);
    c.set_tcp_nodelay(true);
    c.set_connection_timeout(5);
    c.set_read_timeout(30);
    return c;
  }

 private:
  std::string log_path_;
  pid_t pid_ = -1;
  int port_ = 0;
};

}  // namespace shearfoil::server::testing
