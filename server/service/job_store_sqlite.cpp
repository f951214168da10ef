// The SQLite engine of the job store (see job_store.hpp for the contract):
// one database file in WAL mode, used by one serving process (service.cpp
// holds an flock on it), so every job found running at start-up is abandoned.
//
// Connections: a small pool (one per thread that is using the store at that
// moment, each with its own prepared statements and busy_timeout); writers in
// this process are serialised by a mutex before they reach SQLite, so its busy
// handler (which sleeps in steps of milliseconds) is only met when another
// process writes. A page limit (store_options::max_page_count) makes SQLite
// report a full disk for real, for tests.
//
// Schema versions (PRAGMA user_version): 1 = jobs, results, idempotency, meta;
// 2 = jobs.kind, sweep rows and progress columns, the windfields table;
// 3 = the fair queue: jobs.client and jobs.fair_tag, the claim index
// jobs_fair_queue (priority DESC, fair_tag, id) replacing jobs_queue.
// Opening an older file upgrades it in place in the opening transaction; a
// newer one is refused.
//
// Table layout: `jobs` holds one row per job with its large column (the case
// document) last, so that listing and claiming never walk its overflow pages;
// `results` holds one row per succeeded job (its primary key makes a second
// result for the same job impossible); `idempotency` maps an Idempotency-Key
// to the jobs it created; `windfields` holds the stored wind fields (small
// metadata columns first, the document last). Indexes: a partial index over queued jobs in claim
// order, and (status, id) for filtered listings and counts.
#include "service/job_store.hpp"
#include "service/job_store_engines.hpp"

#include <sqlite3.h>

#include <algorithm>
#include <chrono>
#include <mutex>
#include <string>
#include <unordered_map>
#include <utility>

namespace shearfoil::server {

namespace {

// 1: jobs, results, idempotency, meta. 2: jobs.kind and the sweep columns
// (rows, failed_rows, progress_done/total/unit), the windfields table.
// 3: jobs.client and jobs.fair_tag (the fair queue, job_store::submit).
constexpr int schema_version = 3;

const char* const schema_sql = R"sql(
CREATE TABLE IF NOT EXISTS jobs (
  id                 INTEGER PRIMARY KEY AUTOINCREMENT,
  status             TEXT    NOT NULL CHECK (status IN ('queued','running','succeeded','failed','canceled')),
  priority           INTEGER NOT NULL DEFAULT 0,
  attempts           INTEGER NOT NULL DEFAULT 0,
  created_ms         INTEGER NOT NULL,
  updated_ms         INTEGER NOT NULL,
  started_ms         INTEGER,
  finished_ms        INTEGER,
  lease_owner        TEXT,
  lease_expires_ms   INTEGER,
  cancel_requested   INTEGER NOT NULL DEFAULT 0,
  progress_iteration INTEGER,
  progress_residual  REAL,
  cl REAL, cd REAL, cm_le REAL, cm_c4 REAL, converged INTEGER, iterations INTEGER,
  solve_ms           REAL,
  error              TEXT,
  name               TEXT,
  kind               TEXT,
  rows               INTEGER,
  failed_rows        INTEGER,
  progress_done      INTEGER,
  progress_total     INTEGER,
  progress_unit      TEXT,
  client             TEXT    NOT NULL DEFAULT '',
  fair_tag           INTEGER NOT NULL DEFAULT 0,
  case_json          TEXT    NOT NULL
);
CREATE INDEX IF NOT EXISTS jobs_status ON jobs (status, id);
CREATE TABLE IF NOT EXISTS results (
  job_id      INTEGER PRIMARY KEY REFERENCES jobs (id) ON DELETE CASCADE,
  result_json TEXT NOT NULL
);
CREATE TABLE IF NOT EXISTS idempotency (
  key          TEXT PRIMARY KEY,
  request_hash TEXT NOT NULL,
  job_ids      TEXT NOT NULL,
  created_ms   INTEGER NOT NULL
) WITHOUT ROWID;
CREATE TABLE IF NOT EXISTS meta (key TEXT PRIMARY KEY, value TEXT) WITHOUT ROWID;
CREATE TABLE IF NOT EXISTS windfields (
  id            INTEGER PRIMARY KEY AUTOINCREMENT,
  created_ms    INTEGER NOT NULL,
  name          TEXT    NOT NULL DEFAULT '',
  length_unit   TEXT    NOT NULL,
  speed_unit    TEXT    NOT NULL,
  nx            INTEGER NOT NULL,
  nz            INTEGER NOT NULL,
  x0 REAL NOT NULL, z0 REAL NOT NULL, dx REAL NOT NULL, dz REAL NOT NULL,
  bytes         INTEGER,
  document_json TEXT    NOT NULL
);
)sql";

// Columns of `jobs` added after version 1, for upgrading older files (they are
// appended there; new files have them before case_json).
const std::pair<const char*, const char*> added_job_columns[] = {
    {"name", "TEXT"},          {"kind", "TEXT"},           {"rows", "INTEGER"},
    {"failed_rows", "INTEGER"}, {"progress_done", "INTEGER"}, {"progress_total", "INTEGER"},
    {"progress_unit", "TEXT"},
    {"client", "TEXT NOT NULL DEFAULT ''"}, {"fair_tag", "INTEGER NOT NULL DEFAULT 0"},
};

// Columns of `windfields` added after its version-2 layout: `bytes`, the size
// of document_json (what the quota counts; NULL in rows stored before it).
const std::pair<const char*, const char*> added_windfield_columns[] = {{"bytes", "INTEGER"}};

// The stored bytes of the wind fields, rows of older programs included.
const char* const windfield_bytes_sql =
    "SELECT coalesce(sum(coalesce(bytes, length(CAST(document_json AS BLOB)))), 0) FROM windfields";

// Indexes over columns added after version 1: created once those exist.
// The claim order of the fair queue (version 3) replaces jobs_queue
// (priority DESC, id); jobs_client_queue finds a client's last queued tag.
const char* const late_index_sql = R"sql(
DROP INDEX IF EXISTS jobs_queue;
CREATE INDEX IF NOT EXISTS jobs_fair_queue ON jobs (priority DESC, fair_tag, id) WHERE status = 'queued';
CREATE INDEX IF NOT EXISTS jobs_client_queue ON jobs (client, priority, fair_tag) WHERE status = 'queued';
)sql";

