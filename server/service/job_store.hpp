// The job store: the one interface the service code (HTTP layer, workers,
// metrics) sees for the job queue, its results and the stored wind fields.
// Two engines implement it, chosen by the location given to open_job_store():
//   - a file path: SQLite, one database file in WAL mode, one serving process
//     (job_store_sqlite.cpp);
//   - a postgresql:// (or postgres://) URI in libpq's syntax: PostgreSQL,
//     shared by any number of API and worker processes on any machines
//     (job_store_postgres.cpp).
//
// The store is the only state shared by the HTTP threads and the workers: a
// job's case, status, progress, error and result all live in the database, so
// a restart (or a crash) loses nothing that was acknowledged. A claim takes a
// lease (owner + expiry) in the same transaction that marks the job running;
// completion writes the result row and the status together, guarded by that
// lease, so a job that was requeued behind a worker's back can never get a
// second result, whichever process holds the stale lease.
//
// Threading: a job_store is shared by all threads of a process; each engine
// keeps its own pool of connections.
//
// Faults: every failure surfaces as store_error, after the transaction has
// been rolled back. store_options has seams for tests: a clock and a hook
// that can fail any transaction before it starts or just before it commits.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace shearfoil::server {

enum class job_status { queued, running, succeeded, failed, canceled };

const char* to_string(job_status status);
std::optional<job_status> parse_job_status(std::string_view text);
inline bool is_terminal(job_status s) {
  return s == job_status::succeeded || s == job_status::failed || s == job_status::canceled;
}

// A failed store operation. kind() says what the caller can do about it;
// code() is the SQLite primary result code for the SQLite engine (0 for the
// PostgreSQL engine, whose SQLSTATE is in sqlstate()).
class store_error : public std::runtime_error {
 public:
  enum class kind {
    busy,         // locked by another writer: try again shortly
    unavailable,  // the database server cannot be reached (restart, network): try again later
    disk_full,    // the database cannot grow
    schema,       // the database's schema is newer than this program, or unusable
    other,
  };
  // An SQLite result code; its kind follows from it.
  store_error(int sqlite_code, const std::string& what);
  store_error(kind k, const std::string& what, std::string sqlstate = {})
      : std::runtime_error(what), kind_(k), sqlstate_(std::move(sqlstate)) {}
  int code() const { return code_; }
  kind what_kind() const { return kind_; }
  const std::string& sqlstate() const { return sqlstate_; }
  // Worth retrying later (busy or unavailable): the API answers 503 + Retry-After.
  bool busy() const { return kind_ == kind::busy || kind_ == kind::unavailable; }
  bool unavailable() const { return kind_ == kind::unavailable; }
  bool disk_full() const { return kind_ == kind::disk_full; }

 private:
  int code_ = 0;
  kind kind_ = kind::other;
  std::string sqlstate_;
};

// The coefficients of a succeeded job, kept beside the result so that a job
// listing can show them without reading the result document. A sweep (polar
// or flight) has a table instead: its row counts are kept, the coefficients
// are not (stored as NULL).
struct result_summary {
  double cl = 0, cd = 0, cm_le = 0, cm_c4 = 0;
  bool converged = true;
  int iterations = 0;
  bool sweep = false;            // rows/failed_rows are meaningful, cl..cm_c4 are not
  int rows = 0, failed_rows = 0;
};

// How far a running sweep is: `done` of `total` stations or angles.
struct sweep_progress {
  int done = 0, total = 0;
  std::string unit;  // "stations" | "angles"
};

struct job_record {
  std::int64_t id = 0;
  job_status status = job_status::queued;
  int priority = 0;
  int attempts = 0;  // times a worker has started it
  std::int64_t created_ms = 0, updated_ms = 0;       // milliseconds since the epoch
  std::optional<std::int64_t> started_ms, finished_ms;
  bool cancel_requested = false;
  std::optional<int> progress_iteration;
  std::optional<double> progress_residual;
  std::string error;                      // non-empty for failed jobs
  std::string name;                       // the case's optional "name"
  std::string kind;                       // "single" | "station" | "polar" | "flight"; empty
                                          // for jobs stored before kinds existed (single)
  std::optional<sweep_progress> sweep;    // progress of a running sweep
  std::optional<result_summary> summary;  // succeeded jobs (and canceled sweeps with rows)
  std::optional<double> solve_ms;         // wall time of the solve, succeeded jobs
  std::string case_json;                  // only when asked for (get(..., true))
};

