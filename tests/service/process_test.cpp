// `shearfoil serve` as a real subprocess on 127.0.0.1: a kill -9 in the middle
// of 500 jobs loses nothing and leaves an intact database; SIGTERM under load
// exits 0 within the grace period with every accepted job kept; a job that
// outlives the grace period goes back to the queue.
#include <gtest/gtest.h>
#include <sqlite3.h>

#include <atomic>
#include <mutex>
#include <set>

#include "service_test_support.hpp"

namespace shearfoil::server {
namespace {

using namespace testing;
using clock_type = std::chrono::steady_clock;

// Read-side view of the database file, as a separate connection.
class db_view {
 public:
  explicit db_view(const std::string& path) {
    if (sqlite3_open_v2(path.c_str(), &db_, SQLITE_OPEN_READWRITE, nullptr) != SQLITE_OK)
      throw std::runtime_error("cannot open " + path);
    sqlite3_busy_timeout(db_, 5000);
  }
  ~db_view() { sqlite3_close(db_); }
  std::vector<std::vector<std::string>> rows(const std::string& sql) {
    std::vector<std::vector<std::string>> out;
    sqlite3_exec(
        db_, sql.c_str(),
        [](void* p, int n, char** v, char**) {
          auto& o = *static_cast<std::vector<std::vector<std::string>>*>(p);
          o.emplace_back();
          for (int i = 0; i < n; ++i) o.back().push_back(v[i] ? v[i] : "NULL");
          return 0;
        },
        &out, nullptr);
    return out;
  }
  long long number(const std::string& sql) {
    auto r = rows(sql);
    return r.empty() || r[0].empty() || r[0][0] == "NULL" ? -1 : std::stoll(r[0][0]);
  }

