// Worker threads and their supervisor (see workers.hpp for the contract).
#include "service/workers.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <nlohmann/json.hpp>

#include "service/logging.hpp"
#include "service/stored_wind_fields.hpp"
#include "shearfoil/solver.hpp"

namespace shearfoil::server {

using contract::case_kind;
using contract::parse_case;
using contract::parsed_case;
using contract::run_case;
using contract::run_control;
using contract::run_outcome;

namespace {

using clock_type = std::chrono::steady_clock;

double seconds_since(clock_type::time_point t0) {
  return std::chrono::duration<double>(clock_type::now() - t0).count();
}

bool is_sweep(case_kind k) { return k == case_kind::polar || k == case_kind::flight; }

// The job-list numbers of a run_case outcome: coefficients for single and
// station cases, row counts for sweeps.
result_summary summarize(const run_outcome& out, case_kind kind) {
  result_summary m;
  m.converged = out.converged;
  if (is_sweep(kind)) {
    m.sweep = true;
    m.rows = out.rows;
    m.failed_rows = out.failed_rows;
    return m;
  }
  m.cl = out.cl.value_or(0.0);
  m.cd = out.cd.value_or(0.0);
  m.cm_le = out.cm_le.value_or(0.0);
  m.cm_c4 = out.cm_c4.value_or(0.0);
  if (auto it = out.result.find("iterations"); it != out.result.end() && it->is_number_integer())
    m.iterations = it->get<int>();
  return m;
}

}  // namespace

worker_pool::worker_pool(job_store& store, metrics& m, worker_options options)
    : store_(store), metrics_(m), options_(std::move(options)) {
  options_.count = std::clamp(options_.count, 0, 2);
  for (int i = 0; i < options_.count; ++i) {
    auto s = std::make_shared<slot>();
    s->owner = options_.owner_prefix + "/w" + std::to_string(i);
    slots_.push_back(std::move(s));
  }
}

worker_pool::~worker_pool() {
  if (!threads_.empty() || supervisor_.joinable()) {
    stop_claiming();
    interrupt();
    join(clock_type::now() + std::chrono::seconds(5));
  }
}

void worker_pool::start() {
  // Each thread shares its slot: a thread that join() detached still has it.
  for (auto& s : slots_) threads_.emplace_back([this, p = s] { run(*p); });
  if (!slots_.empty() || options_.checkpoint) supervisor_ = std::thread([this] { supervise(); });
}

void worker_pool::notify() {
  {
    std::lock_guard lock(mutex_);
    ++notifications_;
  }
  wake_.notify_all();
}

void worker_pool::request_cancel(std::int64_t id) {
  if (slots_.empty()) return;
  std::lock_guard lock(mutex_);
  for (auto& s : slots_)
    if (s->job.load() == id) {
      s->cancel = true;
      return;
    }
  // Not running here (yet): a slot that takes this job later finds it.
  if (early_cancels_.size() >= 1024) early_cancels_.erase(early_cancels_.begin(), early_cancels_.begin() + 512);
  early_cancels_.push_back(id);
}

namespace {
constexpr std::size_t max_prepared_cost = 16u << 20;  // bytes, roughly
}

void worker_pool::remember(std::int64_t id, parsed_case parsed, std::size_t text_size) {
  if (slots_.empty()) return;
  const std::size_t cost = 1024 + 8 * text_size;  // nlohmann's tree is ~8x its text
  std::lock_guard lock(prepared_mutex_);
  while (!prepared_.empty() && prepared_cost_ + cost > max_prepared_cost) {
    prepared_cost_ -= prepared_.begin()->second.cost;
    prepared_.erase(prepared_.begin());
  }
  if (cost > max_prepared_cost) return;
  prepared_cost_ += cost;
  prepared_.insert_or_assign(id, prepared{std::move(parsed), cost});
}

void worker_pool::forget(std::int64_t id) { (void)take_prepared(id); }

std::optional<parsed_case> worker_pool::take_prepared(std::int64_t id) {
  std::lock_guard lock(prepared_mutex_);
  auto it = prepared_.find(id);
  if (it == prepared_.end()) return std::nullopt;
  prepared_cost_ -= it->second.cost;
  auto out = std::move(it->second.parsed);
  prepared_.erase(it);
  return out;
}

void worker_pool::stop_claiming() {
  claiming_ = false;
  notify();
}

int worker_pool::busy() const {
  int n = 0;
  for (auto& s : slots_)
    if (s->job.load() != 0) ++n;
  return n;
}

bool worker_pool::wait_idle(clock_type::time_point deadline) {
  std::unique_lock lock(mutex_);
  return idle_.wait_until(lock, deadline, [&] { return busy() == 0; });
}

void worker_pool::interrupt() {
  for (auto& s : slots_)
    if (s->job.load() != 0) {
      s->interrupted = true;
      s->cancel = true;
    }
}

bool worker_pool::join(clock_type::time_point deadline) {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
    claiming_ = false;
  }
  wake_.notify_all();
  bool all = true;
  for (std::size_t i = 0; i < threads_.size(); ++i) {
    slot& s = *slots_[i];
    while (!s.exited && clock_type::now() < deadline) std::this_thread::sleep_for(std::chrono::milliseconds(5));
    // Outside its solve the thread holds s.m (only for bounded steps: store
    // calls, which stop retrying once stopping_ is set); taking it here waits
    // for any store write in flight, and the flag set under it makes sure no
    // other one starts: after this the thread touches only its slot.
    std::unique_lock held(s.m);
    if (s.exited) {
      held.unlock();
      threads_[i].join();
      continue;
    }
    s.abandoned = true;
    held.unlock();
    // A solve that does not look at its cancel flag: give its job back to the
    // queue now and leave the thread behind; it returns when its solve does,
    // writing nothing (the pool and the store may be gone by then).
    all = false;
    if (auto id = s.job.load()) {
      try {
        store_.release(id, s.owner, options_.max_attempts);
      } catch (const std::exception& e) {
        log_event(spdlog::level::err, "could not requeue a job at shutdown", {{"job", id}, {"error", e.what()}});
      }
    }
    log_event(spdlog::level::warn, "worker did not stop in time; detached", {{"worker", s.owner}});
    threads_[i].detach();
  }
  threads_.clear();
  if (supervisor_.joinable()) supervisor_.join();
  return all;
}