struct new_job {
  std::string case_json;  // the normalised case document
  int priority = 0;       // higher runs first; ties run oldest first
  std::string name;       // the case's "name", shown in listings
  std::string kind = {};  // the case's kind (see job_record::kind)
  // Who submitted it, for the fair queue: "token:<digest>" or "addr:<address>"
  // (empty: one anonymous client). Within a priority, claims take clients in
  // turn (see job_store::submit), so one client's big batch cannot starve
  // another client's single job.
  std::string client = {};
};

// Idempotency-Key of a submission and a digest of the request it came with.
struct idempotency {
  std::string key;
  std::string request_hash;
};

struct submit_outcome {
  enum kind { created, replayed, conflict } outcome = created;
  std::vector<std::int64_t> ids;  // created or replayed jobs, in request order
};

struct claimed_job {
  std::int64_t id = 0;
  std::string case_json;
  int attempts = 0;
};

// What complete_and_claim did: whether the completion counted (false: the
// owner no longer held the lease, nothing was written) and the next job
// claimed for the same owner, if any was queued (and one was asked for).
struct completed_and_claimed {
  bool completed = false;
  std::optional<claimed_job> next;
};

struct job_page {
  std::vector<job_record> jobs;           // newest first
  std::optional<std::int64_t> next_before;  // pass as `before` for the next page
};

struct windfield_meta {
  std::int64_t id = 0;
  std::string name;
  std::string length_unit = "m", speed_unit = "m/s";
  int nx = 0, nz = 0;
  double x0 = 0, z0 = 0, dx = 0, dz = 0;  // in length_unit
  std::int64_t created_ms = 0;
};

struct windfield_record {
  windfield_meta meta;
  std::string document_json;  // only when asked for
};

struct windfield_page {
  std::vector<windfield_meta> items;  // newest first
  std::int64_t total = 0;             // fields stored in all
  std::optional<std::int64_t> next_before;  // list_windfields_before: pass as `before` for the next page
};

// DELETE /v1/windfields/{id}: gone, unknown, or still named by queued or
// running jobs (`jobs` lists some of them, oldest first).
struct windfield_remove_result {
  enum kind { not_found, removed, in_use } outcome = not_found;
  std::vector<std::int64_t> jobs;
};

// insert_windfield refused a document because the stored wind fields would
// exceed store_options::windfield_quota_bytes (the API answers 507).
class windfield_quota_error : public std::runtime_error {
 public:
  windfield_quota_error(std::int64_t stored, std::int64_t adding, std::int64_t quota)
      : std::runtime_error("wind-field quota exceeded"), stored_(stored), adding_(adding), quota_(quota) {}
  std::int64_t stored() const { return stored_; }  // bytes of the fields stored now
  std::int64_t adding() const { return adding_; }  // bytes of the refused document
  std::int64_t quota() const { return quota_; }

 private:
  std::int64_t stored_, adding_, quota_;
};

enum class cancel_outcome { not_found, canceled, requested, already_canceled, finished };
enum class remove_outcome { not_found, removed, not_finished };

// A process using the store, as its heartbeat row shows it (PostgreSQL: a
// row of the `processes` table, renewed every few seconds; SQLite: only this
// process, kept in memory).
struct process_heartbeat {
  std::string id;    // the lease-owner prefix of its workers ("host:pid:random")
  std::string role;  // "api" (serve --workers 0), "api+worker" (serve), "worker"
  std::string host;
  int pid = 0;
  int workers = 0;  // solver threads
  int busy = 0;     // of which are running a job now
  std::int64_t started_ms = 0, seen_ms = 0;  // milliseconds since the epoch
};

// What other processes did, delivered by engines shared between processes
// (PostgreSQL LISTEN/NOTIFY) on a thread of the store's own.
struct store_events {
  std::function<void()> work;                     // jobs may be queued
  std::function<void(std::int64_t id)> cancel;    // a cancel was requested for a running job
  std::function<void(std::int64_t id)> finished;  // a job reached a terminal state
  std::function<void(bool connected)> connection; // the notification channel was lost / is back
};