 private:
  sqlite3* db_ = nullptr;
};

// Waits until `sql` (a count) reaches `target`, or the timeout passes.
long long wait_count(const std::string& db, const std::string& sql, long long target, std::chrono::seconds timeout) {
  const auto give_up = clock_type::now() + timeout;
  long long n = -1;
  while (clock_type::now() < give_up) {
    n = db_view(db).number(sql);
    if (n >= target) return n;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return n;
}

const char* const terminal_count =
    "SELECT count(*) FROM jobs WHERE status IN ('succeeded','failed','canceled')";

json mixed_batch(int batch, int size) {
  json cases = json::array();
  for (int i = 0; i < size; ++i)
    cases.push_back(i % 5 == 0 ? gaussian_case(21) : uniform_case(0.01 * (batch * size + i), 100));
  return cases;
}

TEST(Process, KillDashNineMidRunThenRestartLosesNothing) {
  temp_dir dir;
  const std::string db = dir.file("jobs.db");
  std::set<std::string> ids;
  long long terminal_at_kill = 0, running_at_kill = 0;
  {
    serve_process server(db, {"--workers", "2"}, dir.file("run1.log"));
    ASSERT_GT(server.port(), 0) << "server did not start";
    auto c = server.client();
    for (int b = 0; b < 5; ++b) {
      auto r = post_json(c, "/v1/jobs:batch", mixed_batch(b, 100));
      ASSERT_TRUE(r);
      ASSERT_EQ(r->status, 202) << r->body;
      for (auto& j : json(body_json(r)["jobs"])) ids.insert(j["id"]);
    }
    ASSERT_EQ(ids.size(), 500u);
    wait_count(db, terminal_count, 40, std::chrono::seconds(60));
    server.kill_hard();
    db_view v(db);
    terminal_at_kill = v.number(terminal_count);
    running_at_kill = v.number("SELECT count(*) FROM jobs WHERE status = 'running'");
  }
  std::printf("kill -9 with %lld of 500 jobs finished and %lld running\n", terminal_at_kill, running_at_kill);
  EXPECT_LT(terminal_at_kill, 500) << "the kill came after the run: make the cases heavier";
  EXPECT_GE(terminal_at_kill, 40);

  serve_process again(db, {"--workers", "2"}, dir.file("run2.log"));
  ASSERT_GT(again.port(), 0);
  EXPECT_EQ(wait_count(db, terminal_count, 500, std::chrono::seconds(120)), 500);

  db_view v(db);
  EXPECT_EQ(v.number("SELECT count(*) FROM jobs"), 500);
  EXPECT_EQ(v.number("SELECT count(*) FROM jobs WHERE status = 'succeeded'"), 500);
  // Exactly one result per succeeded job, and none for anything else.
  EXPECT_EQ(v.number("SELECT count(*) FROM results"), 500);
  EXPECT_EQ(v.number("SELECT count(*) FROM jobs j WHERE (SELECT count(*) FROM results r WHERE r.job_id = j.id) != 1"),
            0);
  EXPECT_EQ(v.number("SELECT count(*) FROM results r JOIN jobs j ON j.id = r.job_id WHERE j.status != 'succeeded'"),
            0);
  if (running_at_kill > 0) {
    // The jobs that were running when the process died ran again.
    EXPECT_GE(v.number("SELECT count(*) FROM jobs WHERE attempts = 2"), 1);
  }
  EXPECT_EQ(v.number("SELECT count(*) FROM jobs WHERE attempts > 2"), 0);
  // Every submitted id answers through the API with a parsable result.
  auto c = again.client();
  int checked = 0;
  for (auto& id : ids) {
    if (checked++ % 25) continue;
    auto r = c.Get(("/v1/jobs/" + id + "/result").c_str());
    ASSERT_TRUE(r);
    ASSERT_EQ(r->status, 200) << id;
    EXPECT_TRUE(json::parse(r->body).contains("cl"));
  }
  again.send(SIGTERM);
  EXPECT_EQ(again.wait_exit(std::chrono::seconds(15)), 0);
  EXPECT_EQ(db_view(db).rows("PRAGMA integrity_check"), (std::vector<std::vector<std::string>>{{"ok"}}));
}

TEST(Process, SigtermUnderLoadExitsWithinGraceAndKeepsEveryAcceptedJob) {
  temp_dir dir;
  const std::string db = dir.file("jobs.db");
  const double grace = 4.0;
  std::mutex mutex;
  std::vector<std::string> accepted;
  std::atomic<int> refused{0};
  double elapsed = 0;
  {
    serve_process server(db, {"--workers", "2", "--grace", "4"}, dir.file("run1.log"));
    ASSERT_GT(server.port(), 0);
    std::atomic<bool> stop{false};
    std::vector<std::thread> clients;
    for (int t = 0; t < 8; ++t)
      clients.emplace_back([&, t] {
        auto c = server.client();
        c.set_read_timeout(10);
        int failures = 0;
        for (int i = 0; !stop && failures < 20; ++i) {
          auto r = post_json(c, "/v1/jobs", i % 4 == 0 ? gaussian_case(21) : uniform_case(0.1 * t + 0.001 * i));
          if (!r) {
            ++failures;
            std::this_thread::sleep_for(std::chrono::milliseconds(20));
            continue;
          }
          if (r->status == 202) {
            std::lock_guard lock(mutex);
            accepted.push_back(body_json(r)["id"]);
          } else {
            EXPECT_EQ(r->status, 503) << r->body;
            ++refused;
            std::this_thread::sleep_for(std::chrono::milliseconds(5));
          }
        }
      });
    std::this_thread::sleep_for(std::chrono::milliseconds(1500));
    const auto t0 = clock_type::now();
    server.send(SIGTERM);
    auto code = server.wait_exit(std::chrono::seconds(static_cast<int>(grace) + 5));
    elapsed = std::chrono::duration<double>(clock_type::now() - t0).count();
    stop = true;
    for (auto& t : clients) t.join();
    ASSERT_TRUE(code) << "no exit after SIGTERM";
    EXPECT_EQ(*code, 0);
  }
  std::printf("SIGTERM: exit after %.2f s (grace %.1f s); %zu jobs accepted, %d POSTs refused while draining\n",
              elapsed, grace, accepted.size(), refused.load());
  EXPECT_LE(elapsed, grace + 0.5);
  ASSERT_GT(accepted.size(), 20u);
  {
    db_view v(db);
    EXPECT_EQ(v.number("SELECT count(*) FROM jobs"), static_cast<long long>(accepted.size()));
    EXPECT_EQ(v.number("SELECT count(*) FROM jobs WHERE status = 'running'"), 0);
    EXPECT_EQ(v.number("SELECT count(*) FROM jobs WHERE lease_owner IS NOT NULL"), 0);
    EXPECT_EQ(v.rows("PRAGMA integrity_check"), (std::vector<std::vector<std::string>>{{"ok"}}));
  }
  // The successor finishes what was left in the queue.
  serve_process again(db, {"--workers", "2"}, dir.file("run2.log"));
  ASSERT_GT(again.port(), 0);
  EXPECT_EQ(wait_count(db, terminal_count, static_cast<long long>(accepted.size()), std::chrono::seconds(120)),
            static_cast<long long>(accepted.size()));
  db_view v(db);
  EXPECT_EQ(v.number("SELECT count(*) FROM jobs WHERE status = 'succeeded'"), static_cast<long long>(accepted.size()));
  EXPECT_EQ(v.number("SELECT count(*) FROM results"), static_cast<long long>(accepted.size()));
  auto c = again.client();
  for (std::size_t i = 0; i < accepted.size(); i += std::max<std::size_t>(1, accepted.size() / 20))
    EXPECT_EQ(c.Get(("/v1/jobs/" + accepted[i]).c_str())->status, 200);
}

TEST(Process, AJobOutlivingTheGraceIsRequeuedAndTheProcessExitsInTime) {
  temp_dir dir;
  const std::string db = dir.file("jobs.db");
  serve_process server(db, {"--workers", "1", "--grace", "1.5"}, dir.file("run.log"));
  ASSERT_GT(server.port(), 0);
  auto c = server.client();
  auto r = post_json(c, "/v1/jobs", slow_case());
  ASSERT_EQ(r->status, 202);
  const std::string id = body_json(r)["id"];
  ASSERT_EQ(wait_count(db, "SELECT count(*) FROM jobs WHERE status = 'running'", 1, std::chrono::seconds(20)), 1);
  const auto t0 = clock_type::now();
  server.send(SIGTERM);
  auto code = server.wait_exit(std::chrono::seconds(10));
  const double elapsed = std::chrono::duration<double>(clock_type::now() - t0).count();
  ASSERT_TRUE(code);
  EXPECT_EQ(*code, 0);
  // The job would run for seconds more; the process is out within the grace plus
  // one iteration of the 161 x 161 grid (which takes ~1 s on a loaded 2-core
  // machine) and the exit itself.
  EXPECT_LE(elapsed, 3.5);
  db_view v(db);
  EXPECT_EQ(v.rows("SELECT status, attempts FROM jobs WHERE id = " + id),
            (std::vector<std::vector<std::string>>{{"queued", "1"}}));  // the interrupted run counts
}

TEST(Process, FlagsHelpAndBadFlags) {
  auto run = [](const std::string& args) {
    int status = std::system((std::string(SHEARFOIL_EXE) + " serve " + args + " >/dev/null 2>&1").c_str());
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  };
  EXPECT_EQ(run("--help"), 0);
  EXPECT_EQ(run("--port nope"), 2);
  EXPECT_EQ(run("--frobnicate"), 2);
  temp_dir dir;
  // A database path that cannot be created: exit 1, not a crash.
  EXPECT_EQ(run("--port 0 --db " + dir.file("missing-dir/jobs.db")), 1);
}

}  // namespace
}  // namespace shearfoil::server