bool worker_pool::persist(const char* what, const std::function<bool()>& write) {
  auto delay = std::chrono::milliseconds(20);
  const auto give_up = clock_type::now() + std::chrono::seconds(60);
  for (;;) {
    try {
      return write();
    } catch (const std::exception& e) {
      log_event(spdlog::level::warn, "job store write failed; retrying", {{"step", what}, {"error", e.what()}});
      if (stopping_ || clock_type::now() > give_up) throw;
    }
    std::unique_lock lock(mutex_);
    wake_.wait_for(lock, delay, [&] { return stopping_.load(); });
    delay = std::min(delay * 2, std::chrono::milliseconds(2000));
  }
}

void worker_pool::run(slot& s) {
  std::unique_lock held(s.m);  // released only inside the solve (execute)
  auto backoff = std::chrono::milliseconds(10);
  while (!stopping_) {
    std::uint64_t seen;
    {
      std::unique_lock lock(mutex_);
      if (!claiming_) {
        if (s.next) {  // claimed with the last completion: hand it back
          lock.unlock();
          try {
            store_.release(s.next->id, s.owner);
          } catch (const std::exception&) {
            // It stays `running` until its lease expires; then it is requeued.
          }
          s.next.reset();
          lock.lock();
        }
        wake_.wait(lock, [&] { return stopping_.load(); });
        break;
      }
      seen = notifications_;
    }
    std::optional<claimed_job> job;
    try {
      if (s.next) {
        job = std::move(s.next);
        s.next.reset();
      } else {
        job = store_.claim(s.owner, options_.lease_ms);
      }
      backoff = std::chrono::milliseconds(10);
    } catch (const std::exception& e) {
      log_event(spdlog::level::warn, "claim failed", {{"worker", s.owner}, {"error", e.what()}});
      std::unique_lock lock(mutex_);
      wake_.wait_for(lock, backoff, [&] { return stopping_.load(); });
      backoff = std::min(backoff * 2, std::chrono::milliseconds(2000));
      continue;
    }
    if (!job) {
      std::unique_lock lock(mutex_);
      wake_.wait_for(lock, std::chrono::milliseconds(250),
                     [&] { return stopping_ || !claiming_ || notifications_ != seen; });
      continue;
    }
    if (!claiming_) {  // claimed while shutdown began: hand it straight back
      try {
        store_.release(job->id, s.owner);
      } catch (const std::exception&) {
        // It stays `running`; start-up recovery requeues it.
      }
      continue;
    }
    try {
      execute(s, *job, held);
      if (s.abandoned) return;  // detached by join(): the pool may be gone
    } catch (const std::exception& e) {
      // Only the store can throw out of execute (after persist gave up): the
      // job keeps its lease, which expires, and the job runs again.
      log_event(spdlog::level::err, "could not record a job's outcome",
                {{"job", job->id}, {"worker", s.owner}, {"error", e.what()}});
    } catch (...) {
      log_event(spdlog::level::err, "could not record a job's outcome", {{"job", job->id}, {"worker", s.owner}});
    }
    {
      std::lock_guard lock(mutex_);
      s.job = 0;
    }
    metrics_.add_workers_busy(-1);
    idle_.notify_all();
  }
  s.exited = true;
}

