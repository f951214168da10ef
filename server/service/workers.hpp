// The solver workers: at most two threads that claim jobs from the store, run
// them through the contract's run_case (single solves, stations, polars and
// flights alike; stored wind fields are resolved from the store) and write
// the outcome back, plus a supervisor thread that renews the leases of running
// jobs, picks up cancel requests written to the database, reaps jobs whose
// lease expired and checkpoints the WAL.
//
// Progress: single and station solves record (iteration, residual); sweeps
// record (done, total, "stations" | "angles"); both at most every
// progress_interval_ms. The solver reads the cancel flag inside its long
// loops (solve.hpp); a cancel request, the time limit and shutdown all set it.
//
// Outcomes: a run with status ok or not_converged ends the job `succeeded`
// (the result says converged = false; a sweep whose rows partly failed is ok);
// canceled ends it `canceled` -- a sweep keeps the rows it finished as its
// result -- or `failed` when the cancel came from the time limit, or puts it
// back in the queue when the cancel came from shutdown (the attempt counts:
// after max_attempts interruptions the job fails);
// any other status, an invalid stored case or an exception from the solver
// ends it `failed` with the reason. A worker thread survives all of these.
// A worker whose lease renewal finds the lease gone (it expired while the
// process was stopped or cut off, and another process requeued the job)
// stops the solve and writes nothing: the job belongs to its new attempt. When the store cannot be
// written (busy, disk full) the worker keeps the outcome and retries with
// backoff; if it gives up, the lease expires and the job runs again.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "contract/case_json.hpp"
#include "contract/run_case.hpp"
#include "service/job_store.hpp"
#include "service/metrics.hpp"
#include "shearfoil/solver/solve.hpp"

namespace shearfoil::server {

struct worker_options {
  int count = 2;
  std::int64_t lease_ms = 30000;
  std::int64_t progress_interval_ms = 200;
  int max_attempts = 3;
  // Wall time of one run of a job (0: none). Past it the solve is stopped
  // through its cancel flag and the job fails with a message naming the
  // limit; its recorded progress stays.
  double time_limit_seconds = 0.0;
  bool checkpoint = false;  // the supervisor checkpoints the WAL (store without auto_checkpoint)
  std::string owner_prefix;  // unique per process; worker i owns "<prefix>/w<i>"
  // Test seam: the solve run_case runs for single cases (empty: solver::solve),
  // so tests can make it throw, hang until canceled, or report progress at
  // will. Every job, faked or not, goes through the one path of run_case.
  std::function<solver::solve_result(const solver::solve_case&, const solver::solve_control&)> solve;
};

// Called on a worker thread whenever a job reaches a terminal state.
using job_finished_callback = std::function<void(std::int64_t id)>;

class worker_pool {
 public:
  worker_pool(job_store& store, metrics& m, worker_options options);
  ~worker_pool();  // stops and joins (running solves are canceled and released)
  worker_pool(const worker_pool&) = delete;
  worker_pool& operator=(const worker_pool&) = delete;

  void start();
  void notify();                     // new work may be queued
  void request_cancel(std::int64_t id);  // in-memory fast path to a running job
  // Hands the parsed form of a just-submitted job to the worker that will run
  // it, sparing it a second schema validation; bounded (oldest dropped), and
  // only an optimisation: a job without one is parsed from the database.
  void remember(std::int64_t id, contract::parsed_case parsed, std::size_t text_size);
  void forget(std::int64_t id);
  void on_finished(job_finished_callback cb) { finished_ = std::move(cb); }

  // Shutdown, in order: stop claiming; wait until no job runs (true) or the
  // deadline passes (false); interrupt the solves still running, which puts
  // their jobs back in the queue; join all threads.
  void stop_claiming();
  bool wait_idle(std::chrono::steady_clock::time_point deadline);
  void interrupt();
  // Joins the threads, waiting at most until `deadline` for a solve that
  // ignores its cancel flag; returns false (and detaches) when one did not
  // return, after releasing its job in the database.
  bool join(std::chrono::steady_clock::time_point deadline);

  int busy() const;

 private:
  struct slot {
    std::atomic<std::int64_t> job{0};
    std::atomic<bool> cancel{false};
    std::atomic<bool> interrupted{false};  // the cancel came from shutdown
    std::atomic<bool> timed_out{false};    // the cancel came from the time limit
    std::atomic<std::int64_t> deadline_ns{0};  // steady clock; 0: none
    std::atomic<bool> lost{false};         // the lease could not be renewed: another process may own the job
    std::string owner;
    std::atomic<bool> exited{false};
    // The job claimed together with the last completion (complete_and_claim),
    // run next without another claim; only this slot's thread touches it.
    std::optional<claimed_job> next;
    // The slot's thread holds `m` whenever it may touch the pool or the store:
    // all the time except inside run_case, where the progress callback takes
    // it for each write. join() sets `abandoned` under `m` before detaching a
    // thread that outlived the deadline; from then on that thread touches
    // nothing but its slot (shared with it, so it outlives the pool) and
    // returns as soon as its solve does.
    std::mutex m;
    bool abandoned = false;  // guarded by m
  };
  // One claimed job on one worker, and the steps of running it.
  struct job_run {
    slot& s;
    const claimed_job& job;
    std::chrono::steady_clock::time_point started;
  };
  void run(slot& s);
  // `held` is the slot's lock, held on entry and on return; execute releases
  // it around the solve only. On return with s.abandoned set, the pool may be
  // gone: the caller returns without touching it.
  void execute(slot& s, const claimed_job& job, std::unique_lock<std::mutex>& held);
  std::optional<contract::parsed_case> case_of(const job_run& run);
  void record_outcome(const job_run& run, contract::case_kind kind, const contract::run_outcome& out);
  void finish_failed(const job_run& run, const std::string& reason);
  void finish_canceled(const job_run& run, const std::optional<std::string>& partial, const result_summary& summary);
  void finish_succeeded(const job_run& run, const std::string& text, const result_summary& summary);
  void supervise();
  // Retries a store write until it succeeds, the pool is told to stop, or it
  // has failed for about a minute.
  bool persist(const char* what, const std::function<bool()>& write);

  job_store& store_;
  metrics& metrics_;
  worker_options options_;
  job_finished_callback finished_;
  std::vector<std::shared_ptr<slot>> slots_;  // shared with each slot's thread
  std::vector<std::thread> threads_;
  std::thread supervisor_;
  std::mutex mutex_;
  std::condition_variable wake_;
  std::condition_variable idle_;
  std::atomic<bool> claiming_{true};
  std::atomic<bool> stopping_{false};
  std::uint64_t notifications_ = 0;  // guarded by mutex_
  // Cancels requested for jobs no slot was running at that moment (it may be
  // between its claim and taking the job); bounded, oldest dropped. Guarded
  // by mutex_, as the slots' job ids are when they are set.
  std::vector<std::int64_t> early_cancels_;
  struct prepared {
    contract::parsed_case parsed;
    std::size_t cost;
  };
  std::optional<contract::parsed_case> take_prepared(std::int64_t id);
  std::mutex prepared_mutex_;
  std::map<std::int64_t, prepared> prepared_;
  std::size_t prepared_cost_ = 0;
};

}  // namespace shearfoil::server
