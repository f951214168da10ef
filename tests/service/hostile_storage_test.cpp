// Hostile and heavy use of the service's storage, against the real server on
// 127.0.0.1: wind fields deleted (409 while a job names them) and capped by a
// quota (507), 64 concurrent reads of an 8.5 MB field (the server's peak RSS,
// from /proc), a database that cannot grow (/readyz 503, then ready again
// once space is freed), another process holding the SQLite write lock (503 +
// Retry-After within the lock timeout, not a queue), Idempotency-Key reuse
// after DELETE, and forged list cursors. Bounded in requests and time.
//
// The suite runs on SQLite, and on PostgreSQL for the engine-independent
// tests (pg.* in CTest); tests of a SQLite file's own behaviour skip there.
#include <sqlite3.h>
#include <sys/stat.h>

#include <fstream>
#include <functional>

#include "service/hostile_support.hpp"

namespace shearfoil::server::testing {
namespace {

// A field of nx*nz nodes over x -10..10 km, altitude 0..2 km, with smooth, non-repeating values (17 significant
// digits each, so the JSON text is ~40 bytes per node).
json big_field(int nx, int nz, const std::string& name) {
  json u = json::array(), w = json::array();
  for (int j = 0; j < nz; ++j)
    for (int i = 0; i < nx; ++i) {
      u.push_back(10.0 + 3.0 * std::sin(0.013 * i + 0.7) * std::exp(-0.002 * j) + 1e-9 * (i * 7 + j));
      w.push_back(-1.5 * std::cos(0.011 * j + 0.3 * i) / (1.0 + 0.001 * i));
    }
  return {{"name", name}, {"units", {{"length", "m"}, {"speed", "m/s"}}},
          {"x0", -10000.0}, {"z0", 0.0}, {"dx", 20000.0 / (nx - 1)}, {"dz", 2000.0 / (nz - 1)},
          {"nx", nx}, {"nz", nz}, {"u", u}, {"w", w}};
}

std::string post_field(httplib::Client& c, const json& f) {
  auto r = post_json(c, "/v1/windfields", f);
  EXPECT_TRUE(r);
  if (!r) return {};
  EXPECT_EQ(r->status, 201) << r->body.substr(0, 400);
  return body_json(r).value("id", "");
}

json case_on(const std::string& field_id) {
  return {{"airfoil", {{"type", "naca4"}, {"code", "0012"}}},
          {"panels", 60},
          {"alpha_deg", 2.0},
          // At 300 m the 50-chord square (79 m each way at 2 deg) stays inside
          // the field's grid, which starts at the ground.
          {"onset", {{"type", "wind_field"},
                     {"field", {{"type", "stored"}, {"id", field_id}}},
                     {"station", {{"x", 0}, {"altitude", 300}}}}},
          {"domain", {{"grid", 21}}}};
}

long status_kib(pid_t pid, const char* key) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  std::string k;
  while (in >> k) {
    if (k == key) {
      long v = 0;
      in >> v;
      return v;
    }
    in.ignore(1 << 12, '\n');
  }
  return -1;
}

std::int64_t file_size(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0 ? static_cast<std::int64_t>(st.st_size) : -1;
}

// The database file's size once a checkpoint has moved the WAL into it and
// `done(size)` holds (a passive checkpoint gives way to the server's own
// background one: retried for up to 5 s); the last size seen otherwise.
std::int64_t checkpointed_size(test_server& s, const std::function<bool(std::int64_t)>& done) {
  std::int64_t size = -1;
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  do {
    s.store().checkpoint();
    size = file_size(s.config().db_path);
    if (done(size)) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  } while (std::chrono::steady_clock::now() < give_up);
  return size;
}

// ------------------------------------------------------------------ DELETE and quota

TEST(HostileStorage, AWindFieldNamedByAQueuedJobIs409UntilTheJobEndsThenDeleteFreesIt) {
  test_server s([](service_config& c) { c.workers = 0; });
  auto c = s.client();
  const std::string kept = post_field(c, big_field(40, 20, "kept"));
  const std::string id = post_field(c, big_field(300, 100, "doomed"));  // ~1.2 MB of JSON
  ASSERT_FALSE(id.empty());
  const std::int64_t field_bytes = s.store().windfield_bytes();
  const std::int64_t with_field =
      engine_is_postgres() ? 0 : checkpointed_size(s, [&](std::int64_t n) { return n > field_bytes; });

  const std::string job = submit(c, case_on(id));
  ASSERT_FALSE(job.empty());
  const std::string path = "/v1/windfields/" + id;
  auto r = c.Delete(path.c_str());
  expect_problem(r, 409, "a queued job names it");
  auto problem = body_json(r);
  EXPECT_EQ(problem["jobs"], json::array({job})) << r->body;
  EXPECT_NE(problem["detail"].get<std::string>().find(job), std::string::npos) << r->body;
  EXPECT_EQ(c.Get(path.c_str())->status, 200) << "still there";
  // Another field, not named by the job, goes at once.
  EXPECT_EQ(c.Delete(("/v1/windfields/" + kept).c_str())->status, 204);

  ASSERT_EQ(c.Post(("/v1/jobs/" + job + "/cancel").c_str())->status, 200);
  r = c.Delete(path.c_str());
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 204) << r->body;
  EXPECT_TRUE(r->body.empty());
  expect_problem(c.Get(path.c_str()), 404, "deleted field");
  expect_problem(c.Delete(path.c_str()), 404, "deleted twice");
  expect_problem(c.Delete("/v1/windfields/wf_0"), 404, "never an id");
  expect_problem(c.Delete("/v1/windfields/nonsense"), 404, "not an id");
  EXPECT_EQ(body_json(c.Get("/v1/windfields"))["total"], 0);
  EXPECT_EQ(s.store().windfield_bytes(), 0);
  // A case naming it now is refused, naming the field.
  auto again = post_json(c, "/v1/jobs", case_on(id));
  expect_problem(again, 422, "case on a deleted field");
  EXPECT_EQ(error_pointers(again), std::vector<std::string>{"/onset/field/id"});