namespace {

// Progress of one job, written to the database at most every `interval`:
// the iteration and residual of a single solve, stations or angles of a
// sweep. The last report is always kept, and flush() writes it before the
// job finishes, so a finished job's progress is its final iteration (or
// done == total), never a sample from the middle of the run. Progress is
// advisory: a failed write is logged and dropped.
class progress_recorder {
 public:
  progress_recorder(job_store& store, std::int64_t job, const std::string& owner, std::chrono::milliseconds interval,
                    const char* unit)
      : store_(store), job_(job), owner_(owner), interval_(interval), unit_(unit) {}

  void iteration(int iteration, double residual) {
    last_iteration_ = iteration;
    last_residual_ = residual;
    written_ = false;
    if (!due()) return;
    write_iteration();
  }

  void sweep(int done, int total) {
    last_done_ = done;
    last_total_ = total;
    written_ = false;
    if (!due() && done != 0) return;
    write_sweep();
  }

  // Writes the last report if the interval held it back.
  void flush() {
    if (written_) return;
    if (last_iteration_ >= 0) write_iteration();
    else if (last_total_ >= 0) write_sweep();
  }

 private:
  void write_iteration() {
    written_ = true;
    try {
      store_.record_progress(job_, owner_, last_iteration_, std::isfinite(last_residual_) ? last_residual_ : -1.0);
    } catch (const std::exception& e) {
      log_event(spdlog::level::debug, "progress not recorded", {{"job", job_}, {"error", e.what()}});
    }
  }

  void write_sweep() {
    written_ = true;
    try {
      store_.record_sweep_progress(job_, owner_, sweep_progress{last_done_, last_total_, unit_});
    } catch (const std::exception& e) {
      log_event(spdlog::level::debug, "progress not recorded", {{"job", job_}, {"error", e.what()}});
    }
  }

  bool due() {
    auto now = clock_type::now();
    if (now - last_ < interval_) return false;
    last_ = now;
    return true;
  }