#define WINDFIELD_COLUMNS "id, created_ms, name, length_unit, speed_unit, nx, nz, x0, z0, dx, dz"


// Columns read into a job_record, in this order, by read_record().
#define JOB_COLUMNS                                                                     \
  "id, status, priority, attempts, created_ms, updated_ms, started_ms, finished_ms, "   \
  "cancel_requested, progress_iteration, progress_residual, cl, cd, cm_le, cm_c4, "     \
  "converged, iterations, solve_ms, error, name, kind, rows, failed_rows, "              \
  "progress_done, progress_total, progress_unit"

[[noreturn]] void throw_sqlite(sqlite3* db, int rc, std::string_view what) {
  std::string message(what);
  message += ": ";
  message += db ? sqlite3_errmsg(db) : sqlite3_errstr(rc);
  throw store_error(rc & 0xff, message);
}

}  // namespace

store_error::store_error(int code, const std::string& what) : std::runtime_error(what), code_(code) {
  switch (code) {
    case SQLITE_BUSY:
    case SQLITE_LOCKED: kind_ = kind::busy; break;
    case SQLITE_FULL: kind_ = kind::disk_full; break;
    case SQLITE_MISMATCH: kind_ = kind::schema; break;
    default: kind_ = kind::other; break;
  }
}

// ------------------------------------------------------------- statements

namespace {

// A prepared statement borrowed from a connection's cache: binds by 1-based
// index, steps, and resets itself when it goes out of scope.
class statement {
 public:
  statement(sqlite3* db, sqlite3_stmt* s) : db_(db), s_(s) {}
  ~statement() {
    sqlite3_reset(s_);
    sqlite3_clear_bindings(s_);
  }
  statement(const statement&) = delete;
  statement& operator=(const statement&) = delete;

  statement& bind(int i, std::int64_t v) { check(sqlite3_bind_int64(s_, i, v)); return *this; }
  statement& bind(int i, int v) { check(sqlite3_bind_int(s_, i, v)); return *this; }
  statement& bind(int i, double v) { check(sqlite3_bind_double(s_, i, v)); return *this; }
  statement& bind(int i, std::string_view v) {
    check(sqlite3_bind_text(s_, i, v.data(), static_cast<int>(v.size()), SQLITE_TRANSIENT));
    return *this;
  }
  statement& bind_null(int i) { check(sqlite3_bind_null(s_, i)); return *this; }

  // True while a row is available.
  bool step() {
    int rc = sqlite3_step(s_);
    if (rc == SQLITE_ROW) return true;
    if (rc == SQLITE_DONE) return false;
    throw_sqlite(db_, rc, "step");
  }
  // Steps to the end; returns sqlite3_changes.
  int run() {
    while (step()) {
    }
    return sqlite3_changes(db_);
  }

  void reset() {
    sqlite3_reset(s_);
    sqlite3_clear_bindings(s_);
  }

  bool is_null(int c) const { return sqlite3_column_type(s_, c) == SQLITE_NULL; }
  std::int64_t i64(int c) const { return sqlite3_column_int64(s_, c); }
  int i32(int c) const { return sqlite3_column_int(s_, c); }
  double f64(int c) const { return sqlite3_column_double(s_, c); }
  std::string text(int c) const {
    auto p = reinterpret_cast<const char*>(sqlite3_column_text(s_, c));
    return p ? std::string(p, static_cast<std::size_t>(sqlite3_column_bytes(s_, c))) : std::string();
  }

 private:
  void check(int rc) {
    if (rc != SQLITE_OK) throw_sqlite(db_, rc, "bind");
  }
  sqlite3* db_;
  sqlite3_stmt* s_;
};

job_record read_record(const statement& s, bool with_case) {
  job_record r;
  r.id = s.i64(0);
  r.status = parse_job_status(s.text(1)).value_or(job_status::failed);
  r.priority = s.i32(2);
  r.attempts = s.i32(3);
  r.created_ms = s.i64(4);
  r.updated_ms = s.i64(5);
  if (!s.is_null(6)) r.started_ms = s.i64(6);
  if (!s.is_null(7)) r.finished_ms = s.i64(7);
  r.cancel_requested = s.i32(8) != 0;
  if (!s.is_null(9)) r.progress_iteration = s.i32(9);
  if (!s.is_null(10)) r.progress_residual = s.f64(10);
  if (!s.is_null(11)) {
    result_summary m;
    m.cl = s.f64(11);
    m.cd = s.f64(12);
    m.cm_le = s.f64(13);
    m.cm_c4 = s.f64(14);
    m.converged = s.i32(15) != 0;
    m.iterations = s.i32(16);
    r.summary = m;
  } else if (!s.is_null(21)) {
    result_summary m;
    m.sweep = true;
    m.converged = s.i32(15) != 0;
    m.rows = s.i32(21);
    m.failed_rows = s.i32(22);
    r.summary = m;
  }
  if (!s.is_null(17)) r.solve_ms = s.f64(17);
  r.error = s.text(18);
  r.name = s.text(19);
  r.kind = s.text(20);
  if (!s.is_null(23)) r.sweep = sweep_progress{s.i32(23), s.i32(24), s.text(25)};
  if (with_case) r.case_json = s.text(26);
  return r;
}

windfield_meta read_windfield(const statement& s) {
  windfield_meta m;
  m.id = s.i64(0);
  m.created_ms = s.i64(1);
  m.name = s.text(2);
  m.length_unit = s.text(3);
  m.speed_unit = s.text(4);
  m.nx = s.i32(5);
  m.nz = s.i32(6);
  m.x0 = s.f64(7);
  m.z0 = s.f64(8);
  m.dx = s.f64(9);
  m.dz = s.f64(10);
  return m;
}

std::string ids_to_text(const std::vector<std::int64_t>& ids) {
  std::string out;
  for (auto id : ids) {
    if (!out.empty()) out += ',';
    out += std::to_string(id);
  }
  return out;
}

std::vector<std::int64_t> ids_from_text(const std::string& text) {
  std::vector<std::int64_t> ids;
  std::size_t start = 0;
  while (start < text.size()) {
    auto comma = text.find(',', start);
    if (comma == std::string::npos) comma = text.size();
    ids.push_back(std::stoll(text.substr(start, comma - start)));
    start = comma + 1;
  }
  return ids;
}

}  // namespace

