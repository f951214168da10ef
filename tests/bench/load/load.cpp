// Load benchmark of `shearfoil serve` (its speed targets), loopback only and
// bounded in time. Not a test: it prints numbers.
//
//   1. idle RSS of a fresh server;
//   2. end-to-end throughput with N concurrent clients (default 32), each
//      submitting uniform 100-panel cases and waiting for the result to be
//      readable (submit -> GET /v1/jobs/{id}?wait= -> GET /result), with the p50
//      and p99 of POST /v1/jobs latency and of end-to-end latency, and peak RSS;
//   3. with 100 000 finished jobs in the database: GET /v1/jobs?limit=50
//      (first page, a deep cursor, a status filter) and the claim transaction.
//
// usage: shearfoil_load [--exe PATH] [--clients 32] [--seconds 20] [--jobs 20000]
//                       [--finished 100000] [--poll-ms 0] [--workers 2]
//   --poll-ms N  clients poll GET /v1/jobs/{id} every N ms instead of long-polling.
#include <fcntl.h>
#include <signal.h>
#include <sqlite3.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <httplib.h>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "service/job_store.hpp"

namespace {

using json = nlohmann::json;
using clock_type = std::chrono::steady_clock;
namespace fs = std::filesystem;
using shearfoil::server::open_job_store;
using shearfoil::server::new_job;
using shearfoil::server::store_options;

struct options {
  std::string exe = SHEARFOIL_EXE;
  int clients = 32;
  double seconds = 20;
  int jobs = 20000;
  int finished = 100000;
  int poll_ms = 0;
  int workers = 2;
};

double ms_since(clock_type::time_point t0) {
  return std::chrono::duration<double, std::milli>(clock_type::now() - t0).count();
}

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  std::size_t i = static_cast<std::size_t>(p / 100.0 * static_cast<double>(v.size() - 1) + 0.5);
  return v[std::min(i, v.size() - 1)];
}

long rss_kb(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("VmRSS:", 0) == 0) return std::stol(line.substr(6));
  return -1;
}

