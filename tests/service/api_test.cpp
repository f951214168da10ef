// The HTTP API against the real service (store, workers, HTTP server) bound
// to 127.0.0.1 on an ephemeral port, with its database in a temp dir: every
// job, result and operations route, success and error paths.
#include <gtest/gtest.h>
#include <sqlite3.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <set>

#include "contract/dat_file.hpp"
#include "service_test_support.hpp"
#include "xml_check.hpp"

namespace shearfoil::server {
namespace {

using namespace testing;

// `shearfoil solve` on the same case, as parsed JSON.
json solve_cli(const json& c, const temp_dir& dir) {
  const std::string path = dir.file("case.json");
  {
    std::ofstream(path) << c.dump();
  }
  std::string out;
  FILE* p = popen((std::string(SHEARFOIL_EXE) + " solve " + path).c_str(), "r");
  char buf[65536];
  std::size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
  pclose(p);
  return json::parse(out, nullptr, false);
}

TEST(Api, HealthReadinessAndMetrics) {
  test_server s;
  auto c = s.client();
  auto h = c.Get("/healthz");
  ASSERT_TRUE(h);
  EXPECT_EQ(h->status, 200);
  EXPECT_EQ(body_json(h)["status"], "ok");
  auto r = c.Get("/readyz");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200);
  auto m = c.Get("/metrics");
  ASSERT_TRUE(m);
  EXPECT_EQ(m->status, 200);
  EXPECT_NE(m->get_header_value("Content-Type").find("text/plain"), std::string::npos);
  for (const char* needle : {"shearfoil_jobs{status=\"queued\"}", "shearfoil_queue_depth", "shearfoil_solve_seconds_bucket",
                             "shearfoil_http_requests_total{route=\"/healthz\",method=\"GET\",code=\"200\"} 1"})
    EXPECT_NE(m->body.find(needle), std::string::npos) << needle;
}

TEST(Api, WebPageAndStaticAssetsWithContentTypes) {
  test_server s;
  auto c = s.client();
  auto root = c.Get("/");
  ASSERT_TRUE(root);
  EXPECT_EQ(root->status, 200);
  EXPECT_EQ(root->get_header_value("Content-Type"), "text/html; charset=utf-8");
  EXPECT_NE(root->body.find("<"), std::string::npos);
  auto index = c.Get("/index.html");
  ASSERT_TRUE(index);
  EXPECT_EQ(index->body, root->body);
  // Whatever else the page ships is served from web/ with its type.
  for (auto [path, type] : {std::pair{"/app.mjs", "text/javascript; charset=utf-8"},
                            std::pair{"/style.css", "text/css; charset=utf-8"}}) {
    auto r = c.Get(path);
    ASSERT_TRUE(r);
    if (r->status == 404) continue;  // the page may be organised differently
    EXPECT_EQ(r->status, 200) << path;
    EXPECT_EQ(r->get_header_value("Content-Type"), type) << path;
  }
  expect_problem(c.Get("/no-such-file.js"), 404, "missing asset");
  expect_problem(c.Get("/../schema/case.schema.json"), 404, "traversal");
  auto head = c.Head("/");
  ASSERT_TRUE(head);
  EXPECT_EQ(head->status, 200);
}

TEST(Api, SchemasAndOpenApiDocument) {
  test_server s;
  auto c = s.client();
  for (const char* path : {"/v1/schema/case", "/v1/schema/result"}) {
    auto r = c.Get(path);
    ASSERT_TRUE(r);
    EXPECT_EQ(r->status, 200) << path;
    EXPECT_EQ(r->get_header_value("Content-Type"), "application/schema+json");
    auto j = json::parse(r->body, nullptr, false);
    ASSERT_TRUE(j.is_object()) << path;
    EXPECT_TRUE(j.contains("$schema")) << path;
  }
  auto o = c.Get("/v1/openapi.yaml");
  ASSERT_TRUE(o);
  EXPECT_EQ(o->status, 200);
  EXPECT_EQ(o->get_header_value("Content-Type"), "application/yaml");
  EXPECT_NE(o->body.find("openapi: 3.0"), std::string::npos);
  for (const char* path : {"/v1/jobs:", "/v1/jobs:batch:", "/v1/jobs/{id}:", "/v1/jobs/{id}/result:",
                           "/v1/jobs/{id}/cp:", "/v1/jobs/{id}/cp.svg:", "/v1/jobs/{id}/shape.dat:", "/v1/jobs/{id}/cancel:",
                           "/v1/schema/case:", "/v1/schema/result:", "/v1/openapi.yaml:", "/healthz:",
                           "/readyz:", "/metrics:", "  /:", "/v1/jobs/{id}/table:", "/v1/jobs/{id}/plot.svg:",
                           "/v1/windfields:", "/v1/windfields/{id}:", "/v1/plots/cp.svg:", "/v1/plots/polar.svg:"})
    EXPECT_NE(o->body.find(path), std::string::npos) << path;
}

TEST(Api, SubmitRunAndReadTheResultWhichEqualsShearfoilSolve) {
  test_server s;
  auto c = s.client();
  const json the_case = uniform_case(4.0);
  auto r = post_json(c, "/v1/jobs", the_case);
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 202) << r->body;
  auto created = body_json(r);
  const std::string id = created["id"];
  EXPECT_EQ(r->get_header_value("Location"), "/v1/jobs/" + id);
  EXPECT_EQ(created["status"], "queued");
  EXPECT_EQ(created["links"]["self"], "/v1/jobs/" + id);
  EXPECT_EQ(created["links"]["result"], "/v1/jobs/" + id + "/result");