// ------------------------------------------------------------- the engine

class sqlite_job_store final : public job_store {
 public:
  explicit sqlite_job_store(store_options options);
  ~sqlite_job_store() override;

  submit_outcome submit(std::span<const new_job> jobs, const std::optional<idempotency>& key) override;
  std::optional<claimed_job> claim(std::string_view owner, std::int64_t lease_ms) override;
  bool renew_lease(std::int64_t id, std::string_view owner, std::int64_t lease_ms) override;
  bool record_progress(std::int64_t id, std::string_view owner, int iteration, double residual) override;
  bool record_sweep_progress(std::int64_t id, std::string_view owner, const sweep_progress& progress) override;
  bool complete(std::int64_t id, std::string_view owner, const std::string& result_json,
                const result_summary& summary, double solve_ms) override;
  completed_and_claimed complete_and_claim(std::int64_t id, std::string_view owner, const std::string& result_json,
                                           const result_summary& summary, double solve_ms, bool claim_next,
                                           std::int64_t lease_ms) override;
  bool fail(std::int64_t id, std::string_view owner, const std::string& error) override;
  bool finish_canceled(std::int64_t id, std::string_view owner, const std::optional<std::string>& partial_result,
                       const result_summary& summary) override;
  bool release(std::int64_t id, std::string_view owner, int max_attempts) override;
  int recover_abandoned(int max_attempts) override;
  int recover_expired(int max_attempts) override;
  cancel_outcome cancel(std::int64_t id) override;
  bool cancel_requested(std::int64_t id) override;
  remove_outcome remove(std::int64_t id, job_status* status_out) override;
  std::optional<job_record> get(std::int64_t id, bool with_case) override;
  std::optional<std::string> result(std::int64_t id) override;
  job_page list(std::optional<job_status> status, int limit, std::optional<std::int64_t> before) override;
  std::map<job_status, std::int64_t> counts() override;
  windfield_meta insert_windfield(const windfield_meta& meta, const std::string& document_json) override;
  std::optional<windfield_record> get_windfield(std::int64_t id, bool with_document) override;
  windfield_page list_windfields(int limit, int offset) override;
  windfield_remove_result remove_windfield(std::int64_t id) override;
  std::int64_t windfield_bytes() override;
  windfield_page list_windfields_before(int limit, std::optional<std::int64_t> before) override;
  void heartbeat(const process_heartbeat& self) override;
  void remove_heartbeat(const std::string& id) override;
  std::vector<process_heartbeat> processes(std::int64_t max_age_ms) override;
  void probe_writable(std::size_t room) override;
  void checkpoint() override;
  const char* engine() const override { return "sqlite"; }
  bool shared() const override { return false; }

  struct connection;  // one SQLite connection and its prepared statements

 private:
  class lease;  // RAII loan of a connection from the pool
  lease borrow();
  template <class F>
  auto write(std::string_view operation, F&& body);

  std::mutex pool_mutex_;
  std::vector<std::unique_ptr<connection>> idle_;
  std::timed_mutex write_mutex_;
  // One process per file: its own heartbeat is the only one, kept here.
  std::mutex heartbeat_mutex_;
  std::optional<process_heartbeat> self_;
};

// ------------------------------------------------------------- connections

struct sqlite_job_store::connection {
  sqlite3* db = nullptr;
  std::unordered_map<std::string_view, sqlite3_stmt*> cache;

  ~connection() {
    for (auto& [sql, s] : cache) sqlite3_finalize(s);
    if (db) sqlite3_close_v2(db);
  }

  // `sql` must outlive the connection (a string literal): it keys the cache.
  statement prepare(std::string_view sql) {
    auto it = cache.find(sql);
    if (it == cache.end()) {
      sqlite3_stmt* s = nullptr;
      int rc = sqlite3_prepare_v3(db, sql.data(), static_cast<int>(sql.size()),
                                  SQLITE_PREPARE_PERSISTENT, &s, nullptr);
      if (rc != SQLITE_OK) throw_sqlite(db, rc, "prepare");
      it = cache.emplace(sql, s).first;
    }
    return statement(db, it->second);
  }

  void exec(const char* sql) {
    char* err = nullptr;
    int rc = sqlite3_exec(db, sql, nullptr, nullptr, &err);
    if (rc != SQLITE_OK) {
      std::string message = err ? err : sqlite3_errstr(rc);
      sqlite3_free(err);
      throw store_error(rc & 0xff, std::string(sql).substr(0, 40) + ": " + message);
    }
  }
};

class sqlite_job_store::lease {
 public:
  lease(sqlite_job_store& store, std::unique_ptr<connection> c) : store_(store), c_(std::move(c)) {}
  ~lease() {
    if (!c_) return;
    // A connection left inside a transaction (it cannot happen through
    // write(), but be safe) is closed rather than returned.
    if (!sqlite3_get_autocommit(c_->db)) return;
    std::lock_guard lock(store_.pool_mutex_);
    store_.idle_.push_back(std::move(c_));
  }
  lease(lease&&) = default;
  connection* operator->() { return c_.get(); }
  connection& operator*() { return *c_; }

 private:
  sqlite_job_store& store_;
  std::unique_ptr<connection> c_;
};

sqlite_job_store::lease sqlite_job_store::borrow() {
  {
    std::lock_guard lock(pool_mutex_);
    if (!idle_.empty()) {
      auto c = std::move(idle_.back());
      idle_.pop_back();
      return lease(*this, std::move(c));
    }
  }
  auto c = std::make_unique<connection>();
  int rc = sqlite3_open_v2(options_.path.c_str(), &c->db,
                           SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_NOMUTEX,
                           nullptr);
  if (rc != SQLITE_OK) throw_sqlite(c->db, rc, "open " + options_.path);
  sqlite3_busy_timeout(c->db, options_.busy_timeout_ms);
  c->exec(options_.synchronous_full ? "PRAGMA synchronous=FULL" : "PRAGMA synchronous=NORMAL");
  c->exec("PRAGMA foreign_keys=ON");
  if (!options_.auto_checkpoint) c->exec("PRAGMA wal_autocheckpoint=0");
  if (options_.max_page_count) {
    std::string sql = "PRAGMA max_page_count=" + std::to_string(*options_.max_page_count);
    c->exec(sql.c_str());
  }
  return lease(*this, std::move(c));
}