struct store_options {
  // Where: a SQLite database file (created when missing), or a PostgreSQL URI
  // (postgresql://user[:password]@host[:port]/dbname[?param=value...], libpq's
  // syntax; the password may also come from PGPASSWORD or ~/.pgpass).
  std::string path;
  int busy_timeout_ms = 5000;   // SQLite: how long to wait for another process's lock
  bool synchronous_full = false;  // SQLite: PRAGMA synchronous=FULL (fsync every commit)
  // SQLite's automatic checkpoint runs inside the commit that crosses 1000 WAL
  // pages, fsync included, while this process's writers wait. false turns it
  // off: the owner then calls checkpoint() from a thread of its own.
  bool auto_checkpoint = true;
  int pool_size = 8;  // PostgreSQL: connections at most (the listener's not counted)
  // PostgreSQL: after a failed connection attempt, the next one waits this
  // long, doubling up to reconnect_max_ms; requests meanwhile fail at once
  // with store_error(unavailable).
  std::int64_t reconnect_min_ms = 100, reconnect_max_ms = 5000;
  // Test seams.
  std::function<std::int64_t()> clock = {};  // milliseconds since the epoch; default: system clock
  // Called with the operation name before each write transaction begins
  // ("submit", "claim", ...) and with "commit:<name>" just before it commits;
  // a non-zero SQLite result code (SQLITE_BUSY, SQLITE_FULL, ...) makes that
  // step fail as if the database had returned it, on either engine.
  std::function<int(std::string_view operation)> fault = {};
  std::optional<std::int64_t> max_page_count = {};  // SQLite: PRAGMA max_page_count on every connection
  // Largest total size of the stored wind-field documents (bytes of their
  // JSON text); an insert beyond it throws windfield_quota_error. 0: none.
  std::int64_t windfield_quota_bytes = 0;
};

// True when `location` names a PostgreSQL database (postgresql:// or postgres://).
bool is_postgres_location(std::string_view location);
// The location with any password replaced by "***", for logs and messages.
std::string redact_location(std::string_view location);

class job_store {
 public:
  virtual ~job_store() = default;
  job_store(const job_store&) = delete;
  job_store& operator=(const job_store&) = delete;

  // Inserts the jobs in one transaction (all or none), as one multi-row
  // statement per batch (chunks of a few hundred rows on SQLite, whose
  // statements take at most 32766 parameters). With a key: a key seen
  // before with the same request_hash replays its jobs, with a different hash
  // is a conflict; otherwise the key is recorded with the new jobs. Two
  // processes submitting the same new key at once: one creates, the other
  // replays (or conflicts).
  //
  // Fair queue: each job gets a fair tag; claims order by priority (highest
  // first), then fair tag, then id. A client's jobs of one priority get
  // consecutive tags starting after the largest tag of that client's jobs
  // still queued at that priority, but never below the smallest tag queued
  // at that priority (the queue's head, its "virtual time"). So clients with
  // queued work are served in turn, one job each, and a client arriving at a
  // long queue starts at its head: its first job is claimed within a few
  // claims however many jobs others have queued.
  virtual submit_outcome submit(std::span<const new_job> jobs, const std::optional<idempotency>& key) = 0;

  // Claims the highest-priority oldest queued job for `owner`, leasing it for
  // lease_ms, and counts an attempt. One short transaction; concurrent claims
  // by any number of processes never return the same job.
  virtual std::optional<claimed_job> claim(std::string_view owner, std::int64_t lease_ms) = 0;

  // complete(id, ...) and then, in the same transaction (PostgreSQL: the same
  // statement, one round trip), claim(owner, lease_ms) when claim_next; a
  // worker that keeps finding work needs one round trip per job. The
  // completion is written only under the lease, as complete() does; the
  // claim happens either way.
  virtual completed_and_claimed complete_and_claim(std::int64_t id, std::string_view owner,
                                                   const std::string& result_json, const result_summary& summary,
                                                   double solve_ms, bool claim_next, std::int64_t lease_ms);

  // The following act only while `owner` holds the job's lease (status running,
  // lease_owner = owner); they return false when it does not (the job was
  // requeued, canceled or deleted meanwhile).
  virtual bool renew_lease(std::int64_t id, std::string_view owner, std::int64_t lease_ms) = 0;
  virtual bool record_progress(std::int64_t id, std::string_view owner, int iteration, double residual) = 0;
  virtual bool record_sweep_progress(std::int64_t id, std::string_view owner, const sweep_progress& progress) = 0;
  virtual bool complete(std::int64_t id, std::string_view owner, const std::string& result_json,
                        const result_summary& summary, double solve_ms) = 0;
  virtual bool fail(std::int64_t id, std::string_view owner, const std::string& error) = 0;
  // Ends the job canceled. A sweep canceled between stations keeps the rows it
  // has: pass its partial result and summary, stored as a succeeded job's are.
  virtual bool finish_canceled(std::int64_t id, std::string_view owner,
                               const std::optional<std::string>& partial_result = std::nullopt,
                               const result_summary& summary = {}) = 0;
  // Puts a running job back in the queue (shutdown). With max_attempts 0 the
  // attempt it used is given back (the job was claimed but never started);
  // otherwise the attempt counts, and a job that has used max_attempts is
  // failed instead ("interrupted ... in each of its N attempts"): a job that
  // keeps a server from stopping in time must not restart forever.
  virtual bool release(std::int64_t id, std::string_view owner, int max_attempts = 0) = 0;