  job_store& store_;
  std::int64_t job_;
  const std::string& owner_;
  std::chrono::milliseconds interval_;
  const char* unit_;
  clock_type::time_point last_ = clock_type::now() - std::chrono::hours(1);
  int last_iteration_ = -1;
  double last_residual_ = 0.0;
  int last_done_ = -1, last_total_ = -1;
  bool written_ = true;
};

}  // namespace

// One claimed job: marks the slot busy, then case -> run_case -> outcome.
void worker_pool::execute(slot& s, const claimed_job& job, std::unique_lock<std::mutex>& held) {
  s.cancel = false;
  s.interrupted = false;
  s.timed_out = false;
  s.deadline_ns = options_.time_limit_seconds > 0
                      ? std::chrono::duration_cast<std::chrono::nanoseconds>(
                            (clock_type::now() + std::chrono::duration_cast<clock_type::duration>(
                                                     std::chrono::duration<double>(options_.time_limit_seconds)))
                                .time_since_epoch())
                            .count()
                      : 0;
  s.lost = false;
  {
    std::lock_guard lock(mutex_);
    s.job = job.id;
    // A cancel that reached this process between the claim and the line
    // above found no slot running the job; it left the id here. One that
    // reached only the database (a lost notification) is read by the
    // supervisor within 250 ms.
    if (auto it = std::find(early_cancels_.begin(), early_cancels_.end(), job.id); it != early_cancels_.end()) {
      early_cancels_.erase(it);
      s.cancel = true;
    }
  }
  metrics_.add_workers_busy(1);
  const job_run run{s, job, clock_type::now()};

  std::optional<parsed_case> parsed = case_of(run);
  if (!parsed) return;

  progress_recorder progress(store_, job.id, s.owner, std::chrono::milliseconds(options_.progress_interval_ms),
                             parsed->kind == case_kind::flight ? "stations" : "angles");
  run_control control;
  control.cancel = &s.cancel;
  control.solve = options_.solve;
  // The solve runs without the slot's lock; each progress write takes it and
  // is skipped once join() abandoned the slot.
  if (is_sweep(parsed->kind))
    control.progress = [&](int done, int total) {
      std::lock_guard lock(s.m);
      if (!s.abandoned) progress.sweep(done, total);
    };
  else
    control.iteration = [&](int iteration, double residual) {
      std::lock_guard lock(s.m);
      if (!s.abandoned) progress.iteration(iteration, residual);
    };

  run_outcome out;
  std::optional<std::string> raised;
  held.unlock();
  try {
    out = run_case(*parsed, control);
  } catch (const std::exception& e) {
    raised = std::string("solver raised an exception: ") + e.what();
  } catch (...) {
    raised = "solver raised an unknown exception";
  }
  held.lock();
  if (s.abandoned) return;  // join() gave the job back and left: write nothing
  if (raised) {
    finish_failed(run, *raised);
    return;
  }
  progress.flush();
  record_outcome(run, parsed->kind, out);
}

// The stored case was validated when it was submitted; parse it again to get
// the solver's types (and to refuse a row that was edited by hand), unless
// the HTTP layer handed over its parsed form. Nullopt when the job failed.
std::optional<parsed_case> worker_pool::case_of(const job_run& run) {
  std::optional<parsed_case> parsed = take_prepared(run.job.id);
  if (!parsed) {
    try {
      parsed = parse_case(nlohmann::json::parse(run.job.case_json), store_resolver(store_));
    } catch (const nlohmann::json::exception& e) {
      finish_failed(run, std::string("stored case is not valid JSON: ") + e.what());
      return std::nullopt;
    }  // a store_error while resolving a wind field leaves the job to its lease (run() logs it)
  }
  if (!parsed->value) {
    std::string reason = "stored case is not valid";
    if (!parsed->errors.empty()) reason += ": " + parsed->errors[0].pointer + " " + parsed->errors[0].message;
    finish_failed(run, reason);
    return std::nullopt;
  }
  return parsed;
}