// Runs body(connection&) inside BEGIN IMMEDIATE ... COMMIT, serialised with the
// other writers of this process; rolls back and rethrows on any exception.
// The wait for the write lock (this process's writers, then another
// process's, through SQLite's busy handler) is bounded by busy_timeout_ms in
// all: past it the write fails with SQLITE_BUSY (the API: 503 + Retry-After)
// instead of queueing behind the writers before it, each with a timeout of its own.
template <class F>
auto sqlite_job_store::write(std::string_view operation, F&& body) {
  auto inject = [&](std::string_view op) {
    if (!options_.fault) return;
    if (int rc = options_.fault(op); rc != SQLITE_OK)
      throw store_error(rc & 0xff, std::string(op) + ": injected " + sqlite3_errstr(rc));
  };
  auto c = borrow();
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(options_.busy_timeout_ms);
  std::unique_lock lock(write_mutex_, std::defer_lock);
  if (!lock.try_lock_until(deadline))
    throw store_error(SQLITE_BUSY, std::string(operation) + ": the write lock was not free within " +
                                       std::to_string(options_.busy_timeout_ms) + " ms (this process's writers)");
  const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
  sqlite3_busy_timeout(c->db, static_cast<int>(std::max<long long>(1, left.count())));
  try {
    inject(operation);
    c->prepare("BEGIN IMMEDIATE").run();
  } catch (const store_error& e) {
    if (e.busy())
      throw store_error(SQLITE_BUSY, std::string(operation) + ": the write lock was not free within " +
                                         std::to_string(options_.busy_timeout_ms) +
                                         " ms (another process is writing to the database file)");
    if (e.disk_full()) note_full();
    throw;
  }
  try {
    auto value = body(*c);
    inject(std::string("commit:") + std::string(operation));
    c->prepare("COMMIT").run();
    return value;
  } catch (const store_error& e) {
    if (!sqlite3_get_autocommit(c->db)) sqlite3_exec(c->db, "ROLLBACK", nullptr, nullptr, nullptr);
    if (e.disk_full()) note_full();
    throw;
  } catch (...) {
    if (!sqlite3_get_autocommit(c->db)) sqlite3_exec(c->db, "ROLLBACK", nullptr, nullptr, nullptr);
    throw;
  }
}

sqlite_job_store::sqlite_job_store(store_options options) : job_store(std::move(options)) {
  auto c = borrow();
  // A new file frees the pages of deleted rows (a deleted wind field's
  // megabytes) with PRAGMA incremental_vacuum; the mode can only be chosen
  // before the first table exists, so older files keep reusing their free
  // pages instead of giving them back (VACUUM, offline, converts one).
  c->exec("PRAGMA auto_vacuum=INCREMENTAL");
  // journal_mode is persistent in the file; setting it needs no transaction.
  c->exec("PRAGMA journal_mode=WAL");
  std::lock_guard lock(write_mutex_);
  c->exec("BEGIN IMMEDIATE");
  try {
    int version = 0;
    {
      // Reset before the DDL below: DROP INDEX refuses to run beside an
      // unfinished statement ("database table is locked").
      auto v = c->prepare("PRAGMA user_version");
      version = v.step() ? v.i32(0) : 0;
    }
    if (version > schema_version)
      throw store_error(SQLITE_MISMATCH, "database " + options_.path + " has schema version " +
                                             std::to_string(version) + ", newer than this program's");
    // CREATE ... IF NOT EXISTS adds what an older file lacks (the windfields
    // table of version 2); its missing jobs columns are appended.
    c->exec(schema_sql);
    std::vector<std::string> have;
    {
      auto cols = c->prepare("SELECT name FROM pragma_table_info('jobs')");
      while (cols.step()) have.push_back(cols.text(0));
    }
    for (auto [column, type] : added_job_columns)
      if (std::find(have.begin(), have.end(), column) == have.end())
        c->exec((std::string("ALTER TABLE jobs ADD COLUMN ") + column + " " + type).c_str());
    have.clear();
    {
      auto cols = c->prepare("SELECT name FROM pragma_table_info('windfields')");
      while (cols.step()) have.push_back(cols.text(0));
    }
    for (auto [column, type] : added_windfield_columns)
      if (std::find(have.begin(), have.end(), column) == have.end())
        c->exec((std::string("ALTER TABLE windfields ADD COLUMN ") + column + " " + type).c_str());

    c->exec(late_index_sql);
    c->exec(("PRAGMA user_version=" + std::to_string(schema_version)).c_str());
    c->exec("COMMIT");
  } catch (...) {
    sqlite3_exec(c->db, "ROLLBACK", nullptr, nullptr, nullptr);
    throw;
  }
}

sqlite_job_store::~sqlite_job_store() = default;

std::unique_ptr<job_store> open_sqlite_store(store_options options) {
  return std::make_unique<sqlite_job_store>(std::move(options));
}


// ------------------------------------------------------------- submission

namespace {

constexpr std::size_t insert_chunk = 128;

// The text of an INSERT of n rows (1 <= n <= insert_chunk), built once per n
// and kept for the life of the program (the statement cache keys on it).
std::string_view multi_row_insert(std::size_t n) {
  static const std::vector<std::string> texts = [] {
    std::vector<std::string> t(insert_chunk + 1);
    for (std::size_t rows = 1; rows <= insert_chunk; ++rows) {
      std::string sql =
          "INSERT INTO jobs (status, priority, created_ms, updated_ms, case_json, name, kind, client, fair_tag) "
          "VALUES ";
      for (std::size_t r = 0; r < rows; ++r) {
        if (r) sql += ", ";
        sql += "('queued'";
        for (int k = 1; k <= 8; ++k) sql += ", ?" + std::to_string(8 * r + k);
        sql += ')';
      }
      sql += " RETURNING id";
      t[rows] = std::move(sql);
    }
    return t;
  }();
  return texts.at(n);
}

}  // namespace