  auto job = wait_terminal(c, id);
  ASSERT_EQ(job["status"], "succeeded") << job.dump();
  EXPECT_EQ(job["attempts"], 1);
  for (const char* t : {"created_at", "started_at", "finished_at"}) EXPECT_TRUE(job[t].is_string()) << t;
  EXPECT_TRUE(job["case"].is_object());
  EXPECT_EQ(job["case"]["alpha_deg"], 4.0);

  auto g = c.Get(("/v1/jobs/" + id).c_str());
  ASSERT_TRUE(g);
  EXPECT_FALSE(g->has_header("Retry-After"));

  auto res = c.Get(("/v1/jobs/" + id + "/result").c_str());
  ASSERT_TRUE(res);
  ASSERT_EQ(res->status, 200);
  EXPECT_EQ(res->get_header_value("Content-Type"), "application/json");
  auto result = json::parse(res->body);
  EXPECT_DOUBLE_EQ(job["summary"]["cl"].get<double>(), result["cl"].get<double>());

  temp_dir dir;
  auto cli = solve_cli(the_case, dir);
  ASSERT_TRUE(cli.is_object());
  EXPECT_EQ(result, cli) << "the service's result differs from `shearfoil solve` on the same case";
}

TEST(Api, CpAsJsonCsvAndSvg) {
  test_server s;
  auto c = s.client();
  const std::string id = submit(c, uniform_case(2.0, 80));
  ASSERT_EQ(wait_terminal(c, id)["status"], "succeeded");
  auto result = json::parse(c.Get(("/v1/jobs/" + id + "/result").c_str())->body);

  auto cp = c.Get(("/v1/jobs/" + id + "/cp").c_str());
  ASSERT_TRUE(cp);
  ASSERT_EQ(cp->status, 200);
  auto cpj = json::parse(cp->body);
  EXPECT_EQ(cpj["upper"], result["surface"]["upper"]);
  EXPECT_EQ(cpj["lower"], result["surface"]["lower"]);

  auto check_csv = [&](const httplib::Result& r) {
    ASSERT_TRUE(r);
    ASSERT_EQ(r->status, 200);
    EXPECT_EQ(r->get_header_value("Content-Type"), "text/csv; charset=utf-8");
    std::istringstream in(r->body);
    std::string line;
    std::getline(in, line);
    EXPECT_EQ(line, "surface,x,y,cp\r");
    std::size_t upper = 0, lower = 0;
    while (std::getline(in, line)) {
      std::stringstream ss(line);
      std::string surface, x, y, v;
      std::getline(ss, surface, ',');
      std::getline(ss, x, ',');
      std::getline(ss, y, ',');
      std::getline(ss, v, '\r');
      auto& arr = result["surface"][surface]["cp"];
      std::size_t k = surface == "upper" ? upper++ : lower++;
      ASSERT_LT(k, arr.size());
      EXPECT_EQ(std::stod(v), arr[k].get<double>());
    }
    EXPECT_EQ(upper, result["surface"]["upper"]["cp"].size());
    EXPECT_EQ(lower, result["surface"]["lower"]["cp"].size());
  };
  check_csv(c.Get(("/v1/jobs/" + id + "/cp?format=csv").c_str()));
  check_csv(c.Get(("/v1/jobs/" + id + "/cp").c_str(), httplib::Headers{{"Accept", "text/csv"}}));
  expect_problem(c.Get(("/v1/jobs/" + id + "/cp?format=xml").c_str()), 400, "bad format");

  auto svg = c.Get(("/v1/jobs/" + id + "/cp.svg").c_str());
  ASSERT_TRUE(svg);
  ASSERT_EQ(svg->status, 200);
  EXPECT_EQ(svg->get_header_value("Content-Type"), "image/svg+xml");
  auto doc = parse_xml(svg->body);
  EXPECT_TRUE(doc.error.empty()) << doc.error;
  EXPECT_EQ(doc.elements.at(0).name, "svg");
}

// The boundary layers of a viscous job: the JSON is the result's viscous
// object, the CSV has one row per station of each side with the result's
// numbers (shortest round-trip text, so equal exactly); an inviscid job
// answers 404 not-viscous, a sweep 404 not-a-single-case.
TEST(Api, BoundaryLayersAsJsonAndCsv) {
  test_server s;
  auto c = s.client();
  json viscous = uniform_case(2.0, 120);
  viscous["viscous"] = {{"reynolds", 1e6}, {"coupling", "none"}};
  const std::string id = submit(c, viscous);
  ASSERT_EQ(wait_terminal(c, id)["status"], "succeeded");
  const json result = json::parse(c.Get(("/v1/jobs/" + id + "/result").c_str())->body);
  ASSERT_TRUE(result.contains("viscous"));
  const json& v = result["viscous"];

  auto bl = c.Get(("/v1/jobs/" + id + "/bl").c_str());
  ASSERT_TRUE(bl);
  ASSERT_EQ(bl->status, 200) << bl->body;
  const json blj = json::parse(bl->body);
  EXPECT_EQ(blj["id"], id);
  EXPECT_EQ(blj["upper"], v["upper"]);
  EXPECT_EQ(blj["lower"], v["lower"]);
  EXPECT_EQ(blj["cd"], v["cd"]);
  EXPECT_EQ(blj["transition"], v["transition"]);

  auto check_csv = [&](const httplib::Result& r) {
    ASSERT_TRUE(r);
    ASSERT_EQ(r->status, 200);
    EXPECT_EQ(r->get_header_value("Content-Type"), "text/csv; charset=utf-8");
    std::istringstream in(r->body);
    std::string line;
    std::getline(in, line);
    EXPECT_EQ(line, "surface,x,s,ue,dstar,theta,h,cf,n,state");
    std::size_t upper = 0, lower = 0;
    while (std::getline(in, line)) {
      std::stringstream ss(line);
      std::vector<std::string> cells;
      for (std::string cell; std::getline(ss, cell, ',');) cells.push_back(cell);
      ASSERT_EQ(cells.size(), 10u) << line;
      const json& side = v[cells[0]];
      const std::size_t k = cells[0] == "upper" ? upper++ : lower++;
      ASSERT_LT(k, side["x"].size());
      EXPECT_EQ(std::stod(cells[4]), side["dstar"][k].get<double>());
      EXPECT_EQ(std::stod(cells[7]), side["cf"][k].get<double>());
      EXPECT_EQ(cells[9], side["state"][k].get<std::string>());
    }
    EXPECT_EQ(upper, v["upper"]["x"].size());
    EXPECT_EQ(lower, v["lower"]["x"].size());
    EXPECT_GT(upper, 40u);
  };
  check_csv(c.Get(("/v1/jobs/" + id + "/bl?format=csv").c_str()));
  check_csv(c.Get(("/v1/jobs/" + id + "/bl").c_str(), httplib::Headers{{"Accept", "text/csv"}}));
  expect_problem(c.Get(("/v1/jobs/" + id + "/bl?format=xml").c_str()), 400, "bad format");

  const std::string inviscid = submit(c, uniform_case(2.0, 80));
  ASSERT_EQ(wait_terminal(c, inviscid)["status"], "succeeded");
  expect_problem(c.Get(("/v1/jobs/" + inviscid + "/bl").c_str()), 404, "inviscid job");
  json polar = uniform_case(0.0, 80);
  polar.erase("alpha_deg");
  polar["sweep"] = {{"type", "polar"}, {"alpha_deg", {0, 2}}};
  const std::string sweep = submit(c, polar);
  ASSERT_EQ(wait_terminal(c, sweep)["status"], "succeeded");
  expect_problem(c.Get(("/v1/jobs/" + sweep + "/bl").c_str()), 404, "sweep");
  expect_problem(c.Get("/v1/jobs/999999/bl"), 404, "no such job");
}