// `shearfoil serve` on 127.0.0.1 and a free port, logging to a file.
class server_process {
 public:
  server_process(const options& o, const std::string& db, const std::string& log) {
    std::vector<std::string> args = {o.exe, "serve", "--port", "0", "--bind", "127.0.0.1", "--db", db,
                                     "--workers", std::to_string(o.workers), "--grace", "5"};
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    int log_fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    pid_ = fork();
    if (pid_ == 0) {
      dup2(log_fd, 2);
      execv(argv[0], argv.data());
      _exit(127);
    }
    ::close(log_fd);
    const auto give_up = clock_type::now() + std::chrono::seconds(20);
    while (port_ == 0 && clock_type::now() < give_up) {
      std::ifstream in(log);
      std::string line;
      while (std::getline(in, line)) {
        auto j = json::parse(line, nullptr, false);
        if (j.is_object() && j.value("msg", "") == "listening") port_ = j.value("port", 0);
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    if (port_ == 0) throw std::runtime_error("server did not start; see " + log);
  }
  ~server_process() { stop(); }
  void stop() {
    if (pid_ <= 0) return;
    ::kill(pid_, SIGTERM);
    waitpid(pid_, nullptr, 0);
    pid_ = -1;
  }
  int port() const { return port_; }
  pid_t pid() const { return pid_; }

 private:
  pid_t pid_ = -1;
  int port_ = 0;
};

json uniform_case(double alpha) {
  return {{"airfoil", {{"type", "naca4"}, {"code", "2412"}}},
          {"panels", 100},
          {"alpha_deg", alpha},
          {"onset", {{"type", "uniform"}, {"speed", 1.0}}}};
}

void throughput(const options& o, const fs::path& dir) {
  server_process server(o, (dir / "load.db").string(), (dir / "load.log").string());
  std::this_thread::sleep_for(std::chrono::seconds(1));
  const long idle_rss = rss_kb(server.pid());
  std::printf("idle RSS after start:          %6.1f MB   (target <= 30 MB)\n", idle_rss / 1024.0);

  // Warm-up: one job through the whole path.
  {
    httplib::Client c("127.0.0.1", server.port());
    auto r = c.Post("/v1/jobs", uniform_case(1.0).dump(), "application/json");
    if (!r || r->status != 202) throw std::runtime_error("warm-up POST failed");
    auto id = json::parse(r->body)["id"].get<std::string>();
    c.Get(("/v1/jobs/" + id + "?wait=10").c_str());
  }

  std::atomic<int> issued{0}, completed{0}, errors{0};
  std::atomic<bool> stop{false};
  std::mutex mutex;
  std::vector<double> post_ms, e2e_ms;
  std::atomic<long> peak_rss{0};
  std::thread sampler([&] {
    while (!stop) {
      peak_rss = std::max(peak_rss.load(), rss_kb(server.pid()));
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
  });
  const auto t0 = clock_type::now();
  const auto deadline = t0 + std::chrono::duration_cast<clock_type::duration>(std::chrono::duration<double>(o.seconds));
  std::vector<std::thread> clients;
  for (int t = 0; t < o.clients; ++t)
    clients.emplace_back([&, t] {
      httplib::Client c("127.0.0.1", server.port());
      c.set_keep_alive(true);
      c.set_tcp_nodelay(true);
      c.set_read_timeout(30);
      std::vector<double> my_post, my_e2e;
      while (!stop && clock_type::now() < deadline && issued.fetch_add(1) < o.jobs) {
        const auto start = clock_type::now();
        auto r = c.Post("/v1/jobs", uniform_case(-5.0 + 0.001 * (t * 1000 + my_post.size() % 1000)).dump(),
                        "application/json");
        my_post.push_back(ms_since(start));
        if (!r || r->status != 202) {
          ++errors;
          continue;
        }
        const std::string id = json::parse(r->body)["id"];
        const std::string path = "/v1/jobs/" + id + (o.poll_ms > 0 ? "" : "?wait=10");
        bool done = false;
        for (int polls = 0; polls < 100000 && !done; ++polls) {
          auto g = c.Get(path.c_str());
          if (!g || g->status != 200) break;
          auto s = json::parse(g->body)["status"].get<std::string>();
          done = s == "succeeded" || s == "failed" || s == "canceled";
          if (!done && o.poll_ms > 0) std::this_thread::sleep_for(std::chrono::milliseconds(o.poll_ms));
        }
        if (!done) {
          ++errors;
          continue;
        }
        auto res = c.Get(("/v1/jobs/" + id + "/result").c_str());
        if (!res || res->status != 200) {
          ++errors;
          continue;
        }
        my_e2e.push_back(ms_since(start));
        ++completed;
      }
      std::lock_guard lock(mutex);
      post_ms.insert(post_ms.end(), my_post.begin(), my_post.end());
      e2e_ms.insert(e2e_ms.end(), my_e2e.begin(), my_e2e.end());
    });
  for (auto& c : clients) c.join();
  const double elapsed = ms_since(t0) / 1000.0;
  stop = true;
  sampler.join();
  std::printf("clients:                       %6d\n", o.clients);
  std::printf("jobs completed end-to-end:     %6d in %.1f s, %d errors\n", completed.load(), elapsed, errors.load());
  std::printf("end-to-end throughput:         %6.0f jobs/s (target >= 500)\n", completed / elapsed);
  std::printf("POST /v1/jobs latency:         p50 %.2f ms, p99 %.2f ms, max %.2f ms (target p99 <= 20 ms)\n",
              percentile(post_ms, 50), percentile(post_ms, 99), percentile(post_ms, 100));
  std::printf("submit -> result readable:     p50 %.2f ms, p99 %.2f ms\n", percentile(e2e_ms, 50),
              percentile(e2e_ms, 99));
  std::printf("peak RSS under load:           %6.1f MB   (target <= 150 MB)\n", peak_rss / 1024.0);
  std::this_thread::sleep_for(std::chrono::seconds(3));
  std::printf("RSS 3 s after the load:        %6.1f MB\n", rss_kb(server.pid()) / 1024.0);
}

// Fills `db` with `n` finished jobs (one transaction through the store, then
// marked succeeded with a small result each).
void seed_finished(const std::string& db, int n) {
  {
    const auto store = open_job_store(store_options{db});
    const std::string c = uniform_case(2.0).dump();
    std::vector<new_job> jobs(static_cast<std::size_t>(n), new_job{c, 0, ""});
    store->submit(jobs, std::nullopt);
  }
  sqlite3* h = nullptr;
  sqlite3_open(db.c_str(), &h);
  sqlite3_exec(h,
               "BEGIN; UPDATE jobs SET status='succeeded', attempts=1, started_ms=created_ms, "
               "finished_ms=created_ms+2, cl=0.74, cd=0.0008, cm_le=-0.24, cm_c4=-0.06, converged=1, "
               "iterations=1, solve_ms=1.1; INSERT INTO results (job_id, result_json) "
               "SELECT id, '{\"cl\":0.74}' FROM jobs; COMMIT;",
               nullptr, nullptr, nullptr);
  sqlite3_close(h);
}

void big_queue(const options& o, const fs::path& dir) {
  const std::string db = (dir / "big.db").string();
  auto t0 = clock_type::now();
  seed_finished(db, o.finished);
  std::printf("\nseeded %d finished jobs in %.1f s\n", o.finished, ms_since(t0) / 1000);

  {
    server_process server(o, db, (dir / "big.log").string());
    httplib::Client c("127.0.0.1", server.port());
    c.set_keep_alive(true);
    auto measure = [&](const std::string& label, const std::function<std::string(int)>& url) {
      std::vector<double> ms;
      for (int i = 0; i < 300; ++i) {
        auto start = clock_type::now();
        auto r = c.Get(url(i).c_str());
        ms.push_back(ms_since(start));
        if (!r || r->status != 200) throw std::runtime_error("GET failed: " + url(i));
      }
      std::printf("%-40s p50 %.2f ms, p99 %.2f ms (target < 5 ms)\n", label.c_str(), percentile(ms, 50),
                  percentile(ms, 99));
    };
    measure("GET /v1/jobs?limit=50", [](int) { return std::string("/v1/jobs?limit=50"); });
    // A cursor deep in the list: walk to page ~1000 once, then reuse it.
    std::string cursor;
    {
      std::string url = "/v1/jobs?limit=200";
      for (int page = 0; page < 250; ++page) {
        auto r = c.Get((url + (cursor.empty() ? "" : "&cursor=" + cursor)).c_str());
        auto j = json::parse(r->body);
        if (!j.contains("next_cursor")) break;
        cursor = j["next_cursor"];
      }
    }
    measure("GET /v1/jobs?limit=50&cursor=<deep>", [&](int) { return "/v1/jobs?limit=50&cursor=" + cursor; });
    measure("GET /v1/jobs?status=succeeded&limit=50",
            [](int) { return std::string("/v1/jobs?status=succeeded&limit=50"); });
    measure("GET /v1/jobs?status=queued&limit=50", [](int) { return std::string("/v1/jobs?status=queued&limit=50"); });
    measure("GET /v1/jobs/{id}", [&](int i) { return "/v1/jobs/" + std::to_string(1 + (i * 331) % o.finished); });
    auto m = c.Get("/metrics");
    auto start = clock_type::now();
    m = c.Get("/metrics");
    std::printf("%-40s %.2f ms (counts %d jobs)\n", "GET /metrics", ms_since(start), o.finished);
    server.stop();
  }

  // Claims, with the 100 000 finished jobs and 1 000 queued ones; then with
  // 100 000 queued ones (the deepest queue index).
  auto claims = [&](const std::string& label, int queued) {
    const auto store = open_job_store(store_options{db});
    std::vector<new_job> jobs(static_cast<std::size_t>(queued), new_job{uniform_case(3.0).dump(), 0, ""});
    store->submit(jobs, std::nullopt);
    std::vector<double> ms;
    for (int i = 0; i < 1000; ++i) {
      auto s = clock_type::now();
      auto j = store->claim("bench", 60000);
      double claim_ms = ms_since(s);
      if (!j) break;
      ms.push_back(claim_ms);
      store->complete(j->id, "bench", "{}", {}, 0.0);
    }
    std::printf("%-40s p50 %.3f ms, p99 %.3f ms (target < 5 ms)\n", label.c_str(), percentile(ms, 50),
                percentile(ms, 99));
  };
  claims("claim, 100k finished + 1k queued", 1000);
  claims("claim, 100k finished + 100k queued", 100000);
}

}  // namespace

constexpr const char* usage_text =
    "usage: shearfoil_load [--exe PATH] [--clients 32] [--seconds 20] [--jobs 20000]\n"
    "                      [--finished 100000] [--poll-ms 0] [--workers 2]\n"
    "Load benchmark of `shearfoil serve` on 127.0.0.1 (bounded in time; prints numbers):\n"
    "idle RSS, throughput and latency with N clients, listing and claim times with\n"
    "--finished finished jobs in the database (0 skips that part).\n"
    "  --poll-ms N  clients poll GET /v1/jobs/{id} every N ms instead of long-polling\n";

int main(int argc, char** argv) {
  options o;
  for (int i = 1; i < argc; i += 2) {
    const std::string k = argv[i];
    if (k == "--help" || k == "-h") {
      std::fputs(usage_text, stdout);
      return 0;
    }
    if (i + 1 >= argc) {
      std::fprintf(stderr, "option %s needs a value\n%s", k.c_str(), usage_text);
      return 2;
    }
    const std::string v = argv[i + 1];
    if (k == "--exe") o.exe = v;
    else if (k == "--clients") o.clients = std::stoi(v);
    else if (k == "--seconds") o.seconds = std::stod(v);
    else if (k == "--jobs") o.jobs = std::stoi(v);
    else if (k == "--finished") o.finished = std::stoi(v);
    else if (k == "--poll-ms") o.poll_ms = std::stoi(v);
    else if (k == "--workers") o.workers = std::stoi(v);
    else {
      std::fprintf(stderr, "unknown option %s\n%s", k.c_str(), usage_text);
      return 2;
    }
  }
  std::signal(SIGPIPE, SIG_IGN);
  std::string tmpl = (fs::temp_directory_path() / "shearfoil-load-XXXXXX").string();
  if (!mkdtemp(tmpl.data())) return 1;
  const fs::path dir = tmpl;
  int rc = 0;
  try {
    std::printf("shearfoil load benchmark (127.0.0.1 only), %u cores\n", std::thread::hardware_concurrency());
    throughput(o, dir);
    if (o.finished > 0) big_queue(o, dir);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "load: %s\n", e.what());
    rc = 1;
  }
  std::error_code ec;
  fs::remove_all(dir, ec);
  return rc;
}