submit_outcome sqlite_job_store::submit(std::span<const new_job> jobs, const std::optional<idempotency>& key) {
  const auto now = now_ms();
  return write("submit", [&](connection& c) {
    submit_outcome out;
    if (key) {
      auto q = c.prepare("SELECT request_hash, job_ids FROM idempotency WHERE key = ?1");
      q.bind(1, key->key);
      if (q.step()) {
        out.outcome = q.text(0) == key->request_hash ? submit_outcome::replayed : submit_outcome::conflict;
        out.ids = ids_from_text(q.text(1));
        return out;
      }
    }
    const auto tags = fair_tags(jobs, [&](const std::vector<fair_key>& keys) {
      std::vector<std::int64_t> first;
      auto q = c.prepare(
          "SELECT max(coalesce((SELECT min(fair_tag) FROM jobs WHERE status = 'queued' AND priority = ?1), 0), "
          "           coalesce((SELECT max(fair_tag) + 1 FROM jobs WHERE status = 'queued' AND client = ?2 "
          "                     AND priority = ?1), 0))");
      for (auto& k : keys) {
        q.bind(1, k.priority).bind(2, k.client);
        first.push_back(q.step() ? q.i64(0) : 0);
        q.reset();
      }
      return first;
    });
    // One INSERT of up to insert_chunk rows at a time (8 parameters a row).
    for (std::size_t at = 0; at < jobs.size(); at += insert_chunk) {
      const std::size_t n = std::min(insert_chunk, jobs.size() - at);
      auto ins = c.prepare(multi_row_insert(n));
      for (std::size_t r = 0; r < n; ++r) {
        const auto& j = jobs[at + r];
        const int b = static_cast<int>(8 * r);
        ins.bind(b + 1, j.priority).bind(b + 2, now).bind(b + 3, now).bind(b + 4, j.case_json);
        if (j.name.empty()) ins.bind_null(b + 5);
        else ins.bind(b + 5, j.name);
        if (j.kind.empty()) ins.bind_null(b + 6);
        else ins.bind(b + 6, j.kind);
        ins.bind(b + 7, j.client).bind(b + 8, tags[at + r]);
      }
      std::vector<std::int64_t> ids;
      while (ins.step()) ids.push_back(ins.i64(0));
      if (ids.size() != n)
        throw store_error(SQLITE_INTERNAL, "submit: inserted " + std::to_string(ids.size()) + " of " +
                                               std::to_string(n) + " jobs");
      // RETURNING comes in no promised order; the rowids follow VALUES order.
      std::sort(ids.begin(), ids.end());
      out.ids.insert(out.ids.end(), ids.begin(), ids.end());
    }
    if (key) {
      auto k = c.prepare(
          "INSERT INTO idempotency (key, request_hash, job_ids, created_ms) VALUES (?1, ?2, ?3, ?4)");
      k.bind(1, key->key).bind(2, key->request_hash).bind(3, ids_to_text(out.ids)).bind(4, now);
      k.run();
    }
    out.outcome = submit_outcome::created;
    return out;
  });
}

// ------------------------------------------------------------- the worker side

namespace {
// Claims the next job in the caller's write transaction. INDEXED BY: left to
// itself the planner may prefer (status, id) and sort every queued job; the
// partial index yields the next job directly.
std::optional<claimed_job> claim_in(sqlite_job_store::connection& c, std::string_view owner, std::int64_t lease_ms,
                                    std::int64_t now);
}  // namespace

std::optional<claimed_job> sqlite_job_store::claim(std::string_view owner, std::int64_t lease_ms) {
  const auto now = now_ms();
  return write("claim", [&](connection& c) { return claim_in(c, owner, lease_ms, now); });
}

namespace {
std::optional<claimed_job> claim_in(sqlite_job_store::connection& c, std::string_view owner, std::int64_t lease_ms,
                                    std::int64_t now) {
  auto s = c.prepare(
      "UPDATE jobs SET status = 'running', lease_owner = ?1, lease_expires_ms = ?2, "
      "started_ms = ?3, updated_ms = ?3, attempts = attempts + 1, "
      "progress_iteration = NULL, progress_residual = NULL, progress_done = NULL, "
      "progress_total = NULL, progress_unit = NULL "
      "WHERE id = (SELECT id FROM jobs INDEXED BY jobs_fair_queue WHERE status = 'queued' "
      "            ORDER BY priority DESC, fair_tag, id LIMIT 1) "
      "RETURNING id, case_json, attempts");
  s.bind(1, owner).bind(2, now + lease_ms).bind(3, now);
  std::optional<claimed_job> job;
  if (s.step()) job = claimed_job{s.i64(0), s.text(1), s.i32(2)};
  while (s.step()) {
  }  // step to SQLITE_DONE before COMMIT
  return job;
}
}  // namespace

bool sqlite_job_store::renew_lease(std::int64_t id, std::string_view owner, std::int64_t lease_ms) {
  const auto now = now_ms();
  return write("renew_lease", [&](connection& c) {
    auto s = c.prepare(
        "UPDATE jobs SET lease_expires_ms = ?3 "
        "WHERE id = ?1 AND status = 'running' AND lease_owner = ?2");
    s.bind(1, id).bind(2, owner).bind(3, now + lease_ms);
    return s.run() == 1;
  });
}

bool sqlite_job_store::record_progress(std::int64_t id, std::string_view owner, int iteration, double residual) {
  const auto now = now_ms();
  return write("progress", [&](connection& c) {
    auto s = c.prepare(
        "UPDATE jobs SET progress_iteration = ?3, progress_residual = ?4, updated_ms = ?5 "
        "WHERE id = ?1 AND status = 'running' AND lease_owner = ?2");
    s.bind(1, id).bind(2, owner).bind(3, iteration).bind(4, residual).bind(5, now);
    return s.run() == 1;
  });
}

bool sqlite_job_store::record_sweep_progress(std::int64_t id, std::string_view owner, const sweep_progress& p) {
  const auto now = now_ms();
  return write("progress", [&](connection& c) {
    auto s = c.prepare(
        "UPDATE jobs SET progress_done = ?3, progress_total = ?4, progress_unit = ?5, updated_ms = ?6 "
        "WHERE id = ?1 AND status = 'running' AND lease_owner = ?2");
    s.bind(1, id).bind(2, owner).bind(3, p.done).bind(4, p.total).bind(5, p.unit).bind(6, now);
    return s.run() == 1;
  });
}

