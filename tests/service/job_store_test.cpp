// The job store against a real database: a SQLite file in a temporary
// directory, or a fresh database of a real PostgreSQL server (CTest runs this
// suite once per engine, see test_database.hpp): claims, completion, recovery,
// idempotency, pagination, and faults (failures injected before and at commit;
// for SQLite also SQLITE_BUSY from a competing connection and a full disk; for
// PostgreSQL migrations under their advisory lock, claims by many stores,
// notifications).
#include <gtest/gtest.h>
#include <libpq-fe.h>
#include <sqlite3.h>

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <mutex>
#include <set>
#include <thread>

#include "service/job_store.hpp"
#include "service_test_support.hpp"

namespace shearfoil::server {
namespace {

using testing::temp_dir;

std::vector<new_job> make_jobs(int n, int priority = 0) {
  std::vector<new_job> jobs;
  for (int i = 0; i < n; ++i) jobs.push_back({"{\"n\":" + std::to_string(i) + "}", priority, {}});
  return jobs;
}

std::int64_t submit_one(job_store& s, const std::string& text = "{}", int priority = 0) {
  new_job j{text, priority, {}};
  return s.submit(std::span<const new_job>(&j, 1), std::nullopt).ids.at(0);
}

// Runs one query on a raw connection and returns the first column of each row.
std::vector<std::string> query(const std::string& path, const std::string& sql) {
  if (is_postgres_location(path)) {
    std::vector<std::string> rows;
    PGconn* c = PQconnectdb(path.c_str());
    PGresult* r = PQexec(c, sql.c_str());
    EXPECT_TRUE(PQresultStatus(r) == PGRES_TUPLES_OK || PQresultStatus(r) == PGRES_COMMAND_OK)
        << sql << ": " << PQresultErrorMessage(r);
    for (int i = 0; i < PQntuples(r); ++i) rows.push_back(PQgetisnull(r, i, 0) ? "NULL" : PQgetvalue(r, i, 0));
    PQclear(r);
    PQfinish(c);
    return rows;
  }
  sqlite3* db = nullptr;
  EXPECT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
  std::vector<std::string> rows;
  sqlite3_exec(
      db, sql.c_str(),
      [](void* out, int, char** values, char**) {
        static_cast<std::vector<std::string>*>(out)->push_back(values[0] ? values[0] : "NULL");
        return 0;
      },
      &rows, nullptr);
  sqlite3_close(db);
  return rows;
}

std::string plan(const std::string& path, const std::string& sql) {
  std::string all;
  sqlite3* db = nullptr;
  sqlite3_open(path.c_str(), &db);
  sqlite3_exec(
      db, ("EXPLAIN QUERY PLAN " + sql).c_str(),
      [](void* out, int n, char** values, char**) {
        *static_cast<std::string*>(out) += std::string(values[n - 1] ? values[n - 1] : "") + "\n";
        return 0;
      },
      &all, nullptr);
  sqlite3_close(db);
  return all;
}

class JobStore : public ::testing::Test {
 protected:
  void SetUp() override {
    options.path = dir.db();
    store = open_job_store(options);
  }
  temp_dir dir;
  store_options options;
  std::unique_ptr<job_store> store;
};

TEST_F(JobStore, CreatesWalDatabaseWithIndexesTheQueriesUse) {
  SKIP_UNLESS_SQLITE();
  EXPECT_EQ(query(options.path, "PRAGMA journal_mode"), std::vector<std::string>{"wal"});
  // The claim's subquery walks the partial queue index in fair-queue order;
  // the fair tags' starting points read the same index and the per-client
  // one; listings by status use (status, id); unfiltered listings walk the
  // rowid backwards.
  const auto claim = plan(options.path,
                          "SELECT id FROM jobs INDEXED BY jobs_fair_queue WHERE status = 'queued' "
                          "ORDER BY priority DESC, fair_tag, id LIMIT 1");
  EXPECT_NE(claim.find("jobs_fair_queue"), std::string::npos) << claim;
  EXPECT_EQ(claim.find("TEMP B-TREE"), std::string::npos) << claim;
  const auto head = plan(options.path, "SELECT min(fair_tag) FROM jobs WHERE status = 'queued' AND priority = 3");
  EXPECT_NE(head.find("jobs_fair_queue"), std::string::npos) << head;
  const auto last = plan(options.path,
                         "SELECT max(fair_tag) FROM jobs WHERE status = 'queued' AND client = 'a' AND priority = 3");
  EXPECT_NE(last.find("jobs_client_queue"), std::string::npos) << last;
  const auto by_status = plan(options.path,
                              "SELECT id FROM jobs WHERE status = 'succeeded' AND id < 5 ORDER BY id DESC LIMIT 51");
  EXPECT_NE(by_status.find("jobs_status"), std::string::npos) << by_status;
  EXPECT_EQ(by_status.find("TEMP B-TREE"), std::string::npos) << by_status;
  const auto all = plan(options.path, "SELECT id FROM jobs WHERE id < 5 ORDER BY id DESC LIMIT 51");
  EXPECT_EQ(all.find("SCAN jobs\n"), std::string::npos) << all;
  EXPECT_EQ(all.find("TEMP B-TREE"), std::string::npos) << all;
}

TEST_F(JobStore, SubmitGetAndPersistAcrossReopen) {
  auto out = store->submit(make_jobs(3), std::nullopt);
  ASSERT_EQ(out.outcome, submit_outcome::created);
  ASSERT_EQ(out.ids.size(), 3u);
  EXPECT_LT(out.ids[0], out.ids[1]);
  auto r = store->get(out.ids[1], true);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, job_status::queued);
  EXPECT_EQ(r->case_json, "{\"n\":1}");
  EXPECT_EQ(r->attempts, 0);
  EXPECT_FALSE(store->get(9999));
  store.reset();
  store = open_job_store(options);
  EXPECT_EQ(store->counts()[job_status::queued], 3);
}

TEST(JobStoreMigration, AFileWithoutTheNameColumnIsUpgraded) {
  SKIP_UNLESS_SQLITE();
  temp_dir dir;
  const std::string path = dir.file("old.db");
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(db,
                         "CREATE TABLE jobs (id INTEGER PRIMARY KEY AUTOINCREMENT, status TEXT NOT NULL, "
                         "priority INTEGER NOT NULL DEFAULT 0, attempts INTEGER NOT NULL DEFAULT 0, "
                         "created_ms INTEGER NOT NULL, updated_ms INTEGER NOT NULL, started_ms INTEGER, "
                         "finished_ms INTEGER, lease_owner TEXT, lease_expires_ms INTEGER, "
                         "cancel_requested INTEGER NOT NULL DEFAULT 0, progress_iteration INTEGER, "
                         "progress_residual REAL, cl REAL, cd REAL, cm_le REAL, cm_c4 REAL, converged INTEGER, "
                         "iterations INTEGER, solve_ms REAL, error TEXT, case_json TEXT NOT NULL);"
                         "INSERT INTO jobs (status, created_ms, updated_ms, case_json) VALUES ('queued', 1, 1, '{}');"
                         "PRAGMA user_version=1;",
                         nullptr, nullptr, nullptr),
            SQLITE_OK);
  sqlite3_close(db);
  store_options o;
  o.path = path;
  auto opened = open_job_store(o);
  job_store& store = *opened;
  EXPECT_EQ(store.counts()[job_status::queued], 1);
  new_job j{"{}", 0, "named"};
  auto id = store.submit(std::span<const new_job>(&j, 1), std::nullopt).ids.at(0);
  EXPECT_EQ(store.get(id)->name, "named");
  EXPECT_EQ(store.get(1)->name, "");
}