// The paneled shape as a Selig .dat: it reads back through the case's own
// .dat parser as the result's panel nodes, trailing edge -> upper -> leading
// edge -> lower -> trailing edge, to the 8 decimals written. The finished
// job's progress is its last iteration, the summary's count.
TEST(Api, ShapeDatAndFinalProgressOfASucceededJob) {
  test_server s;
  auto c = s.client();
  const std::string rotational = submit(c, gaussian_case());
  auto done = wait_terminal(c, rotational);
  ASSERT_EQ(done["status"], "succeeded") << done.dump();
  ASSERT_GT(done["summary"]["iterations"].get<int>(), 1) << done.dump();
  ASSERT_TRUE(done["progress"].is_object()) << done.dump();
  EXPECT_EQ(done["progress"]["iteration"], done["summary"]["iterations"]) << done.dump();

  const std::string id = submit(c, uniform_case(2.0, 80));
  ASSERT_EQ(wait_terminal(c, id)["status"], "succeeded");
  auto result = json::parse(c.Get(("/v1/jobs/" + id + "/result").c_str())->body);

  auto r = c.Get(("/v1/jobs/" + id + "/shape.dat").c_str());
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 200) << r->body;
  EXPECT_EQ(r->get_header_value("Content-Type"), "text/plain; charset=utf-8");
  auto dat = contract::parse_dat(r->body);
  ASSERT_TRUE(dat.error.empty()) << dat.error;
  EXPECT_FALSE(dat.lednicer);
  EXPECT_EQ(dat.name.substr(0, 9), "NACA 2412") << dat.name;
  const json& nx = result["panels"]["nodes_x"];
  const json& ny = result["panels"]["nodes_y"];
  ASSERT_EQ(dat.points.size(), nx.size());
  const std::size_t n = nx.size();
  for (std::size_t k = 0; k < n; ++k) {
    EXPECT_NEAR(dat.points[k].x, nx[n - 1 - k].get<double>(), 5e-9) << k;
    EXPECT_NEAR(dat.points[k].y, ny[n - 1 - k].get<double>(), 5e-9) << k;
  }
  EXPECT_GT(dat.points[1].y, 0.0);      // the upper surface comes first
  EXPECT_LT(dat.points[n - 2].y, 0.0);  // the lower surface last
  expect_problem(c.Get("/v1/jobs/999/shape.dat"), 404, "shape of a missing job");

  // Listed and fetched jobs name their case in one line.
  auto listed = json::parse(c.Get("/v1/jobs?limit=10")->body);
  bool seen = false;
  for (const auto& j : listed["jobs"]) {
    if (j["id"] != id) continue;
    seen = true;
    EXPECT_EQ(j["description"], "NACA 2412 \xC2\xB7 uniform \xC2\xB7 \xCE\xB1 2\xC2\xB0");
  }
  EXPECT_TRUE(seen);
  EXPECT_EQ(json::parse(c.Get(("/v1/jobs/" + id).c_str())->body)["description"],
            "NACA 2412 \xC2\xB7 uniform \xC2\xB7 \xCE\xB1 2\xC2\xB0");
}

