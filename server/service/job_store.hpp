// The job queue and its results, and the stored wind fields, in one SQLite
// database file (WAL mode).
//
// This is the only state shared by the HTTP threads and the workers: a job's
// case, status, progress, error and result all live in the database, so a
// restart (or a crash) loses nothing that was acknowledged. Every status change
// is one BEGIN IMMEDIATE transaction; a claim takes a lease (owner + expiry)
// in the same transaction that marks the job running, and completion writes the
// result row and the status together, guarded by that lease, so a job that was
// requeued behind a worker's back can never get a second result.
//
// Threading: a job_store is shared by all threads. It keeps a small pool of
// connections (one per thread that is using the store at that moment, each
// with its own prepared statements and busy_timeout); writers in this process
// are serialised by a mutex before they reach SQLite, so its busy handler (which
// sleeps in steps of milliseconds) is only met when another process writes.
//
// Faults: every failure of SQLite surfaces as store_error carrying the SQLite
// result code (SQLITE_BUSY, SQLITE_FULL, ...), after the transaction has been
// rolled back. store_options has seams for tests: a clock, a hook that can fail
// any transaction before it starts or just before it commits, and a page limit
// that makes SQLite report a full disk for real.
//
// Schema versions (PRAGMA user_version): 1 = issue 3; 2 = issue 4 (jobs.kind,
// sweep rows and progress columns, the windfields table). Opening an older
// file upgrades it in place in the opening transaction; a newer one is refused.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

struct sqlite3;

namespace shearfoil::server {

enum class job_status { queued, running, succeeded, failed, canceled };

const char* to_string(job_status status);
std::optional<job_status> parse_job_status(std::string_view text);
inline bool is_terminal(job_status s) {
  return s == job_status::succeeded || s == job_status::failed || s == job_status::canceled;
}

// A failed SQLite call. code() is the primary SQLite result code.
class store_error : public std::runtime_error {
 public:
  store_error(int code, const std::string& what) : std::runtime_error(what), code_(code) {}
  int code() const { return code_; }
  bool busy() const;       // SQLITE_BUSY or SQLITE_LOCKED: try again later
  bool disk_full() const;  // SQLITE_FULL
 private:
  int code_;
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
};

enum class cancel_outcome { not_found, canceled, requested, already_canceled, finished };
enum class remove_outcome { not_found, removed, not_finished };

struct store_options {
  std::string path;             // database file, created when missing
  int busy_timeout_ms = 5000;   // how long SQLite waits for another process's lock
  bool synchronous_full = false;  // PRAGMA synchronous=FULL (fsync every commit)
  // SQLite's automatic checkpoint runs inside the commit that crosses 1000 WAL
  // pages, fsync included, while this process's writers wait. false turns it
  // off: the owner then calls checkpoint() from a thread of its own.
  bool auto_checkpoint = true;
  // Test seams.
  std::function<std::int64_t()> clock = {};  // milliseconds since the epoch; default: system clock
  // Called with the operation name before each write transaction begins
  // ("submit", "claim", ...) and with "commit:<name>" just before it commits;
  // a non-zero SQLite code makes that step fail as if SQLite had returned it.
  std::function<int(std::string_view operation)> fault = {};
  std::optional<std::int64_t> max_page_count = {};  // PRAGMA max_page_count on every connection
};

class job_store {
 public:
  // Opens (and creates or migrates) the database. Throws store_error.
  explicit job_store(store_options options);
  ~job_store();
  job_store(const job_store&) = delete;
  job_store& operator=(const job_store&) = delete;

  // Inserts the jobs in one transaction (all or none). With a key: a key seen
  // before with the same request_hash replays its jobs, with a different hash
  // is a conflict; otherwise the key is recorded with the new jobs.
  submit_outcome submit(std::span<const new_job> jobs, const std::optional<idempotency>& key);

  // Claims the highest-priority oldest queued job for `owner`, leasing it for
  // lease_ms, and counts an attempt. One transaction (UPDATE ... RETURNING).
  std::optional<claimed_job> claim(std::string_view owner, std::int64_t lease_ms);

  // The following act only while `owner` holds the job's lease (status running,
  // lease_owner = owner); they return false when it does not (the job was
  // requeued, canceled or deleted meanwhile).
  bool renew_lease(std::int64_t id, std::string_view owner, std::int64_t lease_ms);
  bool record_progress(std::int64_t id, std::string_view owner, int iteration, double residual);
  bool record_sweep_progress(std::int64_t id, std::string_view owner, const sweep_progress& progress);
  bool complete(std::int64_t id, std::string_view owner, const std::string& result_json,
                const result_summary& summary, double solve_ms);
  bool fail(std::int64_t id, std::string_view owner, const std::string& error);
  // Ends the job canceled. A sweep canceled between stations keeps the rows it
  // has: pass its partial result and summary, stored as a succeeded job's are.
  bool finish_canceled(std::int64_t id, std::string_view owner,
                       const std::optional<std::string>& partial_result = std::nullopt,
                       const result_summary& summary = {});
  // Puts a running job back in the queue (shutdown). With max_attempts 0 the
  // attempt it used is given back (the job was claimed but never started);
  // otherwise the attempt counts, and a job that has used max_attempts is
  // failed instead ("interrupted ... in each of its N attempts"): a job that
  // keeps a server from stopping in time must not restart forever.
  bool release(std::int64_t id, std::string_view owner, int max_attempts = 0);

  // Start-up recovery: every job still `running` was left by a process that
  // died. It goes back to the queue, or to failed once it has used
  // max_attempts, or to canceled when a cancel was requested. Returns how many.
  int recover_abandoned(int max_attempts);
  // The same for running jobs whose lease has expired (a stuck or lost worker).
  int recover_expired(int max_attempts);

  cancel_outcome cancel(std::int64_t id);
  bool cancel_requested(std::int64_t id);
  // Deletes a finished job, its result and any Idempotency-Key that named it.
  remove_outcome remove(std::int64_t id, job_status* status_out = nullptr);

  std::optional<job_record> get(std::int64_t id, bool with_case = false);
  std::optional<std::string> result(std::int64_t id);
  // Newest first; `before` is an exclusive upper bound on the id.
  job_page list(std::optional<job_status> status, int limit, std::optional<std::int64_t> before);
  std::map<job_status, std::int64_t> counts();

  // Wind fields (POST /v1/windfields): immutable once stored. The document is
  // the contract's normalized JSON text; the metadata columns repeat what a
  // listing shows so that listing never reads the (up to ~10 MB) document.
  // insert_windfield assigns id and created_ms and returns the stored row.
  windfield_meta insert_windfield(const windfield_meta& meta, const std::string& document_json);
  std::optional<windfield_record> get_windfield(std::int64_t id, bool with_document);
  windfield_page list_windfields(int limit, int offset);  // newest first

  // Performs a small write transaction; throws when the database is not writable.
  void probe_writable();
  // Moves the WAL into the database file without blocking writers.
  void checkpoint();

  std::int64_t now_ms() const;
  const std::string& path() const { return options_.path; }

  struct connection;  // one SQLite connection and its prepared statements

 private:
  class lease;  // RAII loan of a connection from the pool
  lease borrow();
  template <class F>
  auto write(std::string_view operation, F&& body);

  store_options options_;
  std::mutex pool_mutex_;
  std::vector<std::unique_ptr<connection>> idle_;
  std::mutex write_mutex_;
};

}  // namespace shearfoil::server