TEST_F(JobStore, WindFieldsAreStoredListedNewestFirstAndReadBack) {
  windfield_meta m;
  m.name = "corridor";
  m.length_unit = "ft";
  m.speed_unit = "kt";
  m.nx = 3;
  m.nz = 2;
  m.x0 = -100;
  m.dx = 100;
  m.dz = 50;
  std::vector<std::int64_t> ids;
  for (int i = 0; i < 5; ++i) {
    m.name = "field " + std::to_string(i);
    auto stored = store->insert_windfield(m, "{\"n\":" + std::to_string(i) + "}");
    EXPECT_GT(stored.id, 0);
    EXPECT_GT(stored.created_ms, 0);
    EXPECT_EQ(stored.name, m.name);
    ids.push_back(stored.id);
  }
  auto r = store->get_windfield(ids[2], true);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->meta.name, "field 2");
  EXPECT_EQ(r->meta.length_unit, "ft");
  EXPECT_EQ(r->meta.nx, 3);
  EXPECT_DOUBLE_EQ(r->meta.x0, -100);
  EXPECT_EQ(r->document_json, "{\"n\":2}");
  EXPECT_TRUE(store->get_windfield(ids[2], false)->document_json.empty());
  EXPECT_FALSE(store->get_windfield(999, true));
  auto page = store->list_windfields(2, 0);
  EXPECT_EQ(page.total, 5);
  ASSERT_EQ(page.items.size(), 2u);
  EXPECT_EQ(page.items[0].id, ids[4]);
  EXPECT_EQ(page.items[1].id, ids[3]);
  page = store->list_windfields(10, 4);
  ASSERT_EQ(page.items.size(), 1u);
  EXPECT_EQ(page.items[0].id, ids[0]);
  if (!is_postgres_location(options.path)) {  // a listing never reads the documents
    const auto p = plan(options.path, "SELECT id, name FROM windfields ORDER BY id DESC LIMIT 2 OFFSET 0");
    EXPECT_EQ(p.find("TEMP B-TREE"), std::string::npos) << p;
  }
  // Cursor pages: ids below `before`, next_before while older ones follow.
  page = store->list_windfields_before(2, std::nullopt);
  ASSERT_EQ(page.items.size(), 2u);
  EXPECT_EQ(page.items[0].id, ids[4]);
  ASSERT_TRUE(page.next_before);
  EXPECT_EQ(*page.next_before, ids[3]);
  page = store->list_windfields_before(2, page.next_before);
  ASSERT_EQ(page.items.size(), 2u);
  EXPECT_EQ(page.items[0].id, ids[2]);
  page = store->list_windfields_before(2, page.next_before);
  ASSERT_EQ(page.items.size(), 1u);
  EXPECT_EQ(page.items[0].id, ids[0]);
  EXPECT_FALSE(page.next_before);
  EXPECT_EQ(page.total, 5);
  store.reset();
  store = open_job_store(options);
  EXPECT_EQ(store->list_windfields(10, 0).total, 5);
}

TEST_F(JobStore, SweepProgressSummariesAndCanceledSweepsKeepTheirRows) {
  new_job j{"{}", 0, "", "flight"};
  auto id = store->submit(std::span<const new_job>(&j, 1), std::nullopt).ids.at(0);
  EXPECT_EQ(store->get(id)->kind, "flight");
  ASSERT_TRUE(store->claim("w", 60000));
  EXPECT_TRUE(store->record_sweep_progress(id, "w", {3, 40, "stations"}));
  EXPECT_FALSE(store->record_sweep_progress(id, "other", {4, 40, "stations"}));
  auto r = store->get(id);
  ASSERT_TRUE(r->sweep);
  EXPECT_EQ(r->sweep->done, 3);
  EXPECT_EQ(r->sweep->total, 40);
  EXPECT_EQ(r->sweep->unit, "stations");
  result_summary m;
  m.sweep = true;
  m.rows = 40;
  m.failed_rows = 37;
  m.converged = false;
  EXPECT_TRUE(store->finish_canceled(id, "w", std::string("{\"status\":\"canceled\"}"), m));
  r = store->get(id);
  EXPECT_EQ(r->status, job_status::canceled);
  ASSERT_TRUE(r->summary);
  EXPECT_TRUE(r->summary->sweep);
  EXPECT_EQ(r->summary->rows, 40);
  EXPECT_EQ(r->summary->failed_rows, 37);
  EXPECT_EQ(store->result(id), "{\"status\":\"canceled\"}");
  EXPECT_EQ(query(options.path, "SELECT count(*) FROM jobs WHERE cl IS NULL AND id = " + std::to_string(id)),
            std::vector<std::string>{"1"});

  // A succeeded sweep; a requeue clears the progress.
  auto polar = store->submit(std::span<const new_job>(&j, 1), std::nullopt).ids.at(0);
  ASSERT_TRUE(store->claim("w", 60000));
  EXPECT_TRUE(store->record_sweep_progress(polar, "w", {1, 2, "angles"}));
  EXPECT_TRUE(store->release(polar, "w"));
  EXPECT_FALSE(store->get(polar)->sweep);
  ASSERT_TRUE(store->claim("w", 60000));
  m.failed_rows = 1;
  EXPECT_TRUE(store->complete(polar, "w", "{}", m, 2.0));
  r = store->get(polar);
  EXPECT_EQ(r->status, job_status::succeeded);
  EXPECT_EQ(r->summary->failed_rows, 1);
  EXPECT_FALSE(r->sweep);
}