namespace {
// Finishes a job under its lease with its result row, in the caller's
// transaction: the status (succeeded, or canceled for a sweep that keeps its
// rows), the summary columns (coefficients NULL for a sweep, rows NULL for a
// single case). Returns false when `owner` does not hold the lease.
bool finish_with_result(sqlite_job_store::connection& c, std::int64_t id, std::string_view owner, std::int64_t now,
                        std::string_view status, const std::string& result_json, const result_summary& m,
                        std::optional<double> solve_ms) {
  auto s = c.prepare(
      "UPDATE jobs SET status = ?11, finished_ms = ?3, updated_ms = ?3, "
      "lease_owner = NULL, lease_expires_ms = NULL, cl = ?4, cd = ?5, cm_le = ?6, cm_c4 = ?7, "
      "converged = ?8, iterations = ?9, solve_ms = ?10, error = NULL, rows = ?12, failed_rows = ?13 "
      "WHERE id = ?1 AND status = 'running' AND lease_owner = ?2");
  s.bind(1, id).bind(2, owner).bind(3, now).bind(8, m.converged ? 1 : 0).bind(11, status);
  if (m.sweep) {
    for (int i : {4, 5, 6, 7, 9}) s.bind_null(i);
    s.bind(12, m.rows).bind(13, m.failed_rows);
  } else {
    s.bind(4, m.cl).bind(5, m.cd).bind(6, m.cm_le).bind(7, m.cm_c4).bind(9, m.iterations);
    s.bind_null(12).bind_null(13);
  }
  if (solve_ms) s.bind(10, *solve_ms);
  else s.bind_null(10);
  if (s.run() != 1) return false;
  auto r = c.prepare("INSERT INTO results (job_id, result_json) VALUES (?1, ?2)");
  r.bind(1, id).bind(2, result_json);
  r.run();
  return true;
}
}  // namespace

bool sqlite_job_store::complete(std::int64_t id, std::string_view owner, const std::string& result_json,
                         const result_summary& m, double solve_ms) {
  const auto now = now_ms();
  return write("complete", [&](connection& c) {
    return finish_with_result(c, id, owner, now, "succeeded", result_json, m, solve_ms);
  });
}

completed_and_claimed sqlite_job_store::complete_and_claim(std::int64_t id, std::string_view owner,
                                                           const std::string& result_json, const result_summary& m,
                                                           double solve_ms, bool claim_next, std::int64_t lease_ms) {
  const auto now = now_ms();
  return write("complete", [&](connection& c) {
    completed_and_claimed out;
    out.completed = finish_with_result(c, id, owner, now, "succeeded", result_json, m, solve_ms);
    if (claim_next) out.next = claim_in(c, owner, lease_ms, now);
    return out;
  });
}

bool sqlite_job_store::fail(std::int64_t id, std::string_view owner, const std::string& error) {
  const auto now = now_ms();
  return write("fail", [&](connection& c) {
    auto s = c.prepare(
        "UPDATE jobs SET status = 'failed', finished_ms = ?3, updated_ms = ?3, error = ?4, "
        "lease_owner = NULL, lease_expires_ms = NULL "
        "WHERE id = ?1 AND status = 'running' AND lease_owner = ?2");
    s.bind(1, id).bind(2, owner).bind(3, now).bind(4, error);
    return s.run() == 1;
  });
}

bool sqlite_job_store::finish_canceled(std::int64_t id, std::string_view owner,
                                const std::optional<std::string>& partial_result, const result_summary& m) {
  const auto now = now_ms();
  return write("finish_canceled", [&](connection& c) {
    if (partial_result) return finish_with_result(c, id, owner, now, "canceled", *partial_result, m, std::nullopt);
    auto s = c.prepare(
        "UPDATE jobs SET status = 'canceled', finished_ms = ?3, updated_ms = ?3, "
        "lease_owner = NULL, lease_expires_ms = NULL "
        "WHERE id = ?1 AND status = 'running' AND lease_owner = ?2");
    s.bind(1, id).bind(2, owner).bind(3, now);
    return s.run() == 1;
  });
}

bool sqlite_job_store::release(std::int64_t id, std::string_view owner, int max_attempts) {
  const auto now = now_ms();
  return write("release", [&](connection& c) {
    if (max_attempts > 0) {
      // The attempt counts; a job that used its last one fails for good.
      auto s = c.prepare(
          "UPDATE jobs SET "
          "  status = CASE WHEN attempts >= ?4 THEN 'failed' ELSE 'queued' END, "
          "  error = CASE WHEN attempts >= ?4 THEN 'interrupted by a server shutdown in each of its ' || "
          "    attempts || ' attempts' ELSE NULL END, "
          "  finished_ms = CASE WHEN attempts >= ?4 THEN ?3 ELSE NULL END, "
          "  started_ms = CASE WHEN attempts >= ?4 THEN started_ms ELSE NULL END, "
          "  updated_ms = ?3, lease_owner = NULL, lease_expires_ms = NULL, "
          "  progress_iteration = NULL, progress_residual = NULL, progress_done = NULL, "
          "  progress_total = NULL, progress_unit = NULL "
          "WHERE id = ?1 AND status = 'running' AND lease_owner = ?2");
      s.bind(1, id).bind(2, owner).bind(3, now).bind(4, max_attempts);
      return s.run() == 1;
    }
    auto s = c.prepare(
        "UPDATE jobs SET status = 'queued', updated_ms = ?3, started_ms = NULL, "
        "attempts = max(attempts - 1, 0), lease_owner = NULL, lease_expires_ms = NULL, "
        "progress_iteration = NULL, progress_residual = NULL, progress_done = NULL, "
        "progress_total = NULL, progress_unit = NULL "
        "WHERE id = ?1 AND status = 'running' AND lease_owner = ?2");
    s.bind(1, id).bind(2, owner).bind(3, now);
    return s.run() == 1;
  });
}

namespace {
// The recovery statement shared by start-up and lease expiry; ?3 selects
// which running jobs it applies to (any, or only those with an expired lease).
const char* const recover_sql =
    "UPDATE jobs SET "
    "  status = CASE WHEN cancel_requested THEN 'canceled' "
    "                WHEN attempts >= ?1 THEN 'failed' ELSE 'queued' END, "
    "  error = CASE WHEN cancel_requested THEN NULL "
    "               WHEN attempts >= ?1 THEN 'abandoned after ' || attempts || "
    "                 ' attempts: the worker running it stopped without finishing (' || ?4 || ')' "
    "               ELSE NULL END, "
    "  finished_ms = CASE WHEN cancel_requested OR attempts >= ?1 THEN ?2 ELSE NULL END, "
    "  started_ms = CASE WHEN cancel_requested OR attempts >= ?1 THEN started_ms ELSE NULL END, "
    "  updated_ms = ?2, lease_owner = NULL, lease_expires_ms = NULL, "
    "  progress_iteration = NULL, progress_residual = NULL, progress_done = NULL, "
    "  progress_total = NULL, progress_unit = NULL "
    "WHERE status = 'running' AND (?3 = 0 OR lease_expires_ms < ?2)";
}  // namespace