  if (engine_is_postgres()) return;
  // The file gives the field's pages back (auto_vacuum=INCREMENTAL; the
  // truncation lands at the checkpoint).
  const std::int64_t after =
      checkpointed_size(s, [&](std::int64_t n) { return n < with_field - field_bytes * 9 / 10; });
  EXPECT_LT(after, with_field - field_bytes * 9 / 10)
      << "file " << with_field << " -> " << after << " bytes; the field had " << field_bytes;
}

TEST(HostileStorage, AnUploadBeyondTheWindFieldQuotaIs507SayingSo) {
  test_server s([](service_config& c) {
    c.workers = 0;
    c.windfield_quota_mb = 0.5;
  });
  auto c = s.client();
  const json f = big_field(120, 60, "first");  // ~290 KB stored
  const std::string first = post_field(c, f);
  ASSERT_FALSE(first.empty());
  const std::int64_t one = s.store().windfield_bytes();
  ASSERT_GT(one, 250000);
  ASSERT_LT(one, 500000);
  auto r = post_json(c, "/v1/windfields", big_field(120, 60, "second"));
  expect_problem(r, 507, "over the quota");
  auto p = body_json(r);
  EXPECT_EQ(p["type"], "urn:shearfoil:problem:windfield-quota-exceeded") << r->body;
  EXPECT_EQ(p["quota_bytes"], 500000);
  EXPECT_EQ(p["stored_bytes"], one);
  EXPECT_NE(p["detail"].get<std::string>().find("--windfield-quota-mb"), std::string::npos) << r->body;
  EXPECT_EQ(body_json(c.Get("/v1/windfields"))["total"], 1) << "nothing stored";
  // A small one still fits; after a DELETE the large one does.
  EXPECT_FALSE(post_field(c, big_field(20, 10, "small")).empty());
  ASSERT_EQ(c.Delete(("/v1/windfields/" + first).c_str())->status, 204);
  EXPECT_FALSE(post_field(c, big_field(120, 60, "second")).empty());
}

// ------------------------------------------------------------------ large bodies

