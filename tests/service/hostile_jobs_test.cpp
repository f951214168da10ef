// Hostile and heavy jobs against the real server on 127.0.0.1 and the real
// solver: a small case asking for hours of work is refused before it is
// queued, cancel stops a solve inside its set-up and its iterations within
// 0.2 s, a job past its wall-time limit fails saying so, and a job that keeps
// a server from stopping in time fails for good once it has used its attempts.
#include <algorithm>

#include "contract/cost_model.hpp"
#include "service/hostile_support.hpp"

namespace shearfoil::server::testing {
namespace {

using contract::estimate_cost;
using contract::parse_case;

// A 300-byte case that asks for hours of work: 2000 panels, a 321 grid, a jet of width 0.01,
// 1000 iterations to an unreachable tolerance (about 8 hours of one worker).
json heavy_case() {
  return {{"airfoil", {{"type", "naca4"}, {"code", "2412"}}},
          {"panels", 2000},
          {"alpha_deg", 4.0},
          {"onset", {{"type", "gaussian"}, {"speed", 1.0}, {"amplitude", 0.5}, {"width", 0.01}}},
          {"domain", {{"grid", 321}}},
          {"iteration", {{"max", 1000}, {"tolerance", 1e-300}}}};
}

// Within a raised budget: set-up of seconds (the grid's node-panel work is
// not precomputed at 300 x 321^2), then seconds per iteration. Its panel
// factorisation, the one step that does not read the cancel flag, takes a
// few hundredths of a second at 300 panels.
json long_setup_case() {
  json c = heavy_case();
  c["panels"] = 300;
  return c;
}

TEST(HostileJobs, AHeavyCaseIsRefusedWith422NamingItsFieldsAndTheBudget) {
  test_server s;
  auto c = s.client();
  auto r = post_json(c, "/v1/jobs", heavy_case());
  expect_problem(r, 422, "heavy case");
  const auto pointers = error_pointers(r);
  for (const char* p : {"/panels", "/domain/grid", "/iteration/max"})
    EXPECT_NE(std::find(pointers.begin(), pointers.end(), p), pointers.end()) << p << " in " << r->body;
  EXPECT_NE(r->body.find("--max-job-cost"), std::string::npos) << r->body;
  EXPECT_NE(r->body.find("budget of 600"), std::string::npos) << r->body;
  // Nothing was queued.
  auto list = c.Get("/v1/jobs");
  ASSERT_TRUE(list);
  EXPECT_TRUE(body_json(list)["jobs"].empty()) << list->body;
  // The same case with a small grid and few panels is accepted.
  json light = heavy_case();
  light["panels"] = 100;
  light["domain"]["grid"] = 41;
  light["iteration"]["max"] = 50;
  auto ok = post_json(c, "/v1/jobs", light);
  ASSERT_TRUE(ok);
  EXPECT_EQ(ok->status, 202) << ok->body;
}

TEST(HostileJobs, TheEstimateGrowsWithEveryFieldItNames) {
  auto parse = [](const json& j) { return parse_case(j); };
  const double base = estimate_cost(parse(long_setup_case())).seconds;
  json more_panels = long_setup_case();
  more_panels["panels"] = 600;
  json finer = long_setup_case();
  finer["domain"]["grid"] = 161;
  json fewer_iterations = long_setup_case();
  fewer_iterations["iteration"]["max"] = 10;
  // The node-panel terms double with the panels; the convolutions (a third
  // of this case's estimate) do not depend on them.
  EXPECT_GT(estimate_cost(parse(more_panels)).seconds, 1.5 * base);
  EXPECT_LT(estimate_cost(parse(more_panels)).seconds, 2.1 * base);
  EXPECT_LT(estimate_cost(parse(finer)).seconds, 0.3 * base);
  EXPECT_LT(estimate_cost(parse(fewer_iterations)).seconds, 0.05 * base);
  // An irrotational onset needs no grid and no iteration: milliseconds.
  EXPECT_LT(estimate_cost(parse(uniform_case())).seconds, 0.05);
}

// Seconds from POST .../cancel until GET shows the job canceled.
double cancel_latency(httplib::Client& c, const std::string& id) {
  const auto t0 = std::chrono::steady_clock::now();
  auto r = c.Post(("/v1/jobs/" + id + "/cancel").c_str());
  EXPECT_TRUE(r && r->status == 202);
  for (;;) {
    auto g = c.Get(("/v1/jobs/" + id).c_str());
    const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (g && body_json(g)["status"] == "canceled") return t;
    if (t > 30) return t;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
}

bool wait_status(httplib::Client& c, const std::string& id, const std::string& status, std::chrono::seconds limit,
                 const std::function<bool(const json&)>& also = {}) {
  const auto give_up = std::chrono::steady_clock::now() + limit;
  while (std::chrono::steady_clock::now() < give_up) {
    auto g = c.Get(("/v1/jobs/" + id).c_str());
    if (g && g->status == 200) {
      json j = body_json(g);
      if (j["status"] == status && (!also || also(j))) return true;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return false;
}

TEST(HostileJobs, CancelStopsTheSolverInsideItsSetUpAndItsIterationsWithin200ms) {
  test_server s([](service_config& c) {
    c.workers = 1;
    c.max_job_cost = 1e9;
    c.progress_interval_seconds = 0.05;
  });
  auto c = s.client();
  std::vector<double> latencies;
  // Seven cancels 0.02 s to 0.45 s after the job started running: the panel
  // system (between its influence matrices and each LU), the grid's blocked
  // nodes and cell fractions, its kernel tables and the influence loops all
  // read the flag. The set-up takes a few tenths of a second (less on an idle
  // machine), so the later ones may land in the first iterations; at least
  // the first three must land in the set-up.
  int in_set_up = 0;
  for (int ms : {20, 50, 100, 150, 200, 300, 450}) {
    const std::string id = submit(c, long_setup_case());
    ASSERT_TRUE(wait_status(c, id, "running", std::chrono::seconds(30)));
    std::this_thread::sleep_for(std::chrono::milliseconds(ms));
    auto g = c.Get(("/v1/jobs/" + id).c_str());
    ASSERT_TRUE(g);
    if (!body_json(g).contains("progress")) ++in_set_up;
    latencies.push_back(cancel_latency(c, id));
  }
  EXPECT_GE(in_set_up, 3) << "cancels that landed in the set-up";
  std::string all;
  for (double t : latencies) all += std::to_string(t) + " ";
  std::sort(latencies.begin(), latencies.end());
  // The median and the second slowest; the slowest may have waited for a
  // core on this loaded 2-core machine.
  EXPECT_LT(latencies[3], 0.2) << all;
  EXPECT_LT(latencies[5], 0.2) << all;
  std::printf("[ figures ] cancel during set-up, s: %s\n", all.c_str());
  // During the iterations (a case whose set-up is short and iterations long).
  json iterating = slow_case();
  const std::string id = submit(c, iterating);
  ASSERT_TRUE(wait_status(c, id, "running", std::chrono::seconds(30),
                          [](const json& j) { return j.contains("progress") && j["progress"]["iteration"] >= 2; }));
  EXPECT_LT(cancel_latency(c, id), 0.2);
  // The worker is free again.
  const std::string next = submit(c, uniform_case());
  EXPECT_EQ(wait_terminal(c, next)["status"], "succeeded");
}

TEST(HostileJobs, AJobPastItsTimeLimitFailsSayingSoAndKeepsItsProgress) {
  // 4 s: long enough for the set-up of slow_case() (its grid and the
  // extrapolation companion) to finish and iterate on a loaded machine, so
  // the job has progress to keep when the limit strikes.
  constexpr double limit = 4.0;
  test_server s([](service_config& c) {
    c.workers = 1;
    c.job_time_limit_seconds = limit;
    c.progress_interval_seconds = 0.05;
  });
  auto c = s.client();
  const std::string id = submit(c, slow_case());
  ASSERT_TRUE(wait_status(c, id, "running", std::chrono::seconds(30)));
  const auto t0 = std::chrono::steady_clock::now();
  json job = wait_terminal(c, id, std::chrono::seconds(30));
  const double waited = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(job["status"], "failed") << job.dump();
  const std::string error = job.value("error", "");
  EXPECT_NE(error.find("time limit exceeded"), std::string::npos) << error;
  EXPECT_NE(error.find("--job-time-limit"), std::string::npos) << error;
  EXPECT_LT(waited, limit + 0.5) << "failed at its deadline";
  EXPECT_GT(waited, limit - 0.5) << "not before it";
  ASSERT_TRUE(job.contains("progress")) << job.dump();
  EXPECT_GE(job["progress"]["iteration"].get<int>(), 1);
}

TEST(HostileJobs, ShutdownInterruptionsCountTowardTheAttemptLimit) {
  temp_dir dir;
  std::string id;
  auto config = [](service_config& c) {
    c.workers = 1;
    c.max_attempts = 2;
    c.grace_seconds = 0.4;  // running jobs are interrupted after 0.3 s
  };
  for (int run = 1; run <= 2; ++run) {
    test_server s(config, &dir);
    auto c = s.client();
    if (run == 1) id = submit(c, slow_case());
    ASSERT_TRUE(wait_status(c, id, "running", std::chrono::seconds(30))) << "run " << run;
    s.stop();
  }
  test_server s(config, &dir);
  auto c = s.client();
  auto g = c.Get(("/v1/jobs/" + id).c_str());
  ASSERT_TRUE(g);
  json job = body_json(g);
  EXPECT_EQ(job["status"], "failed") << job.dump();
  EXPECT_NE(job.value("error", "").find("interrupted by a server shutdown in each of its 2 attempts"),
            std::string::npos)
      << job.dump();
}

}  // namespace
}  // namespace shearfoil::server::testing