// A solve that iterates every 5 ms until canceled, reporting progress: the
// real solver's long cases spend most of their time in set-up, before the
// first iteration, which makes "cancel at the next iteration" slow to observe.
solver::solve_result iterate_until_canceled(const solver::solve_case&, const solver::solve_control& c) {
  for (int i = 1; i < 20000; ++i) {
    if (c.cancel && c.cancel->load()) {
      solver::solve_result r;
      r.status = solver::solve_status::canceled;
      return r;
    }
    if (c.progress) c.progress(i, 1.0 / i);
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return {};
}

TEST(Api, ProgressRetryAfterAndCancelOfARunningJob) {
  std::atomic<bool> fake{true};
  service_hooks hooks;
  hooks.solve = [&](const solver::solve_case& k, const solver::solve_control& c) {
    return fake ? iterate_until_canceled(k, c) : solver::solve(k, c);
  };
  test_server s([](service_config& c) { c.workers = 1; c.progress_interval_seconds = 0.02; }, nullptr, hooks);
  auto c = s.client();
  const std::string id = submit(c, uniform_case());
  json job;
  bool saw_progress = false;
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (std::chrono::steady_clock::now() < give_up) {
    auto r = c.Get(("/v1/jobs/" + id).c_str());
    ASSERT_TRUE(r);
    job = json::parse(r->body);
    if (job["status"] == "running" || job["status"] == "queued") {
      EXPECT_EQ(r->get_header_value("Retry-After"), "1");
    }
    if (job.contains("progress") && job["progress"]["iteration"].get<int>() >= 3) {
      saw_progress = true;
      EXPECT_TRUE(job["progress"]["residual"].is_number());
      EXPECT_EQ(job["progress"]["max_iterations"], 100);
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_TRUE(saw_progress) << job.dump();
  EXPECT_EQ(job["status"], "running");
  auto notready = c.Get(("/v1/jobs/" + id + "/result").c_str());
  expect_problem(notready, 409, "result while running");
  EXPECT_EQ(body_json(notready)["job_status"], "running");
  EXPECT_EQ(notready->get_header_value("Retry-After"), "1");
  expect_problem(c.Delete(("/v1/jobs/" + id).c_str()), 409, "delete while running");

  const auto t0 = std::chrono::steady_clock::now();
  auto cancel = c.Post(("/v1/jobs/" + id + "/cancel").c_str());
  ASSERT_TRUE(cancel);
  EXPECT_EQ(cancel->status, 202) << cancel->body;
  EXPECT_EQ(body_json(cancel)["cancel_requested"], true);
  auto done = wait_terminal(c, id, std::chrono::seconds(20));
  EXPECT_EQ(done["status"], "canceled");
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(2));  // at its next iteration
  auto gone = c.Get(("/v1/jobs/" + id + "/result").c_str());
  expect_problem(gone, 409, "result of canceled");
  EXPECT_EQ(body_json(gone)["job_status"], "canceled");
  // The worker is free for the next job (the real solver this time).
  fake = false;
  const std::string next = submit(c, uniform_case());
  EXPECT_EQ(wait_terminal(c, next)["status"], "succeeded");
}

TEST(Api, ARotationalCaseIsRunningWithRetryAfterThenSucceeds) {
  test_server s([](service_config& c) { c.workers = 1; c.progress_interval_seconds = 0.02; });
  auto c = s.client();
  json the_case = gaussian_case(101);  // seconds of set-up before the iteration
  const std::string id = submit(c, the_case);
  bool saw_running = false;
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  json job;
  while (std::chrono::steady_clock::now() < give_up) {
    auto r = c.Get(("/v1/jobs/" + id).c_str());
    ASSERT_TRUE(r);
    job = json::parse(r->body);
    if (job["status"] == "running") {
      saw_running = true;
      EXPECT_EQ(r->get_header_value("Retry-After"), "1");
      EXPECT_TRUE(job["started_at"].is_string());
    }
    if (job["status"] != "queued" && job["status"] != "running") break;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  // A solver fast enough to finish between two polls would not be wrong.
  if (!saw_running) std::printf("note: the rotational case finished between two polls\n");
  ASSERT_EQ(job["status"], "succeeded") << job.dump();
  EXPECT_GT(job["summary"]["iterations"].get<int>(), 1);
  auto result = json::parse(c.Get(("/v1/jobs/" + id + "/result").c_str())->body);
  EXPECT_EQ(result["iterations"], job["summary"]["iterations"]);
  EXPECT_FALSE(result["residual_history"].empty());
}

TEST(Api, QueuedJobsCancelAtOnceAndFinishedJobsCanBeDeleted) {
  test_server s([](service_config& c) { c.workers = 0; });
  auto c = s.client();
  const std::string id = submit(c, uniform_case());
  auto notready = c.Get(("/v1/jobs/" + id + "/result").c_str());
  expect_problem(notready, 409, "result while queued");
  EXPECT_EQ(body_json(notready)["job_status"], "queued");
  EXPECT_EQ(c.Get(("/v1/jobs/" + id).c_str())->get_header_value("Retry-After"), "1");

  auto cancel = c.Post(("/v1/jobs/" + id + "/cancel").c_str());  // no body, no Content-Length
  ASSERT_TRUE(cancel);
  EXPECT_EQ(cancel->status, 200) << cancel->body;
  EXPECT_EQ(body_json(cancel)["status"], "canceled");
  auto again = c.Post(("/v1/jobs/" + id + "/cancel").c_str(), "", "application/json");
  ASSERT_TRUE(again);
  EXPECT_EQ(again->status, 200);

  auto del = c.Delete(("/v1/jobs/" + id).c_str());
  ASSERT_TRUE(del);
  EXPECT_EQ(del->status, 204);
  expect_problem(c.Get(("/v1/jobs/" + id).c_str()), 404, "deleted job");
  expect_problem(c.Delete(("/v1/jobs/" + id).c_str()), 404, "deleted twice");
  expect_problem(c.Post(("/v1/jobs/" + id + "/cancel").c_str()), 404, "cancel deleted");
}

TEST(Api, FinishedJobsCannotBeCanceledAndFailuresCarryTheReason) {
  test_server s([](service_config& c) { c.workers = 1; });
  auto c = s.client();
  // A valid case whose points the solver refuses (not in Selig order): the
  // job fails, the worker survives and runs the next job.
  const json bad = {{"airfoil",
                     {{"type", "coordinates"},
                      {"points", {{1, 0}, {0.5, 0.1}, {0.3, -0.2}, {0, 0}, {0.5, -0.1}, {0.2, 0.3}, {1, 0}}}}},
                    {"onset", {{"type", "uniform"}, {"speed", 1}}}};
  const std::string failed = submit(c, bad);
  auto f = wait_terminal(c, failed);
  EXPECT_EQ(f["status"], "failed");
  EXPECT_NE(f.value("error", "").find("bad_geometry"), std::string::npos) << f.dump();
  auto fr = c.Get(("/v1/jobs/" + failed + "/result").c_str());
  expect_problem(fr, 409, "result of failed");
  EXPECT_EQ(body_json(fr)["job_status"], "failed");

  const std::string ok = submit(c, uniform_case());
  ASSERT_EQ(wait_terminal(c, ok)["status"], "succeeded");
  auto cancel = c.Post(("/v1/jobs/" + ok + "/cancel").c_str());
  expect_problem(cancel, 409, "cancel finished");
  EXPECT_EQ(body_json(cancel)["job_status"], "succeeded");
}

TEST(Api, BadInputAnswersProblemJsonAndCreatesNoJob) {
  test_server s([](service_config& c) {
    c.workers = 0;
    c.max_body = 4096;
  });
  auto c = s.client();
  auto r = c.Post("/v1/jobs", "{\"airfoil\": ", "application/json");
  expect_problem(r, 400, "malformed");
  r = c.Post("/v1/jobs", "", "application/json");
  expect_problem(r, 400, "empty body");
  r = c.Post("/v1/jobs", std::string(100, '[') + std::string(100, ']'), "application/json");
  expect_problem(r, 400, "deep nesting");

  json wrong_type = uniform_case();
  wrong_type["panels"] = "many";
  r = post_json(c, "/v1/jobs", wrong_type);
  expect_problem(r, 422, "wrong type");
  EXPECT_EQ(error_pointers(r), std::vector<std::string>{"/panels"});

  json missing = uniform_case();
  missing.erase("onset");
  r = post_json(c, "/v1/jobs", missing);
  expect_problem(r, 422, "missing required");
  auto ptrs = error_pointers(r);
  ASSERT_FALSE(ptrs.empty());
  EXPECT_NE(r->body.find("onset"), std::string::npos) << r->body;

  json out_of_range = uniform_case();
  out_of_range["control_point"] = 0.4;
  out_of_range["onset"]["speed"] = -2;
  r = post_json(c, "/v1/jobs", out_of_range);
  expect_problem(r, 422, "out of range");
  ptrs = error_pointers(r);
  std::sort(ptrs.begin(), ptrs.end());
  EXPECT_EQ(ptrs, (std::vector<std::string>{"/control_point", "/onset/speed"}));
  auto body = body_json(r);
  for (auto& e : body["errors"]) EXPECT_FALSE(e["message"].get<std::string>().empty());

  json odd = uniform_case();
  odd["panels"] = 101;
  expect_problem(post_json(c, "/v1/jobs", odd), 422, "odd panels");
  expect_problem(post_json(c, "/v1/jobs", json::array()), 422, "not an object");

  json big = uniform_case();
  big["name"] = std::string(5000, 'x');
  r = post_json(c, "/v1/jobs", big);
  expect_problem(r, 413, "too large");

  expect_problem(post_json(c, "/v1/jobs?priority=abc", uniform_case()), 400, "bad priority");
  json bad_priority = uniform_case();
  bad_priority["priority"] = 1000;
  r = post_json(c, "/v1/jobs", bad_priority);
  expect_problem(r, 422, "priority range");
  EXPECT_EQ(error_pointers(r), std::vector<std::string>{"/priority"});

  expect_problem(c.Post("/v1/jobs", httplib::Headers{{"Idempotency-Key", std::string(300, 'k')}},
                        uniform_case().dump(), "application/json"),
                 400, "long key");

  EXPECT_EQ(s.store().counts()[job_status::queued], 0);
  auto list = c.Get("/v1/jobs");
  EXPECT_EQ(body_json(list)["jobs"].size(), 0u);
}

TEST(Api, ACaseIsJsonWhateverTheClientCallsIt) {
  test_server s([](service_config& c) { c.workers = 0; });
  auto c = s.client();
  // `curl -d` sends application/x-www-form-urlencoded; a 20 kB batch must not
  // meet httplib's 8 KiB form limit.
  json batch = json::array();
  for (int i = 0; i < 150; ++i) batch.push_back(uniform_case(0.01 * i));
  ASSERT_GT(batch.dump().size(), 16000u);
  auto r = c.Post("/v1/jobs:batch", batch.dump(), "application/x-www-form-urlencoded");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 202) << r->body;
  r = c.Post("/v1/jobs", uniform_case().dump(), "text/plain");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 202) << r->body;
  httplib::MultipartFormDataItems items = {{"case", uniform_case().dump(), "case.json", "application/json"}};
  expect_problem(c.Post("/v1/jobs", items), 415, "multipart");
  EXPECT_EQ(c.Get("/healthz")->status, 200);  // the connection state survived
  EXPECT_EQ(s.store().counts()[job_status::queued], 151);
}

TEST(Api, UnknownJobsPathsAndMethods) {
  test_server s([](service_config& c) { c.workers = 0; });
  auto c = s.client();
  for (const char* p : {"/v1/jobs/999", "/v1/jobs/abc", "/v1/jobs/999/result", "/v1/jobs/999/cp",
                        "/v1/jobs/999/cp.svg", "/v1/jobs/0", "/v1/jobs/-1"})
    expect_problem(c.Get(p), 404, p);
  expect_problem(c.Get("/v1/nothing"), 404, "unknown route");
  expect_problem(c.Get("/v1/jobs/1/unknown"), 404, "unknown sub-resource");

  auto r = c.Delete("/v1/jobs");
  expect_problem(r, 405, "DELETE /v1/jobs");
  EXPECT_EQ(r->get_header_value("Allow"), "GET, HEAD, POST");
  r = c.Put("/v1/jobs/1", "{}", "application/json");
  expect_problem(r, 405, "PUT job");
  EXPECT_EQ(r->get_header_value("Allow"), "GET, HEAD, DELETE");
  r = c.Get("/v1/jobs:batch");
  expect_problem(r, 405, "GET batch");
  expect_problem(c.Get("/v1/jobs/1/cancel"), 405, "GET cancel");
  expect_problem(c.Post("/healthz", "", "text/plain"), 405, "POST healthz");
  expect_problem(c.Patch("/v1/jobs/1", "{}", "application/json"), 405, "PATCH");
  auto o = c.Options("/v1/jobs");
  ASSERT_TRUE(o);
  EXPECT_EQ(o->status, 204);
  EXPECT_NE(o->get_header_value("Allow").find("POST"), std::string::npos);
}

TEST(Api, BearerTokenGuardsMutatingRequests) {
  test_server s([](service_config& c) {
    c.workers = 0;
    c.api_token = "t0ken";
  });
  auto c = s.client();
  auto r = post_json(c, "/v1/jobs", uniform_case());
  expect_problem(r, 401, "no token");
  EXPECT_NE(r->get_header_value("WWW-Authenticate").find("Bearer"), std::string::npos);
  expect_problem(post_json(c, "/v1/jobs", uniform_case(), json_headers("wrong")), 401, "wrong token");
  expect_problem(post_json(c, "/v1/jobs", uniform_case(), {{"Authorization", "t0ken"}}), 401, "no scheme");
  r = post_json(c, "/v1/jobs", uniform_case(), json_headers("t0ken"));
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 202);
  const std::string id = body_json(r)["id"];
  // Reads need no token.
  EXPECT_EQ(c.Get(("/v1/jobs/" + id).c_str())->status, 200);
  EXPECT_EQ(c.Get("/v1/jobs")->status, 200);
  expect_problem(c.Post(("/v1/jobs/" + id + "/cancel").c_str()), 401, "cancel without token");
  EXPECT_EQ(c.Post(("/v1/jobs/" + id + "/cancel").c_str(), json_headers("t0ken"), "", "application/json")->status,
            200);
  expect_problem(c.Delete(("/v1/jobs/" + id).c_str()), 401, "delete without token");
  EXPECT_EQ(c.Delete(("/v1/jobs/" + id).c_str(), json_headers("t0ken"))->status, 204);
  expect_problem(post_json(c, "/v1/jobs:batch", json::array({uniform_case()})), 401, "batch without token");
}