TEST(HostileStorage, SixtyFourConcurrentReadsOfAn8MBFieldShareOneCopy) {
  SKIP_UNLESS_SQLITE();  // one `shearfoil serve` process, its RSS from /proc
  temp_dir dir;
  std::string field_id;
  std::size_t size = 0;
  {
    serve_process upload(dir.db(), {"--workers", "1"}, dir.file("upload.log"));
    ASSERT_GT(upload.port(), 0);
    auto c = upload.client();
    field_id = post_field(c, big_field(500, 430, "large"));  // 215000 nodes
    ASSERT_FALSE(field_id.empty());
    auto g = c.Get(("/v1/windfields/" + field_id).c_str());
    ASSERT_TRUE(g);
    size = g->body.size();
    ASSERT_TRUE(body_json(g).is_object());
    upload.send(SIGTERM);
    ASSERT_TRUE(upload.wait_exit(std::chrono::seconds(10)));
  }
  ASSERT_GT(size, 8000000u);
  // A fresh process: its peak RSS (VmHWM) is what the reads cost, not the upload.
  // 64 readers from one address, and the probes besides: above the default
  // per-client cap of 64.
  serve_process s(dir.db(), {"--workers", "1", "--max-client-connections", "128"}, dir.file("serve.log"));
  ASSERT_GT(s.port(), 0);
  {
    auto c = s.client();
    ASSERT_EQ(c.Get("/healthz")->status, 200);
  }
  const long base = status_kib(s.pid(), "VmRSS:");
  std::atomic<int> complete{0};
  std::vector<std::thread> readers;
  const std::string path = "/v1/windfields/" + field_id;
  std::atomic<double> slowest_health{0};
  for (int i = 0; i < 64; ++i)
    readers.emplace_back([&, port = s.port()] {
      httplib::Client k("127.0.0.1", port);
      k.set_read_timeout(60);
      std::size_t got = 0;
      auto r = k.Get(path.c_str(), [&](const char*, std::size_t n) {
        got += n;
        std::this_thread::sleep_for(std::chrono::microseconds(200));  // a reader slower than the server
        return true;
      });
      if (r && r->status == 200 && got == size) ++complete;
    });
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  const double health = median_probe(s.port(), 5);
  for (auto& t : readers) t.join();
  const long peak = status_kib(s.pid(), "VmHWM:");
  const long after = status_kib(s.pid(), "VmRSS:");
  EXPECT_EQ(complete.load(), 64);
  // One shared copy of the 8.6 MB body plus SQLite's read of it; a copy per
  // request (as before) took this process from 59 MB to 1 GB.
  EXPECT_LT(peak - base, 128 * 1024) << "RSS " << base / 1024 << " MiB before, peak " << peak / 1024
                                     << " MiB, after " << after / 1024 << " MiB";
  EXPECT_LT(health, 0.100) << "/healthz during 64 reads of " << size << " bytes";
  std::printf("[ figures ] 64 GETs of %zu bytes: RSS %ld MiB before, peak %ld MiB, after %ld MiB; /healthz %.1f ms\n",
              size, base / 1024, peak / 1024, after / 1024, health * 1e3);
}

// ------------------------------------------------------------------ writes that fail

TEST(HostileStorage, ReadyzIs503WhileTheDatabaseCannotGrowAndReadyAgainOnceSpaceIsFreed) {
  SKIP_UNLESS_SQLITE();  // PRAGMA max_page_count: a SQLite file that fills up for real
  test_server s([](service_config& c) {
    c.workers = 0;
    c.max_db_pages = 90;  // 360 KiB in all
  });
  auto c = s.client();
  const std::string ballast = post_field(c, big_field(60, 40, "ballast"));  // ~100 KB
  ASSERT_FALSE(ballast.empty());
  ASSERT_EQ(c.Get("/readyz")->status, 200);
  // Fill the file: batches, then single jobs, until even one job is 507.
  int accepted = 0, full = 0;
  for (int round = 0; round < 400 && full < 3; ++round) {
    auto r = round < 200 ? post_json(c, "/v1/jobs:batch", json::array({uniform_case(), uniform_case(), uniform_case()}))
                         : post_json(c, "/v1/jobs", uniform_case());
    ASSERT_TRUE(r);
    if (r->status == 202) {
      ++accepted;
      full = 0;
    } else {
      ASSERT_EQ(r->status, 507) << r->body;
      ++full;
      if (round < 200) round = 199;  // then singles
    }
  }
  ASSERT_EQ(full, 3) << "the file never filled up";
  ASSERT_GT(accepted, 10);
  expect_problem(post_json(c, "/v1/jobs", uniform_case()), 507, "full");
  auto ready = c.Get("/readyz");
  expect_problem(ready, 503, "/readyz while writes fail");
  EXPECT_EQ(body_json(ready)["type"], "urn:shearfoil:problem:database-full") << ready->body;
  EXPECT_FALSE(ready->get_header_value("Retry-After").empty());
  // Liveness and reads go on, quickly.
  EXPECT_EQ(c.Get("/healthz")->status, 200);
  EXPECT_EQ(c.Get("/v1/jobs?limit=5")->status, 200);
  EXPECT_LT(median_probe(s.port(), 5, "/readyz"), 0.100);
  EXPECT_LT(median_probe(s.port(), 5, "/metrics"), 0.100);
  // Freeing space (the ballast field) makes the server ready again.
  ASSERT_EQ(c.Delete(("/v1/windfields/" + ballast).c_str())->status, 204);
  auto back = c.Get("/readyz");
  ASSERT_TRUE(back);
  EXPECT_EQ(back->status, 200) << back->body;
  auto r = post_json(c, "/v1/jobs", uniform_case());
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 202) << r->body;
}