TEST(JobStoreFaults, AFailedWindFieldInsertStoresNothing) {
  temp_dir dir;
  store_options o;
  o.path = dir.db();
  std::atomic<int> fail_with{SQLITE_OK};
  o.fault = [&](std::string_view op) { return op == "commit:windfield_insert" ? fail_with.load() : SQLITE_OK; };
  auto opened = open_job_store(o);
  job_store& store = *opened;
  windfield_meta m;
  m.nx = m.nz = 2;
  fail_with = SQLITE_FULL;
  try {
    store.insert_windfield(m, "{}");
    FAIL() << "no error";
  } catch (const store_error& e) {
    EXPECT_TRUE(e.disk_full());
  }
  fail_with = SQLITE_BUSY;
  EXPECT_THROW(store.insert_windfield(m, "{}"), store_error);
  EXPECT_EQ(store.list_windfields(10, 0).total, 0);
  fail_with = SQLITE_OK;
  const auto stored = store.insert_windfield(m, "{}");
  EXPECT_EQ(store.list_windfields(10, 0).total, 1);
  // SQLite: the failed ones used no id. A PostgreSQL sequence is not
  // transactional: a rolled-back insert still consumes its value.
  if (!testing::engine_is_postgres()) {
    EXPECT_EQ(stored.id, 1);
  }
}

TEST(JobStoreMigration, AVersionOneFileGainsTheWindfieldsTableAndSweepColumns) {
  SKIP_UNLESS_SQLITE();
  temp_dir dir;
  const std::string path = dir.file("v1.db");
  {
    store_options o;
    o.path = path;
    auto fresh = open_job_store(o);  // today's schema ...
  }
  // ... taken back to version 1: no windfields table, no sweep columns.
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(db,
                         "DROP TABLE windfields; ALTER TABLE jobs DROP COLUMN kind; ALTER TABLE jobs DROP COLUMN rows;"
                         "ALTER TABLE jobs DROP COLUMN failed_rows; ALTER TABLE jobs DROP COLUMN progress_done;"
                         "ALTER TABLE jobs DROP COLUMN progress_total; ALTER TABLE jobs DROP COLUMN progress_unit;"
                         "INSERT INTO jobs (status, created_ms, updated_ms, case_json) VALUES ('queued', 1, 1, '{}');"
                         "PRAGMA user_version=1;",
                         nullptr, nullptr, nullptr),
            SQLITE_OK)
      << sqlite3_errmsg(db);
  sqlite3_close(db);
  ASSERT_TRUE(query(path, "SELECT name FROM sqlite_master WHERE name = 'windfields'").empty());
  store_options o;
  o.path = path;
  auto opened = open_job_store(o);
  job_store& store = *opened;
  EXPECT_EQ(query(path, "PRAGMA user_version"), std::vector<std::string>{"3"});
  EXPECT_EQ(store.get(1)->kind, "");
  EXPECT_EQ(store.counts()[job_status::queued], 1);
  windfield_meta m;
  m.nx = m.nz = 2;
  EXPECT_EQ(store.insert_windfield(m, "{}").id, 1);
  new_job j{"{}", 0, "", "polar"};
  auto id = store.submit(std::span<const new_job>(&j, 1), std::nullopt).ids.at(0);
  EXPECT_EQ(store.get(id)->kind, "polar");
  // Opening it again changes nothing.
  auto again = open_job_store(o);
  EXPECT_EQ(again->list_windfields(10, 0).total, 1);
  EXPECT_EQ(query(path, "PRAGMA integrity_check"), std::vector<std::string>{"ok"});
}

TEST_F(JobStore, ClaimsHighestPriorityThenOldest) {
  auto low = submit_one(*store, "{}", 0);
  auto high1 = submit_one(*store, "{}", 5);
  auto high2 = submit_one(*store, "{}", 5);
  auto neg = submit_one(*store, "{}", -3);
  std::vector<std::int64_t> order;
  while (auto j = store->claim("w", 60000)) order.push_back(j->id);
  EXPECT_EQ(order, (std::vector<std::int64_t>{high1, high2, low, neg}));
}

std::vector<new_job> client_jobs(const std::string& client, int n, int priority = 0) {
  auto jobs = make_jobs(n, priority);
  for (auto& j : jobs) j.client = client;
  return jobs;
}

// The fair queue: a batch of 200 from client A and then one job from B; B's
// job is the second claim (it enters at the queue's head, behind the job
// already there), and, both having work queued, A and B then alternate.
TEST_F(JobStore, FairQueueServesAnotherClientsSingleJobWithinTheFirstClaims) {
  const auto a = store->submit(client_jobs("addr:a", 200), std::nullopt).ids;
  const auto b = store->submit(client_jobs("addr:b", 3), std::nullopt).ids;
  std::vector<std::int64_t> order;
  for (int i = 0; i < 8; ++i) order.push_back(store->claim("w", 60000)->id);
  EXPECT_EQ(order, (std::vector<std::int64_t>{a[0], b[0], a[1], b[1], a[2], b[2], a[3], a[4]}));
  // A client arriving later still starts at the head, not behind A's rest.
  const auto c = store->submit(client_jobs("addr:c", 1), std::nullopt).ids;
  EXPECT_EQ(store->claim("w", 60000)->id, a[5]);
  EXPECT_EQ(store->claim("w", 60000)->id, c[0]);
  EXPECT_EQ(store->claim("w", 60000)->id, a[6]);
}