// Writes what run_case produced: the result (ok, not converged), the rows a
// canceled sweep finished, or the failure's reason.
void worker_pool::record_outcome(const job_run& run, case_kind kind, const run_outcome& out) {
  auto serialise = [&](std::string& text) {
    try {
      text = out.result.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
      return true;
    } catch (const std::exception& e) {
      finish_failed(run, std::string("result could not be serialised: ") + e.what());
      return false;
    }
  };
  switch (out.status) {
    case solver::solve_status::ok:
    case solver::solve_status::not_converged: {
      std::string text;
      if (!serialise(text)) return;
      finish_succeeded(run, text, summarize(out, kind));
      return;
    }
    case solver::solve_status::canceled: {
      // A sweep keeps the rows it finished; a single solve has nothing to keep.
      std::optional<std::string> partial;
      if (is_sweep(kind) && out.result.is_object() && out.result.contains("table")) {
        std::string text;
        if (!serialise(text)) return;
        partial = std::move(text);
      }
      finish_canceled(run, partial, summarize(out, kind));
      return;
    }
    default: {
      std::string reason = solver::to_string(out.status);
      if (!out.message.empty()) reason += ": " + out.message;
      finish_failed(run, reason);
      return;
    }
  }
}

// Each outcome is counted in the metrics inside metrics::finishing(), together
// with the store write that makes it visible: a /metrics that is read after
// a client saw the job finished counts it (render waits for writes in flight).
void worker_pool::finish_failed(const job_run& run, const std::string& reason) {
  log_event(spdlog::level::info, "job failed", {{"job", run.job.id}, {"error", reason}});
  const double seconds = seconds_since(run.started);
  persist("fail", [&] {
    auto counted = metrics_.finishing();
    const bool ok = store_.fail(run.job.id, run.s.owner, reason);
    metrics_.observe_solve("failed", seconds);
    return ok;
  });
  if (finished_) finished_(run.job.id);
}

// A canceled job, or one interrupted by shutdown, which goes back to the queue.
void worker_pool::finish_canceled(const job_run& run, const std::optional<std::string>& partial,
                                  const result_summary& summary) {
  const double seconds = seconds_since(run.started);
  if (run.s.lost) {
    log_event(spdlog::level::warn, "job's lease was lost; stopped without writing a result", {{"job", run.job.id}});
    return;
  }
  if (run.s.interrupted) {
    persist("release", [&] { return store_.release(run.job.id, run.s.owner, options_.max_attempts); });
    log_event(spdlog::level::info, "job interrupted by shutdown; requeued unless out of attempts",
              {{"job", run.job.id}, {"attempt", run.job.attempts}});
    return;
  }
  if (run.s.timed_out) {
    char text[160];
    std::snprintf(text, sizeof text,
                  "time limit exceeded: stopped after %.1f s; a run may take at most %g s (--job-time-limit)", seconds,
                  options_.time_limit_seconds);
    finish_failed(run, text);
    return;
  }
  persist("cancel", [&] {
    auto counted = metrics_.finishing();
    const bool ok = store_.finish_canceled(run.job.id, run.s.owner, partial, summary);
    metrics_.observe_solve("canceled", seconds);
    return ok;
  });
  log_event(spdlog::level::info, "job canceled", {{"job", run.job.id}});
  if (finished_) finished_(run.job.id);
}

void worker_pool::finish_succeeded(const job_run& run, const std::string& text, const result_summary& summary) {
  const double seconds = seconds_since(run.started);
  // While the queue has work, the completion also claims this slot's next
  // job: one round trip per job.
  bool ok = persist("complete", [&] {
    auto counted = metrics_.finishing();
    auto out = store_.complete_and_claim(run.job.id, run.s.owner, text, summary, seconds * 1000.0,
                                         claiming_.load(), options_.lease_ms);
    run.s.next = std::move(out.next);
    metrics_.observe_solve(summary.converged ? "succeeded" : "succeeded_not_converged", seconds);
    return out.completed;
  });
  if (!ok) log_event(spdlog::level::warn, "job was taken from this worker; result discarded", {{"job", run.job.id}});
  if (log_enabled(spdlog::level::debug))
    log_event(spdlog::level::debug, "job succeeded",
              {{"job", run.job.id}, {"solve_ms", seconds * 1000.0}, {"converged", summary.converged}});
  if (finished_) finished_(run.job.id);
}