TEST(HostileStorage, WhileAnotherProcessHoldsTheWriteLockWritesFailFastWith503) {
  SKIP_UNLESS_SQLITE();  // the write lock of a SQLite file
  temp_dir dir;
  serve_process s(dir.db(), {"--workers", "1", "--db-lock-timeout", "0.25"}, dir.file("serve.log"));
  ASSERT_GT(s.port(), 0);
  auto c = s.client();
  const std::string before = submit(c, uniform_case());
  ASSERT_FALSE(before.empty());
  EXPECT_EQ(wait_terminal(c, before)["status"], "succeeded");

  // This test process is the other writer: BEGIN IMMEDIATE and hold it.
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(dir.db().c_str(), &db), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(db, "BEGIN IMMEDIATE", nullptr, nullptr, nullptr), SQLITE_OK);
  std::vector<double> seconds(32, 99.0);
  std::vector<int> statuses(32, 0);
  std::vector<std::string> retry(32);
  std::vector<std::thread> posts;
  const auto t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < 32; ++i)
    posts.emplace_back([&, i, port = s.port()] {
      httplib::Client k("127.0.0.1", port);
      k.set_read_timeout(30);
      auto r = k.Post("/v1/jobs", uniform_case(0.25 * i).dump(), "application/json");
      seconds[i] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      if (r) {
        statuses[i] = r->status;
        retry[i] = r->get_header_value("Retry-After");
      }
    });
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  const double health = median_probe(s.port(), 5);
  auto listing = c.Get("/v1/jobs?limit=5");  // readers are not blocked (WAL)
  for (auto& t : posts) t.join();
  ASSERT_EQ(sqlite3_exec(db, "ROLLBACK", nullptr, nullptr, nullptr), SQLITE_OK);
  sqlite3_close(db);

  for (int i = 0; i < 32; ++i) {
    EXPECT_EQ(statuses[i], 503) << i;
    EXPECT_FALSE(retry[i].empty()) << i;
  }
  const double slowest = *std::max_element(seconds.begin(), seconds.end());
  // Each waits at most the 0.25 s lock timeout (before: 5 s each, in turn: 15-25 s).
  EXPECT_LT(slowest, 1.0) << "slowest 503 after " << slowest << " s";
  ASSERT_TRUE(listing);
  EXPECT_EQ(listing->status, 200);
  EXPECT_LT(health, 0.100);
  std::printf("[ figures ] write lock held elsewhere: 32 POSTs answered 503 within %.0f ms; /healthz %.1f ms\n",
              slowest * 1e3, health * 1e3);
  // The lock released, writes go through again.
  const std::string after = submit(c, uniform_case());
  EXPECT_EQ(wait_terminal(c, after)["status"], "succeeded");
}

// ------------------------------------------------------------------ keys and cursors

TEST(HostileStorage, AnIdempotencyKeyReusedAfterItsJobWasDeletedCreatesANewJob) {
  test_server s([](service_config& c) { c.workers = 0; });
  auto c = s.client();
  httplib::Headers key{{"Idempotency-Key", "nightly-7"}};
  auto first = post_json(c, "/v1/jobs", uniform_case(3.0), key);
  ASSERT_TRUE(first);
  ASSERT_EQ(first->status, 202);
  const std::string id = body_json(first)["id"];
  auto replay = post_json(c, "/v1/jobs", uniform_case(3.0), key);
  ASSERT_EQ(replay->status, 200);
  EXPECT_EQ(body_json(replay)["id"], id);
  ASSERT_EQ(c.Post(("/v1/jobs/" + id + "/cancel").c_str())->status, 200);
  ASSERT_EQ(c.Delete(("/v1/jobs/" + id).c_str())->status, 204);
  auto again = post_json(c, "/v1/jobs", uniform_case(3.0), key);
  ASSERT_TRUE(again);
  EXPECT_EQ(again->status, 202) << "a new job, not a replay of a deleted one: " << again->body;
  EXPECT_TRUE(again->get_header_value("Idempotent-Replayed").empty());
  const std::string fresh = body_json(again)["id"];
  EXPECT_NE(fresh, id);
  EXPECT_EQ(body_json(c.Get(("/v1/jobs/" + fresh).c_str()))["status"], "queued");
  // And the key now names the new job.
  EXPECT_EQ(body_json(post_json(c, "/v1/jobs", uniform_case(3.0), key))["id"], fresh);
  // The same for a batch.
  httplib::Headers batch_key{{"Idempotency-Key", "batch-9"}};
  auto b = post_json(c, "/v1/jobs:batch", json::array({uniform_case(1.0), uniform_case(2.0)}), batch_key);
  ASSERT_EQ(b->status, 202);
  const json jobs = body_json(b)["jobs"];
  const std::string first_of_batch = jobs[0]["id"];
  ASSERT_EQ(c.Post(("/v1/jobs/" + first_of_batch + "/cancel").c_str())->status, 200);
  ASSERT_EQ(c.Delete(("/v1/jobs/" + first_of_batch).c_str())->status, 204);
  auto b2 = post_json(c, "/v1/jobs:batch", json::array({uniform_case(1.0), uniform_case(2.0)}), batch_key);
  ASSERT_EQ(b2->status, 202) << b2->body;
  EXPECT_NE(body_json(b2)["jobs"][0]["id"], first_of_batch);
}