int sqlite_job_store::recover_abandoned(int max_attempts) {
  const auto now = now_ms();
  return write("recover", [&](connection& c) {
    auto s = c.prepare(recover_sql);
    s.bind(1, max_attempts).bind(2, now).bind(3, 0).bind(4, std::string_view("process exited"));
    return s.run();
  });
}

int sqlite_job_store::recover_expired(int max_attempts) {
  const auto now = now_ms();
  return write("recover", [&](connection& c) {
    auto s = c.prepare(recover_sql);
    s.bind(1, max_attempts).bind(2, now).bind(3, 1).bind(4, std::string_view("lease expired"));
    return s.run();
  });
}

// ------------------------------------------------------------- the API side

cancel_outcome sqlite_job_store::cancel(std::int64_t id) {
  const auto now = now_ms();
  return write("cancel", [&](connection& c) {
    auto q = c.prepare("SELECT status FROM jobs WHERE id = ?1");
    q.bind(1, id);
    if (!q.step()) return cancel_outcome::not_found;
    auto status = parse_job_status(q.text(0)).value_or(job_status::failed);
    switch (status) {
      case job_status::queued: {
        auto s = c.prepare(
            "UPDATE jobs SET status = 'canceled', cancel_requested = 1, finished_ms = ?2, "
            "updated_ms = ?2 WHERE id = ?1");
        s.bind(1, id).bind(2, now);
        s.run();
        return cancel_outcome::canceled;
      }
      case job_status::running: {
        auto s = c.prepare("UPDATE jobs SET cancel_requested = 1, updated_ms = ?2 WHERE id = ?1");
        s.bind(1, id).bind(2, now);
        s.run();
        return cancel_outcome::requested;
      }
      case job_status::canceled: return cancel_outcome::already_canceled;
      default: return cancel_outcome::finished;
    }
  });
}

bool sqlite_job_store::cancel_requested(std::int64_t id) {
  auto c = borrow();
  auto s = c->prepare("SELECT cancel_requested FROM jobs WHERE id = ?1");
  s.bind(1, id);
  return s.step() && s.i32(0) != 0;
}

remove_outcome sqlite_job_store::remove(std::int64_t id, job_status* status_out) {
  return write("remove", [&](connection& c) {
    auto q = c.prepare("SELECT status FROM jobs WHERE id = ?1");
    q.bind(1, id);
    if (!q.step()) return remove_outcome::not_found;
    auto status = parse_job_status(q.text(0)).value_or(job_status::failed);
    if (status_out) *status_out = status;
    if (!is_terminal(status)) return remove_outcome::not_finished;
    auto r = c.prepare("DELETE FROM results WHERE job_id = ?1");
    r.bind(1, id);
    r.run();
    auto s = c.prepare("DELETE FROM jobs WHERE id = ?1");
    s.bind(1, id);
    s.run();
    // An Idempotency-Key that named this job goes with it: replaying it
    // would answer with a job that no longer exists.
    auto k = c.prepare("DELETE FROM idempotency WHERE ',' || job_ids || ',' LIKE '%,' || ?1 || ',%'");
    k.bind(1, id);
    k.run();
    return remove_outcome::removed;
  });
}

std::optional<job_record> sqlite_job_store::get(std::int64_t id, bool with_case) {
  auto c = borrow();
  if (with_case) {
    auto s = c->prepare("SELECT " JOB_COLUMNS ", case_json FROM jobs WHERE id = ?1");
    s.bind(1, id);
    if (!s.step()) return std::nullopt;
    return read_record(s, true);
  }
  auto s = c->prepare("SELECT " JOB_COLUMNS " FROM jobs WHERE id = ?1");
  s.bind(1, id);
  if (!s.step()) return std::nullopt;
  return read_record(s, false);
}

std::optional<std::string> sqlite_job_store::result(std::int64_t id) {
  auto c = borrow();
  auto s = c->prepare("SELECT result_json FROM results WHERE job_id = ?1");
  s.bind(1, id);
  if (!s.step()) return std::nullopt;
  return s.text(0);
}

job_page sqlite_job_store::list(std::optional<job_status> status, int limit, std::optional<std::int64_t> before) {
  auto c = borrow();
  const std::int64_t bound = before.value_or(INT64_MAX);
  job_page page;
  auto collect = [&](statement& s) {
    while (s.step()) {
      if (static_cast<int>(page.jobs.size()) == limit) {
        page.next_before = page.jobs.back().id;
        break;
      }
      page.jobs.push_back(read_record(s, false));
    }
  };
  if (status) {
    auto s = c->prepare("SELECT " JOB_COLUMNS
                        " FROM jobs WHERE status = ?1 AND id < ?2 ORDER BY id DESC LIMIT ?3");
    s.bind(1, std::string_view(to_string(*status))).bind(2, bound).bind(3, limit + 1);
    collect(s);
  } else {
    auto s = c->prepare("SELECT " JOB_COLUMNS " FROM jobs WHERE id < ?1 ORDER BY id DESC LIMIT ?2");
    s.bind(1, bound).bind(2, limit + 1);
    collect(s);
  }
  return page;
}

std::map<job_status, std::int64_t> sqlite_job_store::counts() {
  auto c = borrow();
  std::map<job_status, std::int64_t> out;
  for (auto s : {job_status::queued, job_status::running, job_status::succeeded,
                 job_status::failed, job_status::canceled})
    out[s] = 0;
  auto s = c->prepare("SELECT status, count(*) FROM jobs GROUP BY status");
  while (s.step())
    if (auto st = parse_job_status(s.text(0))) out[*st] = s.i64(1);
  return out;
}

// ------------------------------------------------------------- wind fields