TEST(Api, DrainingRefusesNewWorkButStillAnswersReads) {
  test_server s([](service_config& c) { c.workers = 0; });
  auto c = s.client();
  const std::string id = submit(c, uniform_case());
  s.app().begin_draining();
  auto r = post_json(c, "/v1/jobs", uniform_case());
  expect_problem(r, 503, "draining");
  EXPECT_TRUE(r->has_header("Retry-After"));
  expect_problem(c.Get("/readyz"), 503, "readyz draining");
  EXPECT_EQ(c.Get("/healthz")->status, 200);
  EXPECT_EQ(c.Get(("/v1/jobs/" + id).c_str())->status, 200);
}

TEST(Api, IdempotencyKeyReplaysTheSameJobOrConflicts) {
  test_server s([](service_config& c) { c.workers = 0; });
  auto c = s.client();
  httplib::Headers key{{"Idempotency-Key", "order-42"}};
  auto first = post_json(c, "/v1/jobs", uniform_case(3.0), key);
  ASSERT_TRUE(first);
  ASSERT_EQ(first->status, 202);
  // The same JSON written differently is the same body.
  auto same = c.Post("/v1/jobs", key, "  " + uniform_case(3.0).dump(2), "application/json");
  ASSERT_TRUE(same);
  EXPECT_EQ(same->status, 200) << same->body;
  EXPECT_EQ(body_json(same)["id"], body_json(first)["id"]);
  EXPECT_EQ(same->get_header_value("Location"), first->get_header_value("Location"));
  EXPECT_EQ(same->get_header_value("Idempotent-Replayed"), "true");
  auto other = post_json(c, "/v1/jobs", uniform_case(5.0), key);
  expect_problem(other, 409, "different body");
  EXPECT_EQ(s.store().counts()[job_status::queued], 1);
}