// Priority comes first; the turns are taken within each priority, and a
// client's own jobs keep their order.
TEST_F(JobStore, FairQueueKeepsPriorityFirstAndEachClientsOrder) {
  const auto a = store->submit(client_jobs("addr:a", 3), std::nullopt).ids;
  const auto b = store->submit(client_jobs("addr:b", 2), std::nullopt).ids;
  const auto urgent = store->submit(client_jobs("addr:a", 2, 7), std::nullopt).ids;
  const auto low = store->submit(client_jobs("addr:b", 1, -1), std::nullopt).ids;
  std::vector<std::int64_t> order;
  while (auto j = store->claim("w", 60000)) order.push_back(j->id);
  EXPECT_EQ(order, (std::vector<std::int64_t>{urgent[0], urgent[1], a[0], b[0], a[1], b[1], a[2], low[0]}));
}

// A batch is one multi-row statement (SQLite: chunks of 128 rows): 300 rows
// with quotes, backslashes, non-ASCII text and empty names come back in
// request order, byte for byte.
TEST_F(JobStore, ABatchOfManyRowsIsStoredInRequestOrderByteForByte) {
  std::vector<new_job> jobs;
  for (int i = 0; i < 300; ++i) {
    new_job j;
    j.case_json = "{\"n\":" + std::to_string(i) + ",\"s\":\"q\\\"b\\\\ \u00e9{},NULL\"}";
    j.priority = i % 3;
    j.name = i % 4 == 0 ? std::string() : "name \"" + std::to_string(i) + "\" \\ ,{}";
    j.kind = i % 5 == 0 ? std::string() : "single";
    j.client = "addr:x";
    jobs.push_back(j);
  }
  const auto ids = store->submit(jobs, std::nullopt).ids;
  ASSERT_EQ(ids.size(), 300u);
  EXPECT_TRUE(std::is_sorted(ids.begin(), ids.end()));
  EXPECT_EQ(std::set<std::int64_t>(ids.begin(), ids.end()).size(), 300u);
  for (int i = 0; i < 300; ++i) {
    auto r = store->get(ids[i], true);
    ASSERT_TRUE(r) << i;
    EXPECT_EQ(r->case_json, jobs[i].case_json) << i;
    EXPECT_EQ(r->name, jobs[i].name) << i;
    EXPECT_EQ(r->kind, jobs[i].kind) << i;
    EXPECT_EQ(r->priority, i % 3) << i;
    EXPECT_EQ(r->status, job_status::queued);
  }
}

// One call completes under the lease and claims the next job; without the
// lease nothing is written but the claim still happens.
TEST_F(JobStore, CompleteAndClaimFinishesUnderTheLeaseAndTakesTheNextJob) {
  const auto a = submit_one(*store, "{\"a\":1}");
  const auto b = submit_one(*store, "{\"b\":1}");
  const auto c = submit_one(*store, "{\"c\":1}");
  ASSERT_EQ(store->claim("w1", 60000)->id, a);
  result_summary m{0.25, 0.002, -0.05, -0.01, true, 7};
  auto out = store->complete_and_claim(a, "w1", "{\"cl\":0.25}", m, 2.5, true, 60000);
  EXPECT_TRUE(out.completed);
  ASSERT_TRUE(out.next);
  EXPECT_EQ(out.next->id, b);
  EXPECT_EQ(out.next->case_json, "{\"b\":1}");
  EXPECT_EQ(out.next->attempts, 1);
  auto ra = store->get(a);
  EXPECT_EQ(ra->status, job_status::succeeded);
  EXPECT_DOUBLE_EQ(ra->summary->cl, 0.25);
  EXPECT_EQ(ra->summary->iterations, 7);
  EXPECT_DOUBLE_EQ(*ra->solve_ms, 2.5);
  EXPECT_EQ(store->result(a), "{\"cl\":0.25}");
  EXPECT_EQ(store->get(b)->status, job_status::running);
  // A stale owner: the completion is refused, the claim of c goes ahead.
  out = store->complete_and_claim(b, "someone-else", "{}", {}, 1.0, true, 60000);
  EXPECT_FALSE(out.completed);
  ASSERT_TRUE(out.next);
  EXPECT_EQ(out.next->id, c);
  EXPECT_EQ(store->get(b)->status, job_status::running);
  EXPECT_FALSE(store->result(b));
  // Without claim_next, or with nothing queued, no job comes back.
  out = store->complete_and_claim(b, "w1", "{}", {}, 1.0, false, 60000);
  EXPECT_TRUE(out.completed);
  EXPECT_FALSE(out.next);
  out = store->complete_and_claim(c, "someone-else", "{}", {}, 1.0, true, 60000);
  EXPECT_TRUE(out.completed);
  EXPECT_FALSE(out.next);
  EXPECT_EQ(query(options.path, "SELECT count(*) FROM results"), std::vector<std::string>{"3"});
}

TEST_F(JobStore, ClaimTakesALeaseAndCompleteWritesExactlyOneResult) {
  auto id = submit_one(*store, "{\"case\":1}");
  auto j = store->claim("owner-a", 60000);
  ASSERT_TRUE(j);
  EXPECT_EQ(j->id, id);
  EXPECT_EQ(j->case_json, "{\"case\":1}");
  EXPECT_EQ(j->attempts, 1);
  EXPECT_FALSE(store->claim("owner-b", 60000));  // nothing else queued
  auto r = store->get(id);
  EXPECT_EQ(r->status, job_status::running);
  EXPECT_TRUE(r->started_ms);

  EXPECT_TRUE(store->record_progress(id, "owner-a", 3, 1e-3));
  EXPECT_FALSE(store->record_progress(id, "owner-b", 4, 1e-4));  // not the lease holder
  r = store->get(id);
  EXPECT_EQ(r->progress_iteration, 3);
  EXPECT_DOUBLE_EQ(*r->progress_residual, 1e-3);

  EXPECT_FALSE(store->complete(id, "owner-b", "{}", {}, 1.0));
  result_summary m{0.5, 0.001, -0.1, -0.02, true, 3};
  EXPECT_TRUE(store->complete(id, "owner-a", "{\"cl\":0.5}", m, 1.5));
  EXPECT_FALSE(store->complete(id, "owner-a", "{\"cl\":0.6}", m, 1.5));  // already done
  EXPECT_FALSE(store->fail(id, "owner-a", "late"));
  r = store->get(id);
  EXPECT_EQ(r->status, job_status::succeeded);
  ASSERT_TRUE(r->summary);
  EXPECT_DOUBLE_EQ(r->summary->cl, 0.5);
  EXPECT_EQ(store->result(id), "{\"cl\":0.5}");
  EXPECT_EQ(query(options.path, "SELECT count(*) FROM results"), std::vector<std::string>{"1"});
}

