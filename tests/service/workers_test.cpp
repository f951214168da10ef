// The worker pool on a real job store, with the solve replaced through the
// worker_options seam: a solver that throws, one that never converges, one
// that runs until canceled, a store that fails at the moment of completion,
// leases renewed during a long solve, and throttled progress writes.
#include <gtest/gtest.h>
#include <sqlite3.h>

#include <atomic>
#include <condition_variable>
#include <mutex>
#include <cmath>

#include "contract/case_json.hpp"
#include "service/workers.hpp"
#include "service_test_support.hpp"

namespace shearfoil::server {
namespace {

using namespace testing;
using clock_type = std::chrono::steady_clock;

std::string normalized_case() { return contract::parse_case(uniform_case(2.0, 40)).normalized.dump(); }

std::int64_t submit(job_store& s) {
  new_job j{normalized_case(), 0, ""};
  return s.submit(std::span<const new_job>(&j, 1), std::nullopt).ids.at(0);
}

job_record wait_terminal(job_store& s, std::int64_t id, std::chrono::seconds timeout = std::chrono::seconds(20)) {
  const auto give_up = clock_type::now() + timeout;
  job_record r;
  while (clock_type::now() < give_up) {
    r = *s.get(id);
    if (is_terminal(r.status)) return r;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return r;
}

solver::solve_result converged_result() {
  solver::solve_result r;
  r.status = solver::solve_status::ok;
  r.cl = 0.5;
  r.iterations = 1;
  return r;
}

struct fixture {
  explicit fixture(std::function<void(worker_options&)> adjust = {}, std::function<int(std::string_view)> fault = {}) {
    quiet_logs();
    store_options so;
    so.path = dir.db();
    so.fault = std::move(fault);
    store = open_job_store(so);
    worker_options wo;
    wo.count = 1;
    wo.owner_prefix = "test";
    if (adjust) adjust(wo);
    pool = std::make_unique<worker_pool>(*store, stats, wo);
    pool->start();
  }
  ~fixture() {
    pool->stop_claiming();
    pool->interrupt();
    pool->join(clock_type::now() + std::chrono::seconds(5));
  }
  temp_dir dir;
  metrics stats;
  std::unique_ptr<job_store> store;
  std::unique_ptr<worker_pool> pool;
};

TEST(Workers, ASolverExceptionFailsTheJobAndTheWorkerGoesOn) {
  std::atomic<int> calls{0};
  fixture f([&](worker_options& o) {
    o.solve = [&](const solver::solve_case&, const solver::solve_control&) -> solver::solve_result {
      if (calls++ == 0) throw std::runtime_error("matrix exploded");
      return converged_result();
    };
  });
  auto bad = submit(*f.store);
  auto good = submit(*f.store);
  f.pool->notify();
  auto r = wait_terminal(*f.store, bad);
  EXPECT_EQ(r.status, job_status::failed);
  EXPECT_NE(r.error.find("matrix exploded"), std::string::npos) << r.error;
  EXPECT_EQ(wait_terminal(*f.store, good).status, job_status::succeeded);
}

TEST(Workers, ANonConvergedSolveSucceedsWithConvergedFalse) {
  fixture f([](worker_options& o) {
    o.solve = [](const solver::solve_case&, const solver::solve_control&) {
      auto r = converged_result();
      r.status = solver::solve_status::not_converged;
      r.converged = false;
      r.iterations = 100;
      r.residual_history.assign(100, 0.1);
      return r;
    };
  });
  auto id = submit(*f.store);
  f.pool->notify();
  auto r = wait_terminal(*f.store, id);
  ASSERT_EQ(r.status, job_status::succeeded);
  ASSERT_TRUE(r.summary);
  EXPECT_FALSE(r.summary->converged);
  auto result = json::parse(*f.store->result(id));
  EXPECT_EQ(result["converged"], false);
}

TEST(Workers, SolverFailureStatusesFailTheJobWithTheReason) {
  fixture f([](worker_options& o) {
    o.solve = [](const solver::solve_case&, const solver::solve_control&) {
      solver::solve_result r;
      r.status = solver::solve_status::singular;
      r.message = "vortex system is singular";
      return r;
    };
  });
  auto id = submit(*f.store);
  f.pool->notify();
  auto r = wait_terminal(*f.store, id);
  EXPECT_EQ(r.status, job_status::failed);
  EXPECT_EQ(r.error, "singular: vortex system is singular");
}

// A solve that iterates until its cancel flag rises, reporting progress.
solver::solve_result until_canceled(const solver::solve_control& c, std::atomic<int>* iterations = nullptr) {
  for (int i = 1; i < 100000; ++i) {
    if (c.cancel && c.cancel->load()) {
      solver::solve_result r;
      r.status = solver::solve_status::canceled;
      return r;
    }
    if (c.progress) c.progress(i, 1.0 / i);
    if (iterations) ++*iterations;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return converged_result();
}

TEST(Workers, CancelReachesARunningSolveThroughMemoryAndThroughTheDatabase) {
  fixture f([](worker_options& o) {
    o.solve = [](const solver::solve_case&, const solver::solve_control& c) { return until_canceled(c); };
  });
  auto a = submit(*f.store);
  f.pool->notify();
  while (f.store->get(a)->status != job_status::running) std::this_thread::sleep_for(std::chrono::milliseconds(2));
  EXPECT_EQ(f.store->cancel(a), cancel_outcome::requested);
  f.pool->request_cancel(a);  // the fast path the HTTP handler takes
  EXPECT_EQ(wait_terminal(*f.store, a).status, job_status::canceled);

  // Without the in-memory nudge (a cancel written by another process), the
  // supervisor finds the flag in the database.
  auto b = submit(*f.store);
  f.pool->notify();
  while (f.store->get(b)->status != job_status::running) std::this_thread::sleep_for(std::chrono::milliseconds(2));
  EXPECT_EQ(f.store->cancel(b), cancel_outcome::requested);
  EXPECT_EQ(wait_terminal(*f.store, b, std::chrono::seconds(5)).status, job_status::canceled);
}

TEST(Workers, ProgressWritesAreThrottled) {
  std::atomic<int> progress_writes{0};
  fixture f(
      [](worker_options& o) {
        o.progress_interval_ms = 100;
        o.solve = [](const solver::solve_case&, const solver::solve_control& c) {
          const auto end = clock_type::now() + std::chrono::milliseconds(500);
          int i = 0;
          while (clock_type::now() < end) c.progress(++i, 1e-3);  // a very fast iteration
          return converged_result();
        };
      },
      [&](std::string_view op) {
        if (op == "progress") ++progress_writes;
        return SQLITE_OK;
      });
  auto id = submit(*f.store);
  f.pool->notify();
  EXPECT_EQ(wait_terminal(*f.store, id).status, job_status::succeeded);
  EXPECT_GE(progress_writes.load(), 2);
  EXPECT_LE(progress_writes.load(), 8);  // ~ 500 ms / 100 ms, not one per iteration
}

// The throttle holds back all but the first report of a fast solve; the
// finished job must still show the last iteration and its residual, which
// is what the summary's iteration count says.
TEST(Workers, AFinishedJobsProgressIsItsLastIteration) {
  fixture f([](worker_options& o) {
    o.progress_interval_ms = 60000;  // only the first report passes the throttle
    o.solve = [](const solver::solve_case&, const solver::solve_control& c) {
      for (int i = 1; i <= 12; ++i) c.progress(i, std::pow(10.0, -i));
      auto r = converged_result();
      r.iterations = 12;
      return r;
    };
  });
  auto id = submit(*f.store);
  f.pool->notify();
  auto r = wait_terminal(*f.store, id);
  ASSERT_EQ(r.status, job_status::succeeded);
  ASSERT_TRUE(r.progress_iteration.has_value());
  EXPECT_EQ(*r.progress_iteration, 12);
  ASSERT_TRUE(r.progress_residual.has_value());
  EXPECT_DOUBLE_EQ(*r.progress_residual, 1e-12);
}

TEST(Workers, AFullDiskAtCompletionIsRetriedAndTheResultWrittenOnce) {
  std::atomic<int> failures_left{3};
  fixture f([](worker_options& o) {
    o.solve = [](const solver::solve_case&, const solver::solve_control&) { return converged_result(); };
  },
            [&](std::string_view op) {
              if (op == "commit:complete" && failures_left > 0) {
                --failures_left;
                return SQLITE_FULL;
              }
              return SQLITE_OK;
            });
  auto id = submit(*f.store);
  f.pool->notify();
  auto r = wait_terminal(*f.store, id);
  EXPECT_EQ(r.status, job_status::succeeded);
  EXPECT_EQ(failures_left.load(), 0);
  EXPECT_TRUE(f.store->result(id));
}

TEST(Workers, LeasesAreRenewedDuringALongSolve) {
  fixture f([](worker_options& o) {
    o.lease_ms = 300;
    o.solve = [](const solver::solve_case&, const solver::solve_control&) {
      std::this_thread::sleep_for(std::chrono::milliseconds(1200));
      return converged_result();
    };
  });
  auto id = submit(*f.store);
  f.pool->notify();
  while (f.store->get(id)->status != job_status::running) std::this_thread::sleep_for(std::chrono::milliseconds(2));
  std::this_thread::sleep_for(std::chrono::milliseconds(700));
  // Past the first lease: an expiry sweep right now must not take the job away.
  EXPECT_EQ(f.store->recover_expired(3), 0);
  auto r = wait_terminal(*f.store, id);
  EXPECT_EQ(r.status, job_status::succeeded);
  EXPECT_EQ(r.attempts, 1);
}

TEST(Workers, ShutdownInterruptRequeuesTheRunningJob) {
  fixture f([](worker_options& o) {
    o.solve = [](const solver::solve_case&, const solver::solve_control& c) { return until_canceled(c); };
  });
  auto id = submit(*f.store);
  auto queued = submit(*f.store);
  f.pool->notify();
  while (f.store->get(id)->status != job_status::running) std::this_thread::sleep_for(std::chrono::milliseconds(2));
  f.pool->stop_claiming();
  EXPECT_FALSE(f.pool->wait_idle(clock_type::now() + std::chrono::milliseconds(100)));
  f.pool->interrupt();
  EXPECT_TRUE(f.pool->join(clock_type::now() + std::chrono::seconds(5)));
  auto r = f.store->get(id);
  EXPECT_EQ(r->status, job_status::queued);
  EXPECT_EQ(r->attempts, 1);  // the interrupted run counts as an attempt (3 of them fail the job)
  EXPECT_EQ(f.store->get(queued)->status, job_status::queued);  // never claimed while draining
}

// A solve that ignores its cancel flag past the join deadline: join() gives
// the job back and detaches the thread. When that solve finally returns --
// after the pool, the store and the metrics are destroyed, as at the end of
// a test_server -- it must write nothing: no progress, no outcome (under
// -DSHEARFOIL_SANITIZE=ON a touch of the freed pool or store is a
// heap-use-after-free report; without it, a crash or a write to freed memory).
TEST(Workers, ADetachedSolveTouchesNothingAfterThePoolIsGone) {
  struct gate {
    std::mutex m;
    std::condition_variable cv;
    bool open = false, started = false, returned = false;
  };
  auto g = std::make_shared<gate>();  // shared with the detached thread: outlives the test's frame
  quiet_logs();
  temp_dir dir;
  store_options so;
  so.path = dir.db();
  auto store = open_job_store(so);
  auto stats = std::make_unique<metrics>();
  worker_options wo;
  wo.count = 1;
  wo.owner_prefix = "test";
  wo.progress_interval_ms = 0;
  wo.solve = [g](const solver::solve_case&, const solver::solve_control& c) {
    std::unique_lock lock(g->m);
    g->started = true;
    g->cv.notify_all();
    g->cv.wait(lock, [&] { return g->open; });  // deaf to c.cancel
    lock.unlock();
    for (int i = 1; i <= 3; ++i) c.progress(i, 1e-3);  // progress after the pool is gone
    lock.lock();
    g->returned = true;
    g->cv.notify_all();
    return converged_result();
  };
  auto pool = std::make_unique<worker_pool>(*store, *stats, wo);
  pool->start();
  auto id = submit(*store);
  pool->notify();
  {
    std::unique_lock lock(g->m);
    ASSERT_TRUE(g->cv.wait_for(lock, std::chrono::seconds(20), [&] { return g->started; }));
  }
  pool->stop_claiming();
  pool->interrupt();
  EXPECT_FALSE(pool->join(clock_type::now() + std::chrono::milliseconds(200)));
  auto r = store->get(id);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, job_status::queued);  // released by join(), the attempt counted
  EXPECT_EQ(r->attempts, 1);
  pool.reset();
  store.reset();
  stats.reset();
  {
    std::lock_guard lock(g->m);
    g->open = true;
  }
  g->cv.notify_all();
  {
    std::unique_lock lock(g->m);
    ASSERT_TRUE(g->cv.wait_for(lock, std::chrono::seconds(20), [&] { return g->returned; }));
  }
  // Give the thread time to do whatever it would do after its solve.
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  auto reopened = open_job_store(so);
  auto after = reopened->get(id);
  ASSERT_TRUE(after);
  EXPECT_EQ(after->status, job_status::queued);
  EXPECT_EQ(after->attempts, 1);
  EXPECT_FALSE(reopened->result(id));
}

}  // namespace
}  // namespace shearfoil::server