TEST(Api, BatchIsAllOrNothing) {
  test_server s([](service_config& c) { c.workers = 0; });
  auto c = s.client();
  auto r = post_json(c, "/v1/jobs:batch", json::array({uniform_case(1), uniform_case(2), gaussian_case()}));
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 202) << r->body;
  auto jobs = body_json(r)["jobs"];
  ASSERT_EQ(jobs.size(), 3u);
  for (auto& j : jobs) {
    EXPECT_EQ(j["status"], "queued");
    EXPECT_EQ(c.Get(j["links"]["self"].get<std::string>().c_str())->status, 200);
  }
  json bad = uniform_case();
  bad["panels"] = 3;
  r = post_json(c, "/v1/jobs:batch", json::array({uniform_case(), bad, uniform_case()}));
  expect_problem(r, 422, "one bad case");
  EXPECT_EQ(error_pointers(r), std::vector<std::string>{"/1/panels"});
  expect_problem(post_json(c, "/v1/jobs:batch", uniform_case()), 422, "not an array");
  expect_problem(post_json(c, "/v1/jobs:batch", json::array()), 422, "empty");
  expect_problem(c.Post("/v1/jobs:batch", "[{]", "application/json"), 400, "malformed batch");
  EXPECT_EQ(s.store().counts()[job_status::queued], 3);
}