TEST_F(JobStore, FailAndCancelFinishOnlyUnderTheLease) {
  auto a = submit_one(*store);
  auto b = submit_one(*store);
  ASSERT_EQ(store->claim("w", 60000)->id, a);
  ASSERT_EQ(store->claim("w", 60000)->id, b);
  EXPECT_TRUE(store->fail(a, "w", "bad_geometry: panels cross"));
  EXPECT_EQ(store->get(a)->status, job_status::failed);
  EXPECT_EQ(store->get(a)->error, "bad_geometry: panels cross");
  EXPECT_FALSE(store->result(a));
  EXPECT_TRUE(store->finish_canceled(b, "w"));
  EXPECT_EQ(store->get(b)->status, job_status::canceled);
}

TEST_F(JobStore, TwoConnectionsAndTwoStoresClaimWithoutDuplicates) {
  store->submit(make_jobs(2000), std::nullopt);
  auto other_store = open_job_store(options);  // a second store on the same database, like another process
  job_store& other = *other_store;
  std::vector<std::int64_t> got[4];
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t)
    threads.emplace_back([&, t] {
      job_store& s = t % 2 ? other : *store;
      const std::string owner = "w" + std::to_string(t);
      while (auto j = s.claim(owner, 60000)) {
        got[t].push_back(j->id);
        ASSERT_TRUE(s.complete(j->id, owner, "{}", {}, 0.1));
      }
    });
  for (auto& t : threads) t.join();
  std::set<std::int64_t> all;
  std::size_t total = 0;
  for (auto& g : got) {
    total += g.size();
    all.insert(g.begin(), g.end());
  }
  EXPECT_EQ(total, 2000u);
  EXPECT_EQ(all.size(), 2000u);
  EXPECT_EQ(store->counts()[job_status::succeeded], 2000);
  EXPECT_EQ(query(options.path, "SELECT count(*) FROM results"), std::vector<std::string>{"2000"});
}

// Jobs a dead process left running, their leases run out (SQLite recovers
// them at start-up even before: one process per file; PostgreSQL only then,
// since a live process may hold them -- see the next test).
TEST_F(JobStore, RecoveryRequeuesAbandonedJobsAndFailsThemAfterThreeAttempts) {
  std::atomic<std::int64_t> now{1'000'000};
  options.clock = [&] { return now.load(); };
  store = open_job_store(options);
  auto id = submit_one(*store);
  for (int attempt = 1; attempt <= 3; ++attempt) {
    auto j = store->claim("dead-process", 60000);
    ASSERT_TRUE(j);
    EXPECT_EQ(j->attempts, attempt);
    now += 61000;
    EXPECT_EQ(store->recover_abandoned(3), 1);  // "restart"
    auto r = store->get(id);
    if (attempt < 3) {
      EXPECT_EQ(r->status, job_status::queued);
      EXPECT_EQ(r->attempts, attempt);
      EXPECT_FALSE(r->started_ms);
    } else {
      EXPECT_EQ(r->status, job_status::failed);
      EXPECT_NE(r->error.find("abandoned after 3 attempts"), std::string::npos) << r->error;
      EXPECT_TRUE(r->finished_ms);
    }
  }
  EXPECT_EQ(store->recover_abandoned(3), 0);
  EXPECT_FALSE(store->claim("w", 60000));
}

TEST_F(JobStore, StartUpRecoveryLeavesLiveLeasesToOtherProcessesOnASharedDatabase) {
  auto id = submit_one(*store);
  ASSERT_TRUE(store->claim("live-process", 60000));
  EXPECT_EQ(store->recover_abandoned(3), store->shared() ? 0 : 1);
  EXPECT_EQ(store->get(id)->status, store->shared() ? job_status::running : job_status::queued);
}

TEST_F(JobStore, RecoveryCancelsAJobWhoseCancelWasRequested) {
  std::atomic<std::int64_t> now{1'000'000};
  options.clock = [&] { return now.load(); };
  store = open_job_store(options);
  auto id = submit_one(*store);
  ASSERT_TRUE(store->claim("dead", 60000));
  EXPECT_EQ(store->cancel(id), cancel_outcome::requested);
  now += 61000;
  EXPECT_EQ(store->recover_abandoned(3), 1);
  EXPECT_EQ(store->get(id)->status, job_status::canceled);
}

TEST_F(JobStore, ExpiredLeasesAreRequeuedAndLiveOnesAreNot) {
  std::atomic<std::int64_t> now{1'000'000};
  options.clock = [&] { return now.load(); };
  store = open_job_store(options);
  auto a = submit_one(*store);
  auto b = submit_one(*store);
  ASSERT_EQ(store->claim("stuck", 1000)->id, a);
  ASSERT_EQ(store->claim("alive", 5000)->id, b);
  now += 2000;
  EXPECT_TRUE(store->renew_lease(b, "alive", 5000));
  EXPECT_FALSE(store->renew_lease(a, "alive", 5000));
  EXPECT_EQ(store->recover_expired(3), 1);
  EXPECT_EQ(store->get(a)->status, job_status::queued);
  EXPECT_EQ(store->get(b)->status, job_status::running);
  // The worker that lost its lease can no longer finish the job.
  EXPECT_FALSE(store->complete(a, "stuck", "{}", {}, 1));
  EXPECT_FALSE(store->result(a));
}

