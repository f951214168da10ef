// Hostile requests against the real server on 127.0.0.1: a web page driving
// it from the user's browser (cross-origin POST, form-encoded cancel, DNS
// rebinding through Host), and the smaller ones: number overflow, lower-case
// auth scheme, non-canonical ids, unknown methods, an error flood, reads
// behind the token.
#include "contract/cost_model.hpp"
#include "service/hostile_support.hpp"

namespace shearfoil::server::testing {
namespace {

using contract::estimate_cost;
using contract::parse_case;

httplib::Headers with(std::initializer_list<std::pair<std::string, std::string>> h) {
  httplib::Headers out;
  for (auto& [k, v] : h) out.emplace(k, v);
  return out;
}

TEST(HostileBrowser, ACrossOriginPostIs403AndTheServersOwnOriginIsNot) {
  test_server s;
  auto c = s.client();
  const std::string body = uniform_case().dump();
  // A page of another site posting a "simple" request (no preflight).
  auto evil = c.Post("/v1/jobs", with({{"Origin", "http://evil.example"}}), body, "text/plain");
  expect_problem(evil, 403, "cross-origin POST");
  EXPECT_NE(evil->body.find("evil.example"), std::string::npos) << evil->body;
  expect_problem(c.Post("/v1/jobs", with({{"Origin", "null"}}), body, "text/plain"), 403, "Origin null");
  expect_problem(c.Post("/v1/jobs", with({{"Sec-Fetch-Site", "cross-site"}}), body, "application/json"), 403,
                 "Sec-Fetch-Site cross-site");
  auto list = c.Get("/v1/jobs");
  ASSERT_TRUE(list);
  EXPECT_TRUE(body_json(list)["jobs"].empty()) << "nothing was queued: " << list->body;
  // The page served by this server itself.
  const std::string own = "http://127.0.0.1:" + std::to_string(s.port());
  auto same = c.Post("/v1/jobs", with({{"Origin", own}}), body, "application/json");
  ASSERT_TRUE(same);
  EXPECT_EQ(same->status, 202) << same->body;
}

TEST(HostileBrowser, AFormEncodedCancelFromAnotherSiteIs403WhileCurlsIsAccepted) {
  test_server s([](service_config& c) { c.workers = 0; });
  auto c = s.client();
  const std::string id = submit(c, uniform_case());
  const std::string path = "/v1/jobs/" + id + "/cancel";
  expect_problem(c.Post(path.c_str(), with({{"Origin", "https://evil.example"}}), "x=1",
                        "application/x-www-form-urlencoded"),
                 403, "form cancel from a page");
  auto job = c.Get(("/v1/jobs/" + id).c_str());
  ASSERT_TRUE(job);
  EXPECT_EQ(body_json(job)["status"], "queued");
  // curl -d sends the same content type, and no Origin.
  auto curl = c.Post(path.c_str(), "x=1", "application/x-www-form-urlencoded");
  ASSERT_TRUE(curl);
  EXPECT_EQ(curl->status, 200) << curl->body;
  EXPECT_EQ(body_json(curl)["status"], "canceled");
}

TEST(HostileBrowser, HostMustNameThisServer) {
  test_server s([](service_config& c) { c.public_names = {"foils.example.org"}; });
  auto c = s.client();
  const std::string port = std::to_string(s.port());
  // DNS rebinding: evil.example resolves to 127.0.0.1, the Host header still says evil.example.
  expect_problem(c.Get("/v1/jobs", with({{"Host", "evil.example:" + port}})), 403, "rebound Host");
  expect_problem(c.Get("/healthz", with({{"Host", "evil.example"}})), 403, "rebound Host on /healthz");
  for (const std::string& host : std::vector<std::string>{"127.0.0.1:" + port, "localhost:" + port, "LOCALHOST", "foils.example.org",
                                 "foils.example.org:443"}) {
    auto r = c.Get("/v1/jobs", with({{"Host", host}}));
    ASSERT_TRUE(r) << host;
    EXPECT_EQ(r->status, 200) << host << ": " << r->body;
  }
}

TEST(HostileRequests, NumberOverflowIs400WithATruncatedEcho) {
  test_server s;
  auto c = s.client();
  auto r = c.Post("/v1/jobs", R"({"airfoil":{"type":"naca4","code":"2412"},"alpha_deg":1e400,"onset":{"type":"uniform"}})",
                  "application/json");
  expect_problem(r, 400, "1e400");
  // A 512 KB literal is not echoed back whole.
  const std::string huge = "{\"alpha_deg\": 1" + std::string(1 << 19, '0') + "}";
  auto big = c.Post("/v1/jobs", huge, "application/json");
  expect_problem(big, 400, "512 KB literal");
  ASSERT_TRUE(big);
  EXPECT_LT(big->body.size(), 2000u) << big->body.size();
}

TEST(HostileRequests, TheAuthSchemeIsCaseInsensitiveAndReadsCanBeProtected) {
  test_server s([](service_config& c) {
    c.api_token = "s3cret";
    c.protect_reads = true;
  });
  auto c = s.client();
  const std::string body = uniform_case().dump();
  for (const char* scheme : {"Bearer", "bearer", "BEARER"}) {
    auto r = c.Post("/v1/jobs", with({{"Authorization", std::string(scheme) + " s3cret"}}), body, "application/json");
    ASSERT_TRUE(r);
    EXPECT_EQ(r->status, 202) << scheme << ": " << r->body;
  }
  expect_problem(c.Post("/v1/jobs", with({{"Authorization", "bearer wrong"}}), body, "application/json"), 401,
                 "wrong token");
  expect_problem(c.Get("/v1/jobs"), 401, "read without the token");
  expect_problem(c.Get("/metrics"), 401, "metrics without the token");
  auto authed = c.Get("/v1/jobs", with({{"Authorization", "Bearer s3cret"}}));
  ASSERT_TRUE(authed);
  EXPECT_EQ(authed->status, 200);
  auto health = c.Get("/healthz");
  ASSERT_TRUE(health);
  EXPECT_EQ(health->status, 200) << "probes stay open";
}

TEST(HostileRequests, OnlyCanonicalIdsNameAJob) {
  test_server s([](service_config& c) { c.workers = 0; });
  auto c = s.client();
  const std::string id = submit(c, uniform_case());
  ASSERT_EQ(id, "1");
  auto ok = c.Get("/v1/jobs/1");
  ASSERT_TRUE(ok);
  EXPECT_EQ(ok->status, 200);
  for (const char* alias : {"/v1/jobs/00001", "/v1/jobs/01", "/v1/jobs/%31", "/v1/jobs/+1"})
    expect_problem(c.Get(alias), 404, alias);
}

TEST(HostileRequests, UnknownMethodsAre501AndWrongOnes405) {
  test_server s;
  raw_socket k(s.port());
  ASSERT_TRUE(k.send_text("PROPFIND /v1/jobs HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n"));
  const std::string got = k.read_all(std::chrono::milliseconds(3000));
  EXPECT_EQ(got.rfind("HTTP/1.1 501", 0), 0u) << got;
  EXPECT_NE(got.find("PROPFIND"), std::string::npos) << got;
  auto c = s.client();
  auto put = c.Put("/v1/jobs", "{}", "application/json");
  expect_problem(put, 405, "PUT /v1/jobs");
}

TEST(HostileRequests, AFloodOfErrorsIsCappedAtTheFirst100WithTheirCount) {
  test_server s([](service_config& c) { c.max_body = 8u << 20; });  // the 2.6 MB batch is read
  auto c = s.client();
  json batch = json::array();
  for (int i = 0; i < 1000; ++i) {
    json one = uniform_case();
    for (int k = 0; k < 100; ++k) one["unknown_" + std::to_string(k)] = k;
    batch.push_back(one);
  }
  auto r = post_json(c, "/v1/jobs:batch", batch);
  expect_problem(r, 422, "error flood");
  json j = body_json(r);
  EXPECT_EQ(j["errors"].size(), 100u);
  EXPECT_GT(j["errors_total"].get<int>(), 100);
  EXPECT_LT(r->body.size(), 64u * 1024) << r->body.size();
}

TEST(HostileRequests, ABatchWhoseTotalCostExceedsItsBudgetIs422) {
  test_server s([](service_config& c) { c.max_batch_cost = 50; });
  auto c = s.client();
  // Each case within the per-job budget (about 3 core-seconds), 40 of them beyond the batch's.
  json one = gaussian_case(81);
  one["iteration"] = {{"max", 100}};
  ASSERT_LT(estimate_cost(parse_case(one)).seconds * 40, 1e6);
  ASSERT_GT(estimate_cost(parse_case(one)).seconds * 40, 50);
  json batch = json::array();
  for (int i = 0; i < 40; ++i) batch.push_back(one);
  auto r = post_json(c, "/v1/jobs:batch", batch);
  expect_problem(r, 422, "batch over budget");
  EXPECT_NE(r->body.find("--max-batch-cost"), std::string::npos) << r->body;
  auto small = post_json(c, "/v1/jobs:batch", json::array({one}));
  ASSERT_TRUE(small);
  EXPECT_EQ(small->status, 202) << small->body;
}

}  // namespace
}  // namespace shearfoil::server::testing