TEST(Api, PaginationVisitsEveryJobOnceNewestFirst) {
  test_server s([](service_config& c) { c.workers = 0; });
  auto c = s.client();
  std::vector<std::string> submitted;
  for (int b = 0; b < 3; ++b) {
    json batch = json::array();
    for (int i = 0; i < 77; ++i) batch.push_back(uniform_case(0.1 * i));
    auto r = post_json(c, "/v1/jobs:batch", batch);
    ASSERT_TRUE(r);
    ASSERT_EQ(r->status, 202) << r->body;
    for (auto& j : json(body_json(r)["jobs"])) submitted.push_back(j["id"]);
  }
  // Cancel a few so that a status filter has something to filter.
  ASSERT_EQ(submitted.size(), 231u);
  std::set<std::string> canceled;
  for (int i = 0; i < 231; i += 10) {
    c.Post(("/v1/jobs/" + submitted[i] + "/cancel").c_str());
    canceled.insert(submitted[i]);
  }
  auto walk = [&](const std::string& query) {
    std::vector<std::string> seen;
    std::string cursor;
    for (int pages = 0; pages < 100; ++pages) {
      std::string url = "/v1/jobs?limit=50" + query + (cursor.empty() ? "" : "&cursor=" + cursor);
      auto r = c.Get(url.c_str());
      EXPECT_EQ(r->status, 200) << r->body;
      auto page = json::parse(r->body);
      EXPECT_LE(page["jobs"].size(), 50u);
      for (auto& j : page["jobs"]) seen.push_back(j["id"]);
      if (!page.contains("next_cursor")) break;
      cursor = page["next_cursor"];
    }
    return seen;
  };
  auto all = walk("");
  ASSERT_EQ(all.size(), submitted.size());
  EXPECT_EQ(std::set<std::string>(all.begin(), all.end()).size(), all.size());
  std::vector<std::string> newest_first(submitted.rbegin(), submitted.rend());
  EXPECT_EQ(all, newest_first);
  auto only_canceled = walk("&status=canceled");
  EXPECT_EQ(std::set<std::string>(only_canceled.begin(), only_canceled.end()), canceled);
  EXPECT_EQ(only_canceled.size(), canceled.size());

  expect_problem(c.Get("/v1/jobs?limit=0"), 400, "limit 0");
  expect_problem(c.Get("/v1/jobs?limit=1000"), 400, "limit 1000");
  expect_problem(c.Get("/v1/jobs?status=done"), 400, "bad status");
  expect_problem(c.Get("/v1/jobs?cursor=not-a-cursor"), 400, "bad cursor");
}

TEST(Api, PriorityFromTheCaseOrTheQuery) {
  test_server s([](service_config& c) { c.workers = 0; });
  auto c = s.client();
  json with = uniform_case();
  with["priority"] = 7;
  auto a = submit(c, with);
  auto r = post_json(c, "/v1/jobs?priority=-4", uniform_case());
  ASSERT_EQ(r->status, 202);
  auto b = body_json(r)["id"].get<std::string>();
  EXPECT_EQ(body_json(c.Get(("/v1/jobs/" + a).c_str()))["priority"], 7);
  EXPECT_EQ(body_json(c.Get(("/v1/jobs/" + b).c_str()))["priority"], -4);
  EXPECT_EQ(body_json(c.Get(("/v1/jobs/" + b).c_str()))["case"]["priority"], -4);
  // The store hands out the higher priority first.
  auto first = s.store().claim("test", 1000);
  ASSERT_TRUE(first);
  EXPECT_EQ(std::to_string(first->id), a);
}

TEST(Api, LongPollReturnsWhenTheJobFinishes) {
  test_server s([](service_config& c) { c.workers = 1; });
  auto c = s.client();
  const std::string id = submit(c, gaussian_case());
  auto r = c.Get(("/v1/jobs/" + id + "?wait=20").c_str());
  ASSERT_TRUE(r);
  EXPECT_EQ(body_json(r)["status"], "succeeded") << r->body;
  expect_problem(c.Get(("/v1/jobs/" + id + "?wait=99").c_str()), 400, "wait too long");
}

TEST(Api, DatabaseLockedAnswers503WithRetryAfter) {
  SKIP_UNLESS_SQLITE();
  temp_dir dir;
  test_server s([](service_config& c) { c.workers = 0; c.busy_timeout_ms = 100; }, &dir);
  auto c = s.client();
  sqlite3* other = nullptr;
  ASSERT_EQ(sqlite3_open(dir.file("jobs.db").c_str(), &other), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(other, "BEGIN IMMEDIATE", nullptr, nullptr, nullptr), SQLITE_OK);
  auto r = post_json(c, "/v1/jobs", uniform_case());
  expect_problem(r, 503, "locked");
  EXPECT_EQ(r->get_header_value("Retry-After"), "1");
  expect_problem(c.Get("/readyz"), 503, "readyz locked");
  EXPECT_EQ(c.Get("/v1/jobs")->status, 200);  // reads go on (WAL)
  sqlite3_exec(other, "ROLLBACK", nullptr, nullptr, nullptr);
  sqlite3_close(other);
  EXPECT_EQ(post_json(c, "/v1/jobs", uniform_case())->status, 202);
  EXPECT_EQ(c.Get("/readyz")->status, 200);
}

TEST(Api, TheWalIsCheckpointedInTheBackground) {
  SKIP_UNLESS_SQLITE();
  temp_dir dir;
  test_server s([](service_config& c) { c.workers = 2; }, &dir);
  auto c = s.client();
  json batch = json::array();
  for (int i = 0; i < 300; ++i) batch.push_back(uniform_case(0.01 * i));
  ASSERT_EQ(post_json(c, "/v1/jobs:batch", batch)->status, 202);
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (s.store().counts()[job_status::succeeded] < 300 && std::chrono::steady_clock::now() < give_up)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  ASSERT_EQ(s.store().counts()[job_status::succeeded], 300);
  std::this_thread::sleep_for(std::chrono::milliseconds(800));
  // SQLite's own checkpoint is off on the commit path; without the background
  // one every result would still sit in the -wal file and the database file
  // would hold only the schema.
  const auto db_size = fs::file_size(dir.file("jobs.db"));
  std::size_t results_bytes = 0;
  for (int id = 1; id <= 300; id += 30) results_bytes += s.store().result(id)->size() * 30;
  EXPECT_GT(db_size, results_bytes / 2) << "database file " << db_size << " bytes, results ~" << results_bytes;
}