TEST_F(JobStore, ReleaseGivesTheAttemptBack) {
  auto id = submit_one(*store);
  ASSERT_TRUE(store->claim("w", 60000));
  EXPECT_TRUE(store->release(id, "w"));
  auto r = store->get(id);
  EXPECT_EQ(r->status, job_status::queued);
  EXPECT_EQ(r->attempts, 0);
  EXPECT_FALSE(store->release(id, "w"));
}

TEST_F(JobStore, IdempotencyKeyReplaysOrConflicts) {
  idempotency key{"k-1", "hash-a"};
  auto first = store->submit(make_jobs(2), key);
  ASSERT_EQ(first.outcome, submit_outcome::created);
  auto again = store->submit(make_jobs(2), key);
  EXPECT_EQ(again.outcome, submit_outcome::replayed);
  EXPECT_EQ(again.ids, first.ids);
  auto different = store->submit(make_jobs(1), idempotency{"k-1", "hash-b"});
  EXPECT_EQ(different.outcome, submit_outcome::conflict);
  EXPECT_EQ(store->counts()[job_status::queued], 2);
  auto other_key = store->submit(make_jobs(1), idempotency{"k-2", "hash-a"});
  EXPECT_EQ(other_key.outcome, submit_outcome::created);
  EXPECT_EQ(store->counts()[job_status::queued], 3);
}

TEST_F(JobStore, ConcurrentSubmissionsWithOneKeyCreateOneJob) {
  std::vector<std::thread> threads;
  std::atomic<int> created{0}, replayed{0};
  for (int t = 0; t < 8; ++t)
    threads.emplace_back([&] {
      auto out = store->submit(make_jobs(1), idempotency{"same", "h"});
      (out.outcome == submit_outcome::created ? created : replayed)++;
    });
  for (auto& t : threads) t.join();
  EXPECT_EQ(created, 1);
  EXPECT_EQ(replayed, 7);
  EXPECT_EQ(store->counts()[job_status::queued], 1);
}

TEST_F(JobStore, PaginationVisitsEveryJobOnceNewestFirstEvenWhileJobsArrive) {
  store->submit(make_jobs(237), std::nullopt);
  std::vector<std::int64_t> seen;
  std::optional<std::int64_t> before;
  int pages = 0;
  do {
    auto page = store->list(std::nullopt, 50, before);
    for (auto& r : page.jobs) seen.push_back(r.id);
    before = page.next_before;
    ++pages;
    submit_one(*store);  // newer jobs do not disturb the walk back in time
  } while (before);
  EXPECT_EQ(pages, 5);
  ASSERT_EQ(seen.size(), 237u);
  EXPECT_TRUE(std::is_sorted(seen.rbegin(), seen.rend()));
  EXPECT_EQ(std::set<std::int64_t>(seen.begin(), seen.end()).size(), 237u);
  // Exactly a page: no next cursor.
  auto full = store->list(std::nullopt, 50, seen[49] + 1);
  EXPECT_EQ(full.jobs.size(), 50u);
  auto last = store->list(std::nullopt, 50, seen[236] + 1);
  EXPECT_EQ(last.jobs.size(), 1u);
  EXPECT_FALSE(last.next_before);
}

TEST_F(JobStore, ListingFiltersByStatus) {
  store->submit(make_jobs(10), std::nullopt);
  for (int i = 0; i < 4; ++i) {
    auto j = store->claim("w", 60000);
    store->complete(j->id, "w", "{}", {}, 1);
  }
  auto page = store->list(job_status::succeeded, 3, std::nullopt);
  EXPECT_EQ(page.jobs.size(), 3u);
  EXPECT_TRUE(page.next_before);
  auto rest = store->list(job_status::succeeded, 3, page.next_before);
  EXPECT_EQ(rest.jobs.size(), 1u);
  EXPECT_FALSE(rest.next_before);
  for (auto& r : rest.jobs) EXPECT_EQ(r.status, job_status::succeeded);
  EXPECT_EQ(store->list(job_status::queued, 50, std::nullopt).jobs.size(), 6u);
  auto counts = store->counts();
  EXPECT_EQ(counts[job_status::queued], 6);
  EXPECT_EQ(counts[job_status::succeeded], 4);
  EXPECT_EQ(counts[job_status::failed], 0);
}

TEST_F(JobStore, CancelAndRemoveFollowTheJobsState) {
  auto queued = submit_one(*store);
  auto running = submit_one(*store);
  auto done = submit_one(*store);
  EXPECT_EQ(store->cancel(queued), cancel_outcome::canceled);
  EXPECT_EQ(store->get(queued)->status, job_status::canceled);
  EXPECT_EQ(store->cancel(queued), cancel_outcome::already_canceled);
  ASSERT_EQ(store->claim("w", 60000)->id, running);
  ASSERT_EQ(store->claim("w", 60000)->id, done);
  store->complete(done, "w", "{}", {}, 1);
  EXPECT_EQ(store->cancel(running), cancel_outcome::requested);
  EXPECT_TRUE(store->cancel_requested(running));
  EXPECT_EQ(store->get(running)->status, job_status::running);
  EXPECT_EQ(store->cancel(done), cancel_outcome::finished);
  EXPECT_EQ(store->cancel(12345), cancel_outcome::not_found);

  job_status st{};
  EXPECT_EQ(store->remove(running, &st), remove_outcome::not_finished);
  EXPECT_EQ(st, job_status::running);
  EXPECT_EQ(store->remove(done), remove_outcome::removed);
  EXPECT_FALSE(store->get(done));
  EXPECT_FALSE(store->result(done));
  EXPECT_EQ(store->remove(done), remove_outcome::not_found);
  EXPECT_EQ(store->remove(queued), remove_outcome::removed);
}

// ------------------------------------------------------------------ faults