windfield_meta sqlite_job_store::insert_windfield(const windfield_meta& meta, const std::string& document_json) {
  const auto now = now_ms();
  const auto size = static_cast<std::int64_t>(document_json.size());
  return write("windfield_insert", [&](connection& c) {
    if (options_.windfield_quota_bytes > 0) {
      auto q = c.prepare(windfield_bytes_sql);
      const std::int64_t stored = q.step() ? q.i64(0) : 0;
      if (stored + size > options_.windfield_quota_bytes)
        throw windfield_quota_error(stored, size, options_.windfield_quota_bytes);
    }
    auto s = c.prepare(
        "INSERT INTO windfields (created_ms, name, length_unit, speed_unit, nx, nz, x0, z0, dx, dz, "
        "document_json, bytes) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12)");
    s.bind(1, now).bind(2, meta.name).bind(3, meta.length_unit).bind(4, meta.speed_unit);
    s.bind(5, meta.nx).bind(6, meta.nz).bind(7, meta.x0).bind(8, meta.z0).bind(9, meta.dx).bind(10, meta.dz);
    s.bind(11, document_json).bind(12, size);
    s.run();
    windfield_meta stored = meta;
    stored.id = sqlite3_last_insert_rowid(c.db);
    stored.created_ms = now;
    return stored;
  });
}

std::optional<windfield_record> sqlite_job_store::get_windfield(std::int64_t id, bool with_document) {
  auto c = borrow();
  auto s = with_document ? c->prepare("SELECT " WINDFIELD_COLUMNS ", document_json FROM windfields WHERE id = ?1")
                         : c->prepare("SELECT " WINDFIELD_COLUMNS " FROM windfields WHERE id = ?1");
  s.bind(1, id);
  if (!s.step()) return std::nullopt;
  windfield_record r{read_windfield(s), {}};
  if (with_document) r.document_json = s.text(11);
  return r;
}

windfield_page sqlite_job_store::list_windfields(int limit, int offset) {
  auto c = borrow();
  windfield_page page;
  auto s = c->prepare("SELECT " WINDFIELD_COLUMNS " FROM windfields ORDER BY id DESC LIMIT ?1 OFFSET ?2");
  s.bind(1, limit).bind(2, offset);
  while (s.step()) page.items.push_back(read_windfield(s));
  s.reset();
  auto n = c->prepare("SELECT count(*) FROM windfields");
  if (n.step()) page.total = n.i64(0);
  return page;
}

windfield_remove_result sqlite_job_store::remove_windfield(std::int64_t id) {
  return write("windfield_remove", [&](connection& c) {
    windfield_remove_result out;
    {
      auto q = c.prepare("SELECT 1 FROM windfields WHERE id = ?1");
      q.bind(1, id);
      if (!q.step()) return out;
    }
    {
      auto u = c.prepare(
          "SELECT id FROM jobs WHERE status IN ('queued', 'running') AND case_json LIKE ?1 ORDER BY id LIMIT 10");
      u.bind(1, windfield_reference_pattern(id));
      while (u.step()) out.jobs.push_back(u.i64(0));
    }
    if (!out.jobs.empty()) {
      out.outcome = windfield_remove_result::in_use;
      return out;
    }
    auto d = c.prepare("DELETE FROM windfields WHERE id = ?1");
    d.bind(1, id);
    d.run();
    // Give the freed pages back to the file system (auto_vacuum=INCREMENTAL
    // files; a no-op in older ones). In WAL mode the file shrinks at the next
    // checkpoint.
    c.prepare("PRAGMA incremental_vacuum").run();
    out.outcome = windfield_remove_result::removed;
    return out;
  });
}

std::int64_t sqlite_job_store::windfield_bytes() {
  auto c = borrow();
  auto q = c->prepare(windfield_bytes_sql);
  return q.step() ? q.i64(0) : 0;
}


windfield_page sqlite_job_store::list_windfields_before(int limit, std::optional<std::int64_t> before) {
  auto c = borrow();
  windfield_page page;
  // One more than asked: whether an older page follows.
  auto s = c->prepare("SELECT " WINDFIELD_COLUMNS " FROM windfields WHERE id < ?1 ORDER BY id DESC LIMIT ?2");
  s.bind(1, before.value_or(INT64_MAX)).bind(2, limit + 1);
  while (s.step()) page.items.push_back(read_windfield(s));
  s.reset();
  if (static_cast<int>(page.items.size()) > limit) {
    page.items.pop_back();
    page.next_before = page.items.back().id;
  }
  auto n = c->prepare("SELECT count(*) FROM windfields");
  if (n.step()) page.total = n.i64(0);
  return page;
}

void sqlite_job_store::probe_writable(std::size_t room) {
  const auto now = now_ms();
  write("probe", [&](connection& c) {
    auto s = c.prepare("INSERT OR REPLACE INTO meta (key, value) VALUES ('ready_probe', ?1)");
    s.bind(1, now);
    s.run();
    if (room > 0) {
      // New pages for `room` bytes: SQLITE_FULL when the file cannot grow
      // (max_page_count, or no space left when the WAL is written).
      auto r = c.prepare("INSERT OR REPLACE INTO meta (key, value) VALUES ('ready_probe_room', ?1)");
      const std::string filler(room, ' ');
      r.bind(1, filler);
      r.run();
      c.prepare("DELETE FROM meta WHERE key = 'ready_probe_room'").run();
    }
    return 0;
  });
}

void sqlite_job_store::checkpoint() {
  auto c = borrow();
  int rc = sqlite3_wal_checkpoint_v2(c->db, nullptr, SQLITE_CHECKPOINT_PASSIVE, nullptr, nullptr);
  if (rc != SQLITE_OK && rc != SQLITE_BUSY) throw_sqlite(c->db, rc, "checkpoint");
}

// ------------------------------------------------------------- heartbeats

void sqlite_job_store::heartbeat(const process_heartbeat& self) {
  std::lock_guard lock(heartbeat_mutex_);
  self_ = self;
  self_->seen_ms = now_ms();
}

void sqlite_job_store::remove_heartbeat(const std::string& id) {
  std::lock_guard lock(heartbeat_mutex_);
  if (self_ && self_->id == id) self_.reset();
}

std::vector<process_heartbeat> sqlite_job_store::processes(std::int64_t max_age_ms) {
  std::lock_guard lock(heartbeat_mutex_);
  if (!self_ || now_ms() - self_->seen_ms > max_age_ms) return {};
  return {*self_};
}

}  // namespace shearfoil::server