TEST(HostileStorage, AnEmptyOrOverlongIdempotencyKeyIs400) {
  test_server s([](service_config& c) { c.workers = 0; });
  const std::string body = uniform_case().dump();
  auto raw_post = [&](const std::string& key_line) {
    raw_socket k(s.port());
    k.send_text("POST /v1/jobs HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: application/json\r\n" + key_line +
                "Content-Length: " + std::to_string(body.size()) + "\r\nConnection: close\r\n\r\n" + body);
    return k.read_all(std::chrono::milliseconds(3000));
  };
  for (const std::string& line : {std::string("Idempotency-Key:\r\n"), std::string("Idempotency-Key:   \r\n"),
                                  "Idempotency-Key: " + std::string(256, 'k') + "\r\n",
                                  std::string("Idempotency-Key: tab\there\r\n")}) {
    const std::string got = raw_post(line);
    EXPECT_EQ(got.rfind("HTTP/1.1 400", 0), 0u) << line.substr(0, 40) << " -> " << got.substr(0, 300);
    EXPECT_NE(got.find("invalid-idempotency-key"), std::string::npos) << got.substr(0, 300);
  }
  EXPECT_EQ(raw_post("Idempotency-Key: " + std::string(255, 'k') + "\r\n").rfind("HTTP/1.1 202", 0), 0u);
  EXPECT_EQ(s.store().counts()[job_status::queued], 1);
}

std::string b64url(const std::string& plain) {
  static const char* t = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789-_";
  std::string out;
  unsigned v = 0;
  int bits = 0;
  for (unsigned char ch : plain) {
    v = (v << 8) | ch;
    bits += 8;
    while (bits >= 6) {
      out += t[(v >> (bits - 6)) & 63];
      bits -= 6;
    }
  }
  if (bits > 0) out += t[(v << (6 - bits)) & 63];
  return out;
}

TEST(HostileStorage, AForgedCursorIsAHintOr400NeverACrashOrALeak) {
  test_server s([](service_config& c) { c.workers = 0; });
  auto c = s.client();
  std::vector<std::int64_t> ids;
  for (int i = 0; i < 5; ++i) ids.push_back(std::stoll(submit(c, uniform_case(i))));
  // Well-formed but never issued: a position hint, the page starts below it.
  for (std::int64_t bound : {ids[3], ids[4] + 1000, std::int64_t(9007199254740993)}) {
    auto r = c.Get(("/v1/jobs?limit=2&cursor=" + b64url("j1:" + std::to_string(bound))).c_str());
    ASSERT_TRUE(r);
    ASSERT_EQ(r->status, 200) << r->body;
    for (auto& j : body_json(r)["jobs"]) EXPECT_LT(std::stoll(j["id"].get<std::string>()), bound) << r->body;
  }
  // Malformed: 400 naming the parameter, with no echo of more than the value.
  for (const std::string& bad :
       {b64url("j1:0"), b64url("j1:-5"), b64url("j1:1e5"), b64url("j1:99999999999999999999999"), b64url("j2:5"),
        b64url("SELECT * FROM jobs"), std::string("!!!"), std::string(65, 'A'), std::string("%00"),
        b64url(std::string("j1:5\0x", 6))}) {
    auto r = c.Get(("/v1/jobs?cursor=" + bad).c_str());
    expect_problem(r, 400, "cursor " + bad);
    EXPECT_LT(r->body.size(), 1000u);
  }
}

}  // namespace
}  // namespace shearfoil::server::testing