TEST_F(JobStore, InjectedBusyBeforeSubmitLeavesNothingBehind) {
  std::atomic<int> fail_next{SQLITE_BUSY};
  options.fault = [&](std::string_view op) { return op == "submit" ? fail_next.exchange(SQLITE_OK) : SQLITE_OK; };
  store = open_job_store(options);
  try {
    store->submit(make_jobs(5), std::nullopt);
    FAIL() << "expected store_error";
  } catch (const store_error& e) {
    EXPECT_TRUE(e.busy());
  }
  EXPECT_EQ(store->counts()[job_status::queued], 0);
  EXPECT_EQ(store->submit(make_jobs(5), std::nullopt).ids.size(), 5u);  // the store still works
}

TEST_F(JobStore, FailureAtCommitRollsTheWholeBatchBack) {
  std::atomic<int> fail_next{SQLITE_FULL};
  options.fault = [&](std::string_view op) {
    return op == "commit:submit" ? fail_next.exchange(SQLITE_OK) : SQLITE_OK;
  };
  store = open_job_store(options);
  EXPECT_THROW(store->submit(make_jobs(50), idempotency{"key", "h"}), store_error);
  EXPECT_EQ(query(options.path, "SELECT count(*) FROM jobs"), std::vector<std::string>{"0"});
  EXPECT_EQ(query(options.path, "SELECT count(*) FROM idempotency"), std::vector<std::string>{"0"});
  // The key was not consumed by the failed attempt.
  EXPECT_EQ(store->submit(make_jobs(50), idempotency{"key", "h"}).outcome, submit_outcome::created);
}

TEST_F(JobStore, DiskFullAtCompletionKeepsTheJobRunningUntilARetrySucceeds) {
  std::atomic<int> fail_next{SQLITE_OK};
  options.fault = [&](std::string_view op) {
    return op == "commit:complete" ? fail_next.exchange(SQLITE_OK) : SQLITE_OK;
  };
  store = open_job_store(options);
  auto id = submit_one(*store);
  ASSERT_TRUE(store->claim("w", 60000));
  fail_next = SQLITE_FULL;
  try {
    store->complete(id, "w", "{\"r\":1}", {}, 1);
    FAIL() << "expected store_error";
  } catch (const store_error& e) {
    EXPECT_TRUE(e.disk_full());
  }
  EXPECT_EQ(store->get(id)->status, job_status::running);
  EXPECT_FALSE(store->result(id));
  EXPECT_TRUE(store->complete(id, "w", "{\"r\":1}", {}, 1));
  EXPECT_EQ(store->result(id), "{\"r\":1}");
}

TEST_F(JobStore, RealBusyFromAnotherConnectionSurfacesAsBusyAndClears) {
  SKIP_UNLESS_SQLITE();
  options.busy_timeout_ms = 100;
  store = open_job_store(options);
  sqlite3* other = nullptr;
  ASSERT_EQ(sqlite3_open(options.path.c_str(), &other), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(other, "BEGIN IMMEDIATE", nullptr, nullptr, nullptr), SQLITE_OK);
  const auto t0 = std::chrono::steady_clock::now();
  try {
    submit_one(*store);
    FAIL() << "expected store_error";
  } catch (const store_error& e) {
    EXPECT_TRUE(e.busy()) << e.what();
  }
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(3));
  // Readers are not blocked by the writer (WAL).
  EXPECT_EQ(store->counts()[job_status::queued], 0);
  sqlite3_exec(other, "ROLLBACK", nullptr, nullptr, nullptr);
  sqlite3_close(other);
  EXPECT_GT(submit_one(*store), 0);
}

TEST_F(JobStore, RealDiskFullFailsCleanlyAndKeepsTheDatabaseIntact) {
  SKIP_UNLESS_SQLITE();
  store.reset();
  options.max_page_count = 40;  // 40 pages of 4 KiB: a tiny "disk"
  store = open_job_store(options);
  const std::string big = "{\"pad\":\"" + std::string(3000, 'x') + "\"}";
  int accepted = 0;
  bool full = false;
  for (int i = 0; i < 200 && !full; ++i) {
    try {
      submit_one(*store, big);
      ++accepted;
    } catch (const store_error& e) {
      EXPECT_TRUE(e.disk_full()) << e.what();
      full = true;
    }
  }
  ASSERT_TRUE(full);
  ASSERT_GT(accepted, 0);
  EXPECT_EQ(store->counts()[job_status::queued], accepted);
  store.reset();
  EXPECT_EQ(query(options.path, "PRAGMA integrity_check"), std::vector<std::string>{"ok"});
  // With room again, the same file takes new work.
  options.max_page_count.reset();
  store = open_job_store(options);
  EXPECT_GT(submit_one(*store, big), 0);
}

// ------------------------------------------------------------------ PostgreSQL

#define SKIP_UNLESS_POSTGRES() \
  if (!testing::engine_is_postgres()) GTEST_SKIP() << "PostgreSQL behaviour"

TEST(JobStorePostgres, ManyStoresOpeningAtOnceMigrateOnce) {
  SKIP_UNLESS_POSTGRES();
  temp_dir dir;
  store_options o;
  o.path = dir.db();
  // Eight sessions at once, as eight processes starting together would be:
  // without the advisory lock, CREATE TABLE jobs would fail in all but one.
  std::vector<std::thread> threads;
  std::atomic<int> opened{0};
  std::vector<std::string> errors(8);
  for (int t = 0; t < 8; ++t)
    threads.emplace_back([&, t] {
      try {
        auto s = open_job_store(o);
        ++opened;
      } catch (const std::exception& e) {
        errors[t] = e.what();
      }
    });
  for (auto& t : threads) t.join();
  for (auto& e : errors) EXPECT_EQ(e, "");
  EXPECT_EQ(opened, 8);
  EXPECT_EQ(query(o.path, "SELECT count(*) FROM shearfoil_schema"), std::vector<std::string>{"2"});
  EXPECT_EQ(query(o.path, "SELECT max(version) FROM shearfoil_schema"), std::vector<std::string>{"2"});
}

TEST(JobStorePostgres, ANewerSchemaIsRefusedWithOneLine) {
  SKIP_UNLESS_POSTGRES();
  temp_dir dir;
  store_options o;
  o.path = dir.db();
  open_job_store(o);
  query(o.path, "INSERT INTO shearfoil_schema VALUES (7, 0, 'a newer shearfoil')");
  try {
    open_job_store(o);
    FAIL() << "opened a database with a newer schema";
  } catch (const store_error& e) {
    EXPECT_EQ(e.what_kind(), store_error::kind::schema);
    const std::string what = e.what();
    EXPECT_NE(what.find("has schema version 7, newer than this program's 2"), std::string::npos) << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
  }
}

