// Many processes on one PostgreSQL job store, as deployed: `shearfoil serve`
// API servers and `shearfoil worker` processes as real child processes on
// 127.0.0.1, each test on a throw-away cluster of its own (it kills, stops and
// restarts things, PostgreSQL included). What is checked is what the store
// promises: every acknowledged job succeeds exactly once with one result row,
// a worker that lost its lease writes nothing, cancel reaches a worker in
// another process, migrations run once, a newer schema is refused, and the API
// answers 503 while the database is away and recovers by itself.
#include <gtest/gtest.h>
#include <libpq-fe.h>

#include <atomic>
#include <map>
#include <set>

#include "service_test_support.hpp"
#include "test_database.hpp"

namespace shearfoil::server::testing {
namespace {

using steady = std::chrono::steady_clock;

// One statement on the cluster; the rows, each as its columns' text.
std::vector<std::vector<std::string>> sql(const std::string& uri, const std::string& statement) {
  std::vector<std::vector<std::string>> rows;
  PGconn* c = PQconnectdb(uri.c_str());
  if (PQstatus(c) != CONNECTION_OK) {
    ADD_FAILURE() << PQerrorMessage(c);
    PQfinish(c);
    return rows;
  }
  PGresult* r = PQexec(c, statement.c_str());
  if (PQresultStatus(r) != PGRES_TUPLES_OK && PQresultStatus(r) != PGRES_COMMAND_OK)
    ADD_FAILURE() << statement << ": " << PQresultErrorMessage(r);
  for (int i = 0; i < PQntuples(r); ++i) {
    std::vector<std::string> row;
    for (int j = 0; j < PQnfields(r); ++j) row.push_back(PQgetisnull(r, i, j) ? "NULL" : PQgetvalue(r, i, j));
    rows.push_back(std::move(row));
  }
  PQclear(r);
  PQfinish(c);
  return rows;
}

std::string sql1(const std::string& uri, const std::string& statement) {
  auto rows = sql(uri, statement);
  return rows.empty() || rows[0].empty() ? "" : rows[0][0];
}

// A `shearfoil serve` or `shearfoil worker` child process, its stderr (JSON
// log lines) in a file; ready once its "listening" / "working" line is there.
class child {
 public:
  child(std::vector<std::string> args, std::string log_path) : log_(std::move(log_path)) {
    args.insert(args.begin(), SHEARFOIL_EXE);
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    std::vector<std::string> env_store = {"SPDLOG_LEVEL=info"};
    for (char** e = environ; *e; ++e)
      if (std::string_view(*e).substr(0, 13) != "SPDLOG_LEVEL=") env_store.emplace_back(*e);
    std::vector<char*> envp;
    for (auto& e : env_store) envp.push_back(e.data());
    envp.push_back(nullptr);
    const int log_fd = ::open(log_.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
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
  }
  ~child() { kill_hard(); }
  child(const child&) = delete;
  child& operator=(const child&) = delete;

  // Waits for the start-up line ("listening" for serve, with the port;
  // "working" for worker). False if the process exited or 30 s passed.
  bool wait_ready() {
    const auto give_up = steady::now() + std::chrono::seconds(30);
    while (steady::now() < give_up) {
      std::ifstream in(log_);
      std::string line;
      while (std::getline(in, line)) {
        auto j = json::parse(line, nullptr, false);
        if (!j.is_object()) continue;
        const std::string msg = j.value("msg", "");
        if (msg == "listening" && j.contains("port")) port_ = j["port"].get<int>();
        if (msg == "listening" || msg == "working") return true;
      }
      int status = 0;
      if (pid_ > 0 && waitpid(pid_, &status, WNOHANG) == pid_) {
        pid_ = -1;
        return false;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return false;
  }
  void kill_hard() {
    if (pid_ <= 0) return;
    ::kill(pid_, SIGKILL);
    waitpid(pid_, nullptr, 0);
    pid_ = -1;
  }
  void stop() {  // SIGTERM and wait (drains)
    if (pid_ <= 0) return;
    ::kill(pid_, SIGTERM);
    waitpid(pid_, nullptr, 0);
    pid_ = -1;
  }
  void signal(int sig) { ::kill(pid_, sig); }
  int port() const { return port_; }
  std::optional<int> wait_exit(std::chrono::milliseconds timeout) {
    const auto give_up = steady::now() + timeout;
    while (steady::now() < give_up) {
      int status = 0;
      if (waitpid(pid_, &status, WNOHANG) == pid_) {
        pid_ = -1;
        return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return std::nullopt;
  }
  std::string log_text() const {
    std::ifstream in(log_);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  }
  httplib::Client client() const {
    httplib::Client c("127.0.0.1", port_);
    c.set_tcp_nodelay(true);
    c.set_connection_timeout(2);
    c.set_read_timeout(10);
    c.set_write_timeout(10);
    return c;
  }

 private:
  std::string log_;
  pid_t pid_ = -1;
  int port_ = 0;
};

std::unique_ptr<child> start_api(const std::string& uri, const temp_dir& dir, const std::string& name,
                                 std::vector<std::string> extra = {}) {
  std::vector<std::string> args = {"serve", "--port", "0", "--workers", "0", "--db", uri};
  args.insert(args.end(), extra.begin(), extra.end());
  auto c = std::make_unique<child>(args, dir.file(name + ".log"));
  EXPECT_TRUE(c->wait_ready()) << name << ": " << c->log_text();
  return c;
}

std::unique_ptr<child> start_worker(const std::string& uri, const temp_dir& dir, const std::string& name,
                                    std::vector<std::string> extra = {}) {
  std::vector<std::string> args = {"worker", "--db", uri};
  args.insert(args.end(), extra.begin(), extra.end());
  auto c = std::make_unique<child>(args, dir.file(name + ".log"));
  EXPECT_TRUE(c->wait_ready()) << name << ": " << c->log_text();
  return c;
}

void restart_postgres(const own_cluster& cluster, const char* mode) {
  const std::string cmd = "bash " SHEARFOIL_SOURCE_DIR "/tests/support/pg_cluster.sh restart " + cluster.state() +
                          " " + mode;
  ASSERT_EQ(std::system(cmd.c_str()), 0);
}

// A cheap case (uniform onset, 24 panels: well under a millisecond to solve)
// whose angle of attack tells the jobs apart.
json cheap_case(int i) {
  json c = uniform_case(-5.0 + 0.005 * i, 24);
  c["name"] = "job " + std::to_string(i);
  return c;
}

// ------------------------------------------------------------------ crash

TEST(ScaleOut, KilledWorkersAndApiServersAndAPostgresRestartLoseNothingAndRunNothingTwice) {
  quiet_logs();
  own_cluster cluster;
  temp_dir dir;
  const std::string uri = cluster.uri();
  const std::vector<std::string> lease = {"--lease", "2", "--grace", "2"};
  std::vector<std::unique_ptr<child>> apis, workers;
  for (int i = 0; i < 3; ++i) apis.push_back(start_api(uri, dir, "api" + std::to_string(i), lease));
  for (int i = 0; i < 4; ++i) {
    auto args = lease;
    args.insert(args.end(), {"--workers", "1"});
    workers.push_back(start_worker(uri, dir, "worker" + std::to_string(i), args));
  }

  // 2000 jobs in 40 batches of 50, round robin over the API servers; a batch
  // whose server died is posted again elsewhere under the same
  // Idempotency-Key, so it is created once whichever server took it first.
  constexpr int batches = 40, per_batch = 50, total = batches * per_batch;
  std::atomic<int> posted{0};
  std::atomic<bool> api0_dead{false};
  std::thread poster([&] {
    for (int b = 0; b < batches; ++b) {
      json body = json::array();
      for (int i = 0; i < per_batch; ++i) body.push_back(cheap_case(b * per_batch + i));
      httplib::Headers h = {{"Idempotency-Key", "batch-" + std::to_string(b)}};
      for (int attempt = 0;; ++attempt) {
        const int server = (b + attempt) % 3;
        if (server == 0 && api0_dead) continue;
        auto c = apis[server]->client();
        auto r = c.Post("/v1/jobs:batch", h, body.dump(), "application/json");
        if (r && (r->status == 202 || r->status == 200)) break;
        ASSERT_LT(attempt, 200) << "batch " << b << " was never accepted";
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
      }
      posted += per_batch;
    }
  });

  auto succeeded = [&] { return std::stoi(sql1(uri, "SELECT count(*) FROM jobs WHERE status = 'succeeded'")); };
  auto wait_for = [&](int n, std::chrono::seconds limit) {
    const auto give_up = steady::now() + limit;
    while (steady::now() < give_up) {
      try {
        if (succeeded() >= n) return true;
      } catch (...) {
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    return false;
  };

  ASSERT_TRUE(wait_for(300, std::chrono::seconds(120)));
  // kill -9 of two workers (their running jobs are left with live leases)
  // and of one API server (batches posted to it mid-request are retried).
  workers[0]->kill_hard();
  workers[1]->kill_hard();
  api0_dead = true;
  apis[0]->kill_hard();
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  workers[0] = start_worker(uri, dir, "worker0b", {"--lease", "2", "--workers", "1"});
  workers[1] = start_worker(uri, dir, "worker1b", {"--lease", "2", "--workers", "1"});
  apis[0] = start_api(uri, dir, "api0b", lease);
  api0_dead = false;

  ASSERT_TRUE(wait_for(900, std::chrono::seconds(120)));
  const int at_crash = succeeded();
  EXPECT_LT(at_crash, total - 200) << "the PostgreSQL crash has to come mid-run";
  // PostgreSQL itself goes down hard (no shutdown checkpoint: crash recovery
  // on start) while jobs are being claimed and completed.
  restart_postgres(cluster, "immediate");

  poster.join();
  ASSERT_EQ(posted, total);
  ASSERT_TRUE(wait_for(total, std::chrono::seconds(240)))
      << sql1(uri, "SELECT string_agg(status || ':' || n, ' ') FROM (SELECT status, count(*) n FROM jobs GROUP BY status) s");

  // Exactly the jobs posted, each succeeded once with one result row whose
  // angle is the one its case asked for.
  EXPECT_EQ(sql1(uri, "SELECT count(*) FROM jobs"), std::to_string(total));
  EXPECT_EQ(sql1(uri, "SELECT count(*) FROM results"), std::to_string(total));
  EXPECT_EQ(sql1(uri, "SELECT count(DISTINCT name) FROM jobs"), std::to_string(total));
  EXPECT_EQ(sql1(uri, "SELECT count(*) FROM jobs j JOIN results r ON r.job_id = j.id "
                      "WHERE (r.result_json::json->'case'->>'alpha_deg')::float8 <> "
                      "      (j.case_json::json->>'alpha_deg')::float8"),
            "0");
  // Attempts: one each, except the few jobs that were running in a killed
  // worker or whose claim was cut off by the PostgreSQL crash (lease expired,
  // claimed again).
  const int retried = std::stoi(sql1(uri, "SELECT count(*) FROM jobs WHERE attempts > 1"));
  EXPECT_LE(retried, 12);
  EXPECT_LE(std::stoi(sql1(uri, "SELECT max(attempts) FROM jobs")), 3);
  EXPECT_EQ(sql1(uri, "SELECT min(attempts) FROM jobs"), "1");
  std::printf("[ crash    ] %d of %d jobs ran more than once (killed workers, PostgreSQL crash at %d done)\n",
              retried, total, at_crash);
  for (auto& a : apis) a->stop();
  for (auto& w : workers) w->stop();
}

// ------------------------------------------------------------------ partition

TEST(ScaleOut, AWorkerStoppedPastItsLeaseCannotWriteItsStaleResult) {
  quiet_logs();
  own_cluster cluster;
  temp_dir dir;
  const std::string uri = cluster.uri();
  auto a = start_worker(uri, dir, "worker-a", {"--lease", "1", "--workers", "1"});
  auto api = start_api(uri, dir, "api", {"--lease", "1"});
  auto c = api->client();
  // A rotational case that iterates for a few seconds.
  json slow = gaussian_case(101);
  slow["iteration"] = {{"max", 40}, {"tolerance", 1e-14}};
  const std::string id = submit(c, slow);
  ASSERT_FALSE(id.empty());
  const auto give_up = steady::now() + std::chrono::seconds(20);
  while (sql1(uri, "SELECT status FROM jobs WHERE id = " + id) != "running" && steady::now() < give_up)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  ASSERT_EQ(sql1(uri, "SELECT status FROM jobs WHERE id = " + id), "running");
  const std::string owner_a = sql1(uri, "SELECT lease_owner FROM jobs WHERE id = " + id);
  a->signal(SIGSTOP);  // a partition: it neither renews nor finishes

  // The API server's supervisor requeues the expired job; worker B runs it.
  auto b = start_worker(uri, dir, "worker-b", {"--lease", "1", "--workers", "1"});
  auto done = wait_terminal(c, id, std::chrono::seconds(120));
  ASSERT_EQ(done["status"], "succeeded") << done.dump();
  EXPECT_EQ(done["attempts"], 2) << done.dump();
  const auto result_before = sql1(uri, "SELECT md5(result_json) FROM results WHERE job_id = " + id);
  const auto updated_before = sql1(uri, "SELECT updated_ms FROM jobs WHERE id = " + id);

  a->signal(SIGCONT);  // back: its lease is gone
  const auto give_up2 = steady::now() + std::chrono::seconds(30);
  auto said_so = [&] {
    const auto log = a->log_text();
    return log.find("lease lost") != std::string::npos || log.find("result discarded") != std::string::npos;
  };
  while (!said_so() && steady::now() < give_up2) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  EXPECT_TRUE(said_so()) << a->log_text();
  EXPECT_EQ(sql1(uri, "SELECT count(*) FROM results WHERE job_id = " + id), "1");
  EXPECT_EQ(sql1(uri, "SELECT md5(result_json) FROM results WHERE job_id = " + id), result_before);
  EXPECT_EQ(sql1(uri, "SELECT updated_ms FROM jobs WHERE id = " + id), updated_before);
  EXPECT_NE(sql1(uri, "SELECT status FROM jobs WHERE id = " + id), "running");
  EXPECT_FALSE(owner_a.empty());
  a->stop();
  b->stop();
  api->stop();
}

// ------------------------------------------------------------------ cancel

TEST(ScaleOut, CancelReachesAWorkerInAnotherProcessWithinHalfASecond) {
  quiet_logs();
  own_cluster cluster;
  temp_dir dir;
  const std::string uri = cluster.uri();
  auto api = start_api(uri, dir, "api");
  auto w = start_worker(uri, dir, "worker", {"--workers", "1"});
  auto c = api->client();
  // The worker has no port: its heartbeat row shows in the API's /metrics.
  std::string metrics;
  for (auto give_up = steady::now() + std::chrono::seconds(10); steady::now() < give_up;) {
    auto m = c.Get("/metrics");
    if (m && m->status == 200) metrics = m->body;
    if (metrics.find("shearfoil_processes{role=\"worker\"} 1") != std::string::npos) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  EXPECT_NE(metrics.find("shearfoil_processes{role=\"worker\"} 1"), std::string::npos) << metrics;
  EXPECT_NE(metrics.find("shearfoil_processes{role=\"api\"} 1"), std::string::npos) << metrics;
  EXPECT_NE(metrics.find("shearfoil_process_workers{process="), std::string::npos) << metrics;
  EXPECT_NE(metrics.find("shearfoil_process_heartbeat_age_seconds{process="), std::string::npos) << metrics;

  json slow = gaussian_case(81);  // many short iterations: seconds in all
  slow["iteration"] = {{"max", 1000}, {"tolerance", 1e-15}};
  // Posts the slow case and its cancel to `front` (an API server with no
  // workers) and measures until the job is canceled wherever it runs.
  auto cancel_round = [&](child& front, const char* where) {
    auto fc = front.client();
    const std::string id = submit(fc, slow);
    ASSERT_FALSE(id.empty());
    const auto give_up = steady::now() + std::chrono::seconds(20);
    while (sql1(uri, "SELECT status FROM jobs WHERE id = " + id) != "running" && steady::now() < give_up)
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    // Cancel at once: on an idle machine the iteration (Anderson mixing) can reach
    // its tolerance within 300 ms, and the job then succeeds before the cancel.
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    // Polled on one open connection: a new one per poll would fork a server
    // process each time, and on a busy machine that alone adds tens of ms.
    PGconn* poll = PQconnectdb(uri.c_str());
    ASSERT_EQ(PQstatus(poll), CONNECTION_OK) << PQerrorMessage(poll);
    const std::string query = "SELECT status FROM jobs WHERE id = " + id;
    auto status_now = [&] {
      PGresult* q = PQexec(poll, query.c_str());
      std::string out = PQresultStatus(q) == PGRES_TUPLES_OK && PQntuples(q) == 1 ? PQgetvalue(q, 0, 0) : "";
      PQclear(q);
      return out;
    };
    const auto t0 = steady::now();
    auto r = fc.Post(("/v1/jobs/" + id + "/cancel").c_str());
    ASSERT_TRUE(r);
    ASSERT_EQ(r->status, 202) << r->body;
    while (status_now() == "running" && steady::now() - t0 < std::chrono::seconds(10))
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    const double ms = std::chrono::duration<double, std::milli>(steady::now() - t0).count();
    PQfinish(poll);
    EXPECT_EQ(sql1(uri, "SELECT status FROM jobs WHERE id = " + id), "canceled");
    // The requirement itself (LISTEN/NOTIFY takes it there in milliseconds;
    // the supervisor's 250 ms poll of the cancel flag is the fallback).
    EXPECT_LT(ms, 500.0) << "cancel took " << ms << " ms (" << where << ")";
    std::printf("[ cancel   ] POST cancel -> job canceled in %s: %.0f ms\n", where, ms);
  };
  for (int round = 0; round < 3; ++round) cancel_round(*api, "a worker process");
  // The same when the job runs in the solver threads of another API server
  // (`serve --workers 1`) and the cancel is posted to the first one.
  w->stop();
  child serving({"serve", "--port", "0", "--workers", "1", "--db", uri}, dir.file("serving.log"));
  ASSERT_TRUE(serving.wait_ready()) << serving.log_text();
  for (int round = 0; round < 2; ++round) cancel_round(*api, "another API server's workers");
  serving.stop();
  api->stop();
}

// ------------------------------------------------------------------ schema

TEST(ScaleOut, ProcessesStartingTogetherMigrateOnceAndANewerSchemaIsRefusedWithOneLine) {
  quiet_logs();
  own_cluster cluster;
  temp_dir dir;
  const std::string uri = cluster.uri();
  std::vector<std::unique_ptr<child>> all;
  // The log names are appended, not "s" + std::to_string(i): GCC 12 reports a
  // false -Wrestrict for operator+(const char*, std::string&&) (GCC bug 105329).
  auto log_name = [](std::string prefix, int i) { return prefix.append(std::to_string(i)); };
  for (int i = 0; i < 3; ++i)
    all.push_back(std::make_unique<child>(
        std::vector<std::string>{"serve", "--port", "0", "--workers", "0", "--db", uri}, dir.file(log_name("s", i))));
  for (int i = 0; i < 3; ++i)
    all.push_back(std::make_unique<child>(std::vector<std::string>{"worker", "--db", uri}, dir.file(log_name("w", i))));
  for (auto& p : all) EXPECT_TRUE(p->wait_ready()) << p->log_text();
  // Each migration once (this program has 2), however many processes raced.
  EXPECT_EQ(sql1(uri, "SELECT count(*) FROM shearfoil_schema"), "2");
  EXPECT_EQ(sql1(uri, "SELECT count(DISTINCT version) FROM shearfoil_schema"), "2");
  for (auto& p : all) p->stop();

  sql(uri, "INSERT INTO shearfoil_schema VALUES (99, 0, 'a newer shearfoil')");
  child serve({"serve", "--port", "0", "--db", uri}, dir.file("newer-serve"));
  EXPECT_EQ(serve.wait_exit(std::chrono::seconds(20)), 1);
  child worker({"worker", "--db", uri}, dir.file("newer-worker"));
  EXPECT_EQ(worker.wait_exit(std::chrono::seconds(20)), 1);
  for (auto* p : {&serve, &worker}) {
    const std::string log = p->log_text();
    // One plain line for the operator (besides the JSON log line).
    int plain = 0;
    std::istringstream lines(log);
    for (std::string line; std::getline(lines, line);)
      if (!line.empty() && line[0] != '{') {
        ++plain;
        EXPECT_NE(line.find("has schema version 99, newer than this program's 2"), std::string::npos) << line;
      }
    EXPECT_EQ(plain, 1) << log;
  }
}

// ------------------------------------------------------------------ reconnect

TEST(ScaleOut, WhilePostgresIsDownTheApiAnswers503WithRetryAfterAndRecoversByItself) {
  quiet_logs();
  own_cluster cluster;
  temp_dir dir;
  const std::string uri = cluster.uri();
  auto api = start_api(uri, dir, "api");
  auto w = start_worker(uri, dir, "worker", {"--workers", "1"});
  auto c = api->client();
  const std::string id = submit(c, cheap_case(1));
  ASSERT_EQ(wait_terminal(c, id)["status"], "succeeded");

  const std::string data = shell_output("cat " + cluster.state() + "/dir") + "/data";
  const std::string as_owner = ::getuid() == 0 ? "runuser -u postgres -- " : "";
  ASSERT_EQ(std::system((as_owner + "$(pg_config --bindir)/pg_ctl -D " + data + " -m fast -w stop >/dev/null").c_str()), 0);
  auto down = c.Get(("/v1/jobs/" + id).c_str());
  ASSERT_TRUE(down);
  EXPECT_EQ(down->status, 503) << down->body;
  EXPECT_FALSE(down->get_header_value("Retry-After").empty());
  EXPECT_EQ(down->get_header_value("Content-Type"), "application/problem+json");
  auto post = post_json(c, "/v1/jobs", cheap_case(2));
  ASSERT_TRUE(post);
  EXPECT_EQ(post->status, 503) << post->body;
  auto ready = c.Get("/readyz");
  ASSERT_TRUE(ready);
  EXPECT_EQ(ready->status, 503);
  auto alive = c.Get("/healthz");
  ASSERT_TRUE(alive);
  EXPECT_EQ(alive->status, 200);  // the process is fine; its database is not

  restart_postgres(cluster, "fast");  // starts it again
  const auto give_up = steady::now() + std::chrono::seconds(20);
  int status = 0;
  while (steady::now() < give_up) {
    auto r = c.Get("/readyz");
    if (r && (status = r->status) == 200) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  EXPECT_EQ(status, 200);
  EXPECT_EQ(c.Get(("/v1/jobs/" + id).c_str())->status, 200);
  // The worker reconnected too: new work runs.
  const std::string after = submit(c, cheap_case(3));
  EXPECT_EQ(wait_terminal(c, after, std::chrono::seconds(30))["status"], "succeeded");
  w->stop();
  api->stop();
}

}  // namespace
}  // namespace shearfoil::server::testing