  // Start-up recovery of jobs left `running` by a process that died: back to
  // the queue, or to failed once they used max_attempts, or to canceled when a
  // cancel was requested. Returns how many. SQLite (one process per file):
  // every running job. PostgreSQL (shared): only jobs whose lease expired,
  // since other live processes hold the others.
  virtual int recover_abandoned(int max_attempts) = 0;
  // The same for running jobs whose lease has expired (a stuck or lost worker).
  virtual int recover_expired(int max_attempts) = 0;

  virtual cancel_outcome cancel(std::int64_t id) = 0;
  virtual bool cancel_requested(std::int64_t id) = 0;
  // Deletes a finished job, its result and any Idempotency-Key that named it.
  virtual remove_outcome remove(std::int64_t id, job_status* status_out = nullptr) = 0;

  virtual std::optional<job_record> get(std::int64_t id, bool with_case = false) = 0;
  virtual std::optional<std::string> result(std::int64_t id) = 0;
  // Newest first; `before` is an exclusive upper bound on the id.
  virtual job_page list(std::optional<job_status> status, int limit, std::optional<std::int64_t> before) = 0;
  virtual std::map<job_status, std::int64_t> counts() = 0;

  // Wind fields (POST /v1/windfields): immutable once stored. The document is
  // the contract's normalized JSON text; the metadata columns repeat what a
  // listing shows so that listing never reads the (up to ~10 MB) document.
  // insert_windfield assigns id and created_ms and returns the stored row.
  virtual windfield_meta insert_windfield(const windfield_meta& meta, const std::string& document_json) = 0;
  virtual std::optional<windfield_record> get_windfield(std::int64_t id, bool with_document) = 0;
  virtual windfield_page list_windfields(int limit, int offset) = 0;  // newest first
  // Deletes a wind field no queued or running job names (its row, and on
  // SQLite its pages: see job_store_sqlite.cpp), in one transaction. A job
  // submitted while the field is deleted may still name it: that job fails
  // when it runs ("no wind field with this id").
  virtual windfield_remove_result remove_windfield(std::int64_t id) = 0;
  // Total bytes of the stored wind-field documents (what the quota counts).
  virtual std::int64_t windfield_bytes() = 0;
  // Newest first, ids below `before` (exclusive; all when absent), as list()
  // pages jobs: next_before is set when older fields follow.
  virtual windfield_page list_windfields_before(int limit, std::optional<std::int64_t> before) = 0;

  // Process liveness: upserts this process's row with seen_ms = now; drops it
  // (clean exit); lists the processes seen within max_age_ms.
  virtual void heartbeat(const process_heartbeat& self) = 0;
  virtual void remove_heartbeat(const std::string& id) = 0;
  virtual std::vector<process_heartbeat> processes(std::int64_t max_age_ms) = 0;

  // Starts delivering other processes' events (see store_events); a no-op for
  // an engine only one process uses. Call at most once, before the workers start.
  virtual void subscribe(store_events events) { (void)events; }
  // Stops delivering them; when it returns no callback runs or will run.
  virtual void unsubscribe() {}

  // Performs a small write transaction; throws when the database is not
  // writable. With `room`, the transaction also stores and removes that many
  // bytes, so that a database that cannot grow fails it (readyz asks for
  // room after a write failed for lack of space).
  virtual void probe_writable(std::size_t room = 0) = 0;
  // When a write last failed because the database could not grow (store_error
  // disk_full), in milliseconds since the epoch; 0 when never.
  std::int64_t last_full_ms() const { return last_full_ms_.load(); }
  // Moves SQLite's WAL into the database file without blocking writers (a
  // no-op elsewhere).
  virtual void checkpoint() {}

  // "sqlite" or "postgresql".
  virtual const char* engine() const = 0;
  // True when several processes may use this database at once (PostgreSQL).
  virtual bool shared() const = 0;

  std::int64_t now_ms() const;
  const std::string& path() const { return options_.path; }
  const store_options& options() const { return options_; }

 protected:
  explicit job_store(store_options options) : options_(std::move(options)) {}
  // Engines call this when a write fails with disk_full.
  void note_full() { last_full_ms_ = now_ms(); }
  store_options options_;
  std::atomic<std::int64_t> last_full_ms_{0};
};

// The LIKE pattern that finds a stored wind field's id in a normalized case
// document ({"type":"stored","id":"wf_7"} is dumped without spaces; a quote
// inside a JSON string is escaped, so the pattern matches only a real member).
std::string windfield_reference_pattern(std::int64_t id);

// Opens (and creates or migrates) the database `options.path` names, with the
// engine its form selects. Throws store_error; a schema newer than this
// program's is kind::schema with a one-line message.
std::unique_ptr<job_store> open_job_store(store_options options);

}  // namespace shearfoil::server