void worker_pool::supervise() {
  auto last_renew = clock_type::now();
  auto last_reap = clock_type::now();
  const auto renew_every = std::chrono::milliseconds(std::max<std::int64_t>(options_.lease_ms / 3, 50));
  auto last_upkeep = clock_type::now();
  auto last_checkpoint_warning = clock_type::now() - std::chrono::hours(1);
  std::int64_t checkpoint_failures = 0;
  while (!stopping_) {
    // Wake for the store upkeep every 250 ms, and at the nearest time limit.
    auto wake_at = last_upkeep + std::chrono::milliseconds(250);
    for (auto& s : slots_)
      if (auto d = s->deadline_ns.load(); d != 0 && s->job.load() != 0)
        wake_at = std::min(wake_at, clock_type::time_point(std::chrono::duration_cast<clock_type::duration>(
                                        std::chrono::nanoseconds(d))));
    {
      std::unique_lock lock(mutex_);
      wake_.wait_until(lock, wake_at, [&] { return stopping_.load(); });
    }
    if (stopping_) break;
    const auto now = clock_type::now();
    for (auto& s : slots_) {
      const auto d = s->deadline_ns.load();
      if (d != 0 && s->job.load() != 0 && !s->cancel && now.time_since_epoch() >= std::chrono::nanoseconds(d)) {
        s->timed_out = true;
        s->cancel = true;
      }
    }
    if (now - last_upkeep < std::chrono::milliseconds(250)) continue;
    last_upkeep = now;
    const bool renew = now - last_renew >= renew_every;
    if (renew) last_renew = now;
    for (auto& s : slots_) {
      auto id = s->job.load();
      if (id == 0) continue;
      try {
        if (!s->cancel && store_.cancel_requested(id)) s->cancel = true;
        if (renew && !store_.renew_lease(id, s->owner, options_.lease_ms) && s->job.load() == id) {
          // Expired and taken over (this process was stopped or cut off
          // longer than the lease): stop solving; nothing will be written.
          log_event(spdlog::level::warn, "lease lost; stopping the job", {{"job", id}, {"worker", s->owner}});
          s->lost = true;
          s->cancel = true;
        }
      } catch (const std::exception& e) {
        log_event(spdlog::level::warn, "lease upkeep failed", {{"job", id}, {"error", e.what()}});
      }
    }
    if (options_.checkpoint) {
      try {
        store_.checkpoint();
        checkpoint_failures = 0;
      } catch (const std::exception& e) {
        // At most one warning a minute while it keeps failing (it is retried
        // every 250 ms), with the count of failures since the last one.
        ++checkpoint_failures;
        if (now - last_checkpoint_warning >= std::chrono::minutes(1)) {
          last_checkpoint_warning = now;
          log_event(spdlog::level::warn, "WAL checkpoint failed",
                    {{"error", e.what()}, {"failures", checkpoint_failures}});
        }
      }
    }
    if (now - last_reap >= std::chrono::seconds(5)) {
      last_reap = now;
      try {
        if (int n = store_.recover_expired(options_.max_attempts); n > 0) {
          log_event(spdlog::level::warn, "requeued jobs whose lease expired", {{"jobs", n}});
          notify();
        }
      } catch (const std::exception& e) {
        log_event(spdlog::level::warn, "lease reaping failed", {{"error", e.what()}});
      }
    }
  }
}

}  // namespace shearfoil::server