TEST(JobStorePostgres, NotificationsReachAnotherStoreAtOnce) {
  SKIP_UNLESS_POSTGRES();
  temp_dir dir;
  store_options o;
  o.path = dir.db();
  auto api = open_job_store(o);
  auto worker = open_job_store(o);
  std::mutex m;
  std::condition_variable cv;
  int work = 0;
  std::vector<std::int64_t> canceled;
  worker->subscribe({[&] {
                       std::lock_guard l(m);
                       ++work;
                       cv.notify_all();
                     },
                     [&](std::int64_t id) {
                       std::lock_guard l(m);
                       canceled.push_back(id);
                       cv.notify_all();
                     },
                     {},
                     {}});
  {  // the listener reports `work` once when it connects
    std::unique_lock l(m);
    ASSERT_TRUE(cv.wait_for(l, std::chrono::seconds(10), [&] { return work >= 1; }));
  }
  const int before = work;
  const auto t0 = std::chrono::steady_clock::now();
  auto id = submit_one(*api);
  {
    std::unique_lock l(m);
    ASSERT_TRUE(cv.wait_for(l, std::chrono::seconds(2), [&] { return work > before; }));
  }
  // Well under the workers' idle poll (250 ms) and the 0.5 s cancel budget.
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::milliseconds(250));
  ASSERT_TRUE(worker->claim("w", 60000));
  const auto t1 = std::chrono::steady_clock::now();
  EXPECT_EQ(api->cancel(id), cancel_outcome::requested);
  {
    std::unique_lock l(m);
    ASSERT_TRUE(cv.wait_for(l, std::chrono::seconds(2), [&] { return !canceled.empty(); }));
    EXPECT_EQ(canceled, std::vector<std::int64_t>{id});
  }
  EXPECT_LT(std::chrono::steady_clock::now() - t1, std::chrono::milliseconds(250));
}

TEST(JobStorePostgres, HeartbeatsOfOtherProcessesAreListedUntilTheyGoStale) {
  SKIP_UNLESS_POSTGRES();
  temp_dir dir;
  store_options o;
  o.path = dir.db();
  std::atomic<std::int64_t> now{5'000'000};
  o.clock = [&] { return now.load(); };
  auto a = open_job_store(o);
  auto b = open_job_store(o);
  a->heartbeat({"host-a:1:x", "api", "host-a", 1, 0, 0, now, 0});
  b->heartbeat({"host-b:2:y", "worker", "host-b", 2, 2, 1, now, 0});
  auto seen = a->processes(15000);
  ASSERT_EQ(seen.size(), 2u);
  EXPECT_EQ(seen[1].role, "worker");
  EXPECT_EQ(seen[1].workers, 2);
  EXPECT_EQ(seen[1].busy, 1);
  EXPECT_EQ(seen[1].seen_ms, now.load());
  now += 10000;
  a->heartbeat({"host-a:1:x", "api", "host-a", 1, 0, 0, 5'000'000, 0});
  now += 10000;  // b last seen 20 s ago
  seen = b->processes(15000);
  ASSERT_EQ(seen.size(), 1u);
  EXPECT_EQ(seen[0].id, "host-a:1:x");
  a->remove_heartbeat("host-a:1:x");
  EXPECT_TRUE(b->processes(15000).empty());
}

TEST(JobStorePostgres, AnUnreachableServerIsUnavailableWithBackOffAndTheStoreRecovers) {
  SKIP_UNLESS_POSTGRES();
  testing::own_cluster cluster;  // a cluster of its own: this test stops it
  store_options o;
  o.path = cluster.uri();
  o.reconnect_min_ms = 200;
  o.reconnect_max_ms = 400;
  auto store = open_job_store(o);
  auto id = submit_one(*store);
  const std::string script = "bash " SHEARFOIL_SOURCE_DIR "/tests/support/pg_cluster.sh ";
  const std::string dir = testing::shell_output("cat " + cluster.state() + "/dir");
  ASSERT_EQ(std::system(("runuser -u postgres -- $(pg_config --bindir)/pg_ctl -D " + dir +
                         "/data -m fast -w stop >/dev/null 2>&1 || $(pg_config --bindir)/pg_ctl -D " + dir +
                         "/data -m fast -w stop >/dev/null")
                            .c_str()),
            0);
  // The pooled connection is dead: the call fails as `unavailable` (the API
  // answers 503 + Retry-After), and so does the reconnect attempt ...
  for (int i = 0; i < 2; ++i) {
    try {
      store->get(id);
      FAIL() << "a stopped server answered";
    } catch (const store_error& e) {
      EXPECT_TRUE(e.unavailable()) << e.what();
      EXPECT_TRUE(e.busy());
    }
  }
  // ... and within the back-off no connection is even tried: it fails at once.
  const auto t0 = std::chrono::steady_clock::now();
  try {
    store->get(id);
    FAIL() << "a stopped server answered";
  } catch (const store_error& e) {
    EXPECT_NE(std::string(e.what()).find("next attempt in"), std::string::npos) << e.what();
  }
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::milliseconds(50));
  ASSERT_EQ(std::system((script + "restart " + cluster.state() + " >/dev/null 2>&1 || runuser -u postgres -- "
                                  "$(pg_config --bindir)/pg_ctl -D " + dir + "/data -w start -l " + dir + "/log >/dev/null")
                            .c_str()),
            0);
  // Nothing was lost and the same store works again once its back-off ends.
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  std::optional<job_record> r;
  while (!r && std::chrono::steady_clock::now() < give_up) {
    try {
      r = store->get(id);
    } catch (const store_error& e) {
      ASSERT_TRUE(e.unavailable()) << e.what();
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
  }
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, job_status::queued);
  EXPECT_TRUE(store->claim("w", 1000));
}

}  // namespace
}  // namespace shearfoil::server
