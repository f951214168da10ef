// Scale-out benchmark: what the job store coordinates per second, and jobs/s
// end to end with several worker processes, on PostgreSQL and on SQLite.
// Loopback only, bounded; not a test: it prints numbers (a Markdown table).
//
//   0. batch insert: J jobs submitted in batches of 1000 (one transaction and
//      one multi-row statement each); rows/s.
//   1. store coordination: P processes (default 8), each with its own store
//      (its own connections), take no-op jobs (result "{}") from a queue of J
//      jobs until it is empty, in two ways: as the workers do it,
//      complete_and_claim (one round trip and one commit per job), and as
//      separate claim() + complete() calls (two of each). jobs/s = J / wall
//      time; beside it the CPU time (user + sys) of the client processes and
//      of the PostgreSQL server processes per job, which the load of other
//      programs on the machine disturbs far less than the wall time.
//   2. end to end: one `shearfoil serve --workers 0` and K `shearfoil worker
//      --workers 1` processes (K = 2, 4, 8) on PostgreSQL; cases posted in
//      batches of 500; jobs/s = jobs / time from the first POST until none is
//      queued or running, and the CPU time of all processes (shearfoil and
//      PostgreSQL) per job. Two kinds of case: trivial solves (uniform onset,
//      24 panels: a fraction of a millisecond, so the coordination dominates)
//      and Appendix E's Gaussian jet (41 x 41 grid, 100 panels, ~30-50 ms).
//      SQLite beside it: `shearfoil serve --workers 2` (one process per file,
//      at most 2 threads).
//
// PostgreSQL runs in a throw-away cluster (tests/support/pg_cluster.sh:
// fsync off, synchronous_commit on). SQLite: WAL, synchronous=NORMAL.
//
// usage: shearfoil_scaleout_bench [--processes 8] [--jobs 20000] [--e2e-jobs 4000]
//                                 [--appendix-e-jobs 300] [--skip-e2e]
#include <fcntl.h>
#include <libpq-fe.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cctype>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <httplib.h>
#include <sstream>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "service/job_store.hpp"

namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;
using steady = std::chrono::steady_clock;
using shearfoil::server::job_store;
using shearfoil::server::new_job;
using shearfoil::server::open_job_store;
using shearfoil::server::store_options;

std::string shell(const std::string& command) {
  std::string out;
  if (FILE* p = ::popen(command.c_str(), "r")) {
    char buf[512];
    while (std::fgets(buf, sizeof buf, p)) out += buf;
    ::pclose(p);
  }
  while (!out.empty() && out.back() == '\n') out.pop_back();
  return out;
}

void admin(const std::string& uri, const std::string& sql) {
  PGconn* c = PQconnectdb(uri.c_str());
  PQclear(PQexec(c, sql.c_str()));
  PQfinish(c);
}

// CPU seconds (user + sys) used so far by the PostgreSQL cluster: its
// postmaster with the children it reaped (cutime/cstime) and those alive.
std::string pg_data_dir;  // set in main
double pg_cpu_seconds() {
  if (pg_data_dir.empty()) return 0;
  std::ifstream pidfile(pg_data_dir + "/postmaster.pid");
  long postmaster = 0;
  pidfile >> postmaster;
  if (postmaster <= 0) return 0;
  const double tick = static_cast<double>(sysconf(_SC_CLK_TCK));
  auto stat = [](const fs::path& file, long& ppid, double& own, double& reaped) {
    std::ifstream in(file);
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const auto close = text.rfind(')');
    if (close == std::string::npos) return false;
    std::istringstream fields(text.substr(close + 2));
    std::string f[16];
    for (auto& x : f) fields >> x;  // state ppid pgrp ... utime(12) stime(13) cutime(14) cstime(15)
    ppid = std::atol(f[1].c_str());
    own = std::atof(f[11].c_str()) + std::atof(f[12].c_str());
    reaped = std::atof(f[13].c_str()) + std::atof(f[14].c_str());
    return true;
  };
  double total = 0;
  long ppid;
  double own, reaped;
  if (stat(fs::path("/proc") / std::to_string(postmaster) / "stat", ppid, own, reaped)) total += own + reaped;
  std::error_code ec;
  for (auto& d : fs::directory_iterator("/proc", ec)) {
    const auto name = d.path().filename().string();
    if (name.empty() || !std::isdigit(static_cast<unsigned char>(name[0]))) continue;
    if (stat(d.path() / "stat", ppid, own, reaped) && ppid == postmaster) total += own;
  }
  return total / tick;
}