TEST(Api, OneServerPerDatabaseFile) {
  SKIP_UNLESS_SQLITE();
  temp_dir dir;
  test_server first([](service_config& c) { c.workers = 0; }, &dir);
  service_config cfg = first.config();
  service_app second(cfg);
  EXPECT_THROW(second.start(), std::runtime_error);
}

// POSTs `body` to 127.0.0.1:port from the local address `from` (another
// loopback address: another client to the server); returns the response
// body, empty when the exchange failed.
std::string post_from(const char* from, int port, const std::string& path, const std::string& body) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0) return {};
  timeval tv{30, 0};
  ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  sockaddr_in local{};
  local.sin_family = AF_INET;
  ::inet_pton(AF_INET, from, &local.sin_addr);
  sockaddr_in server{};
  server.sin_family = AF_INET;
  server.sin_port = htons(static_cast<std::uint16_t>(port));
  ::inet_pton(AF_INET, "127.0.0.1", &server.sin_addr);
  std::string response;
  if (::bind(fd, reinterpret_cast<sockaddr*>(&local), sizeof local) == 0 &&
      ::connect(fd, reinterpret_cast<sockaddr*>(&server), sizeof server) == 0) {
    const std::string request = "POST " + path + " HTTP/1.1\r\nHost: 127.0.0.1:" + std::to_string(port) +
                                "\r\nContent-Type: application/json\r\nConnection: close\r\nContent-Length: " +
                                std::to_string(body.size()) + "\r\n\r\n" + body;
    if (::send(fd, request.data(), request.size(), MSG_NOSIGNAL) == static_cast<ssize_t>(request.size())) {
      char buf[4096];
      for (ssize_t n; (n = ::recv(fd, buf, sizeof buf, 0)) > 0;) response.append(buf, static_cast<std::size_t>(n));
    }
  }
  ::close(fd);
  const auto blank = response.find("\r\n\r\n");
  return blank == std::string::npos ? std::string() : response.substr(blank + 4);
}

// The fair queue against the real server: client A (127.0.0.1) posts a
// batch of 200 jobs, then client B (127.0.0.2) posts one; a server with no
// workers takes both, and a server with one worker then runs them on the
// same database. B's job must be among the first claims (the queue's head,
// A's first job, may go before it), not behind A's 200.
TEST(Api, FairQueueStartsAnotherClientsJobWithinTheFirstClaimsAfterABigBatch) {
  temp_dir dir;
  std::vector<std::string> a_ids;
  std::string b_id;
  json a_case = uniform_case(4.0, 160);  // a few ms each: started_ms orders the claims
  {
    test_server s([](service_config& c) { c.workers = 0; }, &dir);
    auto c = s.client();
    json batch = json::array();
    for (int i = 0; i < 200; ++i) batch.push_back(a_case);
    auto r = post_json(c, "/v1/jobs:batch", batch);
    ASSERT_EQ(r->status, 202) << r->body;
    const json created = body_json(r);
    for (auto& j : created["jobs"]) a_ids.push_back(j["id"]);
    auto b = json::parse(post_from("127.0.0.2", s.port(), "/v1/jobs", uniform_case(1.0, 160).dump()), nullptr, false);
    ASSERT_TRUE(b.is_object() && b.contains("id")) << b.dump();
    b_id = b["id"];
  }
  ASSERT_EQ(a_ids.size(), 200u);
  test_server s([](service_config& c) { c.workers = 1; }, &dir);
  auto c = s.client();
  const json b = wait_terminal(c, b_id, std::chrono::seconds(30));
  ASSERT_EQ(b["status"], "succeeded") << b.dump();
  const auto b_started = s.store().get(std::stoll(b_id))->started_ms.value();
  int started_before_b = 0;
  for (const auto& id : a_ids) {
    auto r = s.store().get(std::stoll(id));
    if (r->started_ms && *r->started_ms < b_started) ++started_before_b;
  }
  EXPECT_LE(started_before_b, 2) << "claims of client A's jobs before client B's one job";
  // A's jobs ran in their own order behind it.
  auto first = s.store().get(std::stoll(a_ids.front()));
  EXPECT_TRUE(first->started_ms && *first->started_ms <= b_started);
}

TEST(Api, MetricsCountRequestsByRouteAndCode) {
  test_server s([](service_config& c) { c.workers = 1; });
  auto c = s.client();
  const std::string id = submit(c, uniform_case());
  wait_terminal(c, id);
  c.Get("/v1/jobs/424242");
  auto m = c.Get("/metrics")->body;
  EXPECT_NE(m.find("shearfoil_http_requests_total{route=\"/v1/jobs\",method=\"POST\",code=\"202\"} 1"),
            std::string::npos) << m;
  EXPECT_NE(m.find("shearfoil_http_requests_total{route=\"/v1/jobs/{id}\",method=\"GET\",code=\"404\"} 1"),
            std::string::npos);
  EXPECT_NE(m.find("shearfoil_jobs{status=\"succeeded\"} 1"), std::string::npos);
  EXPECT_NE(m.find("shearfoil_jobs_finished_total{outcome=\"succeeded\"} 1"), std::string::npos);
  EXPECT_NE(m.find("shearfoil_solve_seconds_count 1"), std::string::npos);
}

}  // namespace
}  // namespace shearfoil::server