double rusage_seconds(const rusage& u) {
  return u.ru_utime.tv_sec + u.ru_stime.tv_sec + 1e-6 * (u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

struct measured {
  double jobs_per_s = 0;
  double cpu_ms_per_job = 0;         // clients + database server
  double server_cpu_ms_per_job = 0;  // PostgreSQL's share
};

// A fresh location of the engine: a new database of the cluster, or a new file.
std::string fresh(const std::string& engine, const std::string& cluster_uri, const fs::path& dir, int n) {
  if (engine == "sqlite") return (dir / ("bench" + std::to_string(n) + ".db")).string();
  const std::string name = "bench" + std::to_string(n);
  admin(cluster_uri, "CREATE DATABASE " + name);
  return cluster_uri.substr(0, cluster_uri.rfind('/') + 1) + name;
}

// Queues `jobs` no-op jobs in batches of 1000; returns rows/s.
double fill(job_store& s, int jobs) {
  std::vector<new_job> batch;
  const auto t0 = steady::now();
  for (int i = 0; i < jobs; ++i) {
    batch.push_back({"{\"n\":" + std::to_string(i) + "}", 0, {}, "single"});
    if (batch.size() == 1000 || i + 1 == jobs) {
      s.submit(batch, std::nullopt);
      batch.clear();
    }
  }
  return jobs / std::chrono::duration<double>(steady::now() - t0).count();
}

// Part 1: P processes claim and complete until the queue is empty; with
// `combined`, each completion claims the next job (complete_and_claim).
measured coordination(const std::string& location, int processes, int jobs, bool combined, double* insert_rate) {
  {
    store_options o;
    o.path = location;
    auto s = open_job_store(o);
    const double rate = fill(*s, jobs);
    if (insert_rate) *insert_rate = rate;
  }
  int go[2];
  if (::pipe(go) != 0) return {};
  std::vector<pid_t> kids;
  for (int p = 0; p < processes; ++p) {
    pid_t pid = fork();
    if (pid == 0) {
      ::close(go[1]);
      store_options o;
      o.path = location;
      o.pool_size = 2;
      auto s = open_job_store(o);
      char c;
      if (::read(go[0], &c, 1) < 0) _exit(3);  // start together
      const std::string owner = "bench/" + std::to_string(p);
      int done = 0;
      std::optional<shearfoil::server::claimed_job> j;
      for (;;) {
        if (!j) {
          try {
            j = s->claim(owner, 60000);
          } catch (const std::exception& e) {
            continue;  // SQLite busy: try again
          }
        }
        if (!j) break;
        std::optional<shearfoil::server::claimed_job> next;
        for (int attempt = 0; attempt < 100; ++attempt) {
          try {
            if (combined) {
              next = s->complete_and_claim(j->id, owner, "{}", {}, 0.0, true, 60000).next;
            } else {
              s->complete(j->id, owner, "{}", {}, 0.0);
            }
            ++done;
            break;
          } catch (const std::exception& e) {
            // SQLite busy past its timeout: try again
          }
        }
        j = std::move(next);
      }
      _exit(done > 0 ? 0 : 1);
    }
    kids.push_back(pid);
  }
  ::close(go[0]);
  std::this_thread::sleep_for(std::chrono::milliseconds(500));  // all connected
  const double pg0 = pg_cpu_seconds();
  const auto t0 = steady::now();
  ::close(go[1]);  // EOF releases them all
  double client_cpu = 0;
  for (auto k : kids) {
    int status = 0;
    rusage u{};
    wait4(k, &status, 0, &u);
    client_cpu += rusage_seconds(u);
  }
  const double seconds = std::chrono::duration<double>(steady::now() - t0).count();
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // their server processes exit and are reaped
  const double server_cpu = pg_cpu_seconds() - pg0;
  store_options o;
  o.path = location;
  auto s = open_job_store(o);
  auto counts = s->counts();
  if (counts[shearfoil::server::job_status::succeeded] != jobs)
    std::fprintf(stderr, "warning: %lld of %d jobs succeeded\n",
                 static_cast<long long>(counts[shearfoil::server::job_status::succeeded]), jobs);
  return {jobs / seconds, 1000 * (client_cpu + server_cpu) / jobs, 1000 * server_cpu / jobs};
}

// A child `shearfoil` process with its log in a file.
pid_t spawn(std::vector<std::string> args, const std::string& log) {
  args.insert(args.begin(), SHEARFOIL_EXE);
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = fork();
  if (pid == 0) {
    int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    dup2(fd, 2);
    int null_fd = ::open("/dev/null", O_WRONLY);
    dup2(null_fd, 1);
    setenv("SPDLOG_LEVEL", "warn", 1);
    execv(argv[0], argv.data());
    _exit(127);
  }
  return pid;
}

int port_of(const std::string& log) {
  for (int i = 0; i < 1000; ++i) {
    std::ifstream in(log);
    std::string line;
    while (std::getline(in, line)) {
      auto j = json::parse(line, nullptr, false);
      if (j.is_object() && j.value("msg", "") == "listening") return j["port"].get<int>();
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return 0;
}

// A case of part 2: trivial (uniform onset, 24 panels) or Appendix E's jet.
json bench_case(bool appendix_e, int i) {
  if (appendix_e)
    return {{"airfoil", {{"type", "joukowski"}, {"center", {-0.05, 0.05}}, {"radius", 0.5}}},
            {"panels", 100},
            {"control_point", 0.6},
            {"alpha_deg", 0.001 * i},
            {"onset", {{"type", "gaussian"}, {"speed", 3.5}, {"amplitude", 2.765}, {"width", 1.0}}},
            {"domain", {{"size", 10}, {"grid", 41}}},
            {"iteration", {{"max", 100}, {"tolerance", 1e-4}}}};
  return {{"airfoil", {{"type", "naca4"}, {"code", "2412"}}},
          {"panels", 24},
          {"alpha_deg", -5.0 + 0.001 * i},
          {"onset", {{"type", "uniform"}, {"speed", 1.0}}}};
}

// Part 2: E jobs through the HTTP API, run by the given worker processes;
// the CPU time is that of every shearfoil process over its whole life
// (start-up and shutdown included) plus PostgreSQL's over the same span.
measured end_to_end(const std::string& location, int worker_processes, int jobs, bool appendix_e,
                    const fs::path& dir) {
  const double pg0 = pg_cpu_seconds();
  const bool sqlite = !shearfoil::server::is_postgres_location(location);
  std::vector<pid_t> kids;
  static int run = 0;  // a log of its own per run: an old one would name an old port
  const std::string api_log = (dir / ("api" + std::to_string(run++) + ".log")).string();
  // serve logs "listening" at info; read the port from an info-level log.
  std::vector<std::string> args = {"serve", "--port", "0", "--db", location, "--workers", sqlite ? "2" : "0"};
  pid_t api = fork();
  if (api == 0) {
    int fd = ::open(api_log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    dup2(fd, 2);
    setenv("SPDLOG_LEVEL", "info", 1);
    args.insert(args.begin(), SHEARFOIL_EXE);
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    execv(argv[0], argv.data());
    _exit(127);
  }
  kids.push_back(api);
  const int port = port_of(api_log);
  for (int w = 0; w < worker_processes && !sqlite; ++w) {
    // Appends, not "w" + std::to_string(...): GCC 12 warns -Wrestrict on
    // operator+(const char*, std::string&&) (GCC bug 105329).
    std::string log = "w";
    log += std::to_string(run);
    log += "_";
    log += std::to_string(w);
    log += ".log";
    kids.push_back(spawn({"worker", "--db", location, "--workers", "1"}, (dir / log).string()));
  }
  std::this_thread::sleep_for(std::chrono::seconds(1));  // workers connected and listening
  httplib::Client c("127.0.0.1", port);
  c.set_read_timeout(60);
  const auto t0 = steady::now();
  for (int posted = 0; posted < jobs; posted += 500) {
    json batch = json::array();
    for (int i = posted; i < std::min(jobs, posted + 500); ++i)
      batch.push_back(bench_case(appendix_e, i));
    auto r = c.Post("/v1/jobs:batch", batch.dump(), "application/json");
    if (!r || r->status != 202) std::fprintf(stderr, "batch refused: %d\n", r ? r->status : -1);
  }
  double seconds = 0;
  const auto give_up = t0 + std::chrono::seconds(600);
  while (steady::now() < give_up) {
    auto r = c.Get("/v1/jobs?status=queued&limit=1");
    auto q = r ? json::parse(r->body, nullptr, false) : json();
    auto r2 = c.Get("/v1/jobs?status=running&limit=1");
    auto q2 = r2 ? json::parse(r2->body, nullptr, false) : json();
    if (q.is_object() && q2.is_object() && q["jobs"].empty() && q2["jobs"].empty()) {
      seconds = std::chrono::duration<double>(steady::now() - t0).count();
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  for (auto k : kids) ::kill(k, SIGTERM);
  double cpu = 0;
  for (auto k : kids) {
    int status = 0;
    rusage u{};
    wait4(k, &status, 0, &u);
    cpu += rusage_seconds(u);
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // their server processes exit and are reaped
  const double server_cpu = sqlite ? 0.0 : pg_cpu_seconds() - pg0;
  if (seconds <= 0) return {};
  return {jobs / seconds, 1000 * (cpu + server_cpu) / jobs, 1000 * server_cpu / jobs};
}

}  // namespace

int main(int argc, char** argv) {
  int processes = 8, jobs = 20000, e2e_jobs = 4000, appendix_e_jobs = 300;
  bool e2e = true;
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    if (a == "--skip-e2e") {
      e2e = false;
      continue;
    }
    if (i + 1 >= argc) break;
    if (a == "--processes") processes = std::atoi(argv[++i]);
    else if (a == "--jobs") jobs = std::atoi(argv[++i]);
    else if (a == "--e2e-jobs") e2e_jobs = std::atoi(argv[++i]);
    else if (a == "--appendix-e-jobs") appendix_e_jobs = std::atoi(argv[++i]);
  }
  std::signal(SIGPIPE, SIG_IGN);
  const fs::path dir = fs::temp_directory_path() / ("shearfoil-scaleout-" + std::to_string(getpid()));
  fs::create_directories(dir);
  const std::string script = std::string(SHEARFOIL_SOURCE_DIR) + "/tests/support/pg_cluster.sh";
  const std::string cluster = shell("bash " + script + " start " + (dir / "pg").string());
  if (cluster.empty()) {
    std::fprintf(stderr, "could not start a PostgreSQL cluster\n");
    return 1;
  }
  {
    std::ifstream in(dir / "pg" / "dir");
    std::getline(in, pg_data_dir);
    if (!pg_data_dir.empty()) pg_data_dir += "/data";
  }
  std::printf("load average at start: %s\n\n", shell("cut -d' ' -f1-3 /proc/loadavg").c_str());
  int n = 0;
  std::printf("| measure | PostgreSQL | SQLite |\n|---|---|---|\n");
  double pg_insert = 0, lite_insert = 0;
  const measured pg = coordination(fresh("postgresql", cluster, dir, n++), processes, jobs, true, &pg_insert);
  const measured lite = coordination(fresh("sqlite", cluster, dir, n++), processes, jobs, true, &lite_insert);
  std::printf("| batch insert, batches of 1000 (rows/s) | %.0f | %.0f |\n", pg_insert, lite_insert);
  std::printf("| store coordination, %d processes, no-op solves, complete_and_claim (jobs/s) | %.0f | %.0f |\n",
              processes, pg.jobs_per_s, lite.jobs_per_s);
  std::printf("|   CPU per job, clients + server (ms; PostgreSQL server's share) | %.3f (%.3f) | %.3f |\n",
              pg.cpu_ms_per_job, pg.server_cpu_ms_per_job, lite.cpu_ms_per_job);
  std::fflush(stdout);
  const measured pg2 = coordination(fresh("postgresql", cluster, dir, n++), processes, jobs, false, nullptr);
  const measured lite2 = coordination(fresh("sqlite", cluster, dir, n++), processes, jobs, false, nullptr);
  std::printf("| store coordination, %d processes, no-op solves, claim + complete (jobs/s) | %.0f | %.0f |\n",
              processes, pg2.jobs_per_s, lite2.jobs_per_s);
  std::printf("|   CPU per job, clients + server (ms; PostgreSQL server's share) | %.3f (%.3f) | %.3f |\n",
              pg2.cpu_ms_per_job, pg2.server_cpu_ms_per_job, lite2.cpu_ms_per_job);
  std::fflush(stdout);
  if (e2e) {
    for (bool appendix_e : {false, true}) {
      const int count = appendix_e ? appendix_e_jobs : e2e_jobs;
      const char* what = appendix_e ? "Appendix E jet jobs" : "trivial jobs";
      for (int k : {2, 4, 8}) {
        const measured e = end_to_end(fresh("postgresql", cluster, dir, n++), k, count, appendix_e, dir);
        std::printf("| end to end, %d worker processes x 1 thread, %d %s (jobs/s; CPU ms/job) | %.0f; %.2f | |\n",
                    k, count, what, e.jobs_per_s, e.cpu_ms_per_job);
        std::fflush(stdout);
      }
      const measured e = end_to_end(fresh("sqlite", cluster, dir, n++), 0, count, appendix_e, dir);
      std::printf("| end to end, serve --workers 2 (one process), %d %s (jobs/s; CPU ms/job) | | %.0f; %.2f |\n",
                  count, what, e.jobs_per_s, e.cpu_ms_per_job);
      std::fflush(stdout);
    }
  }
  std::printf("\nload average at end: %s\n", shell("cut -d' ' -f1-3 /proc/loadavg").c_str());
  shell("bash " + script + " stop " + (dir / "pg").string());
  std::error_code ec;
  fs::remove_all(dir, ec);
  return 0;
}
