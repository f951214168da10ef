// Scale-out benchmark: what the job store coordinates per second, and jobs/s
// end to end with several worker processes, on PostgreSQL and on SQLite.
// Loopback only, bounded; not a test: it prints numbers (a Markdown table).
//
//   1. store coordination: P processes (default 8), each with its own store
//      (its own connections), claim and complete no-op jobs (result "{}")
//      from a queue of J jobs until it is empty; jobs/s = J / wall time, each
//      job being one claim and one completion transaction.
//   2. end to end (PostgreSQL): one `shearfoil serve --workers 0` and K
//      `shearfoil worker --workers 1` processes (K = 2, 4, 8); E cheap cases
//      (uniform onset, 24 panels) posted in batches of 500; jobs/s = E / time
//      from the first POST until the last job succeeded. SQLite beside it:
//      `shearfoil serve --workers 2` (one process per file, at most 2 threads).
//
// PostgreSQL runs in a throw-away cluster (tests/support/pg_cluster.sh:
// fsync off, synchronous_commit on). SQLite: WAL, synchronous=NORMAL.
//
// usage: shearfoil_scaleout_bench [--processes 8] [--jobs 20000] [--e2e-jobs 4000]
#include <fcntl.h>
#include <libpq-fe.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <httplib.h>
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

// A fresh location of the engine: a new database of the cluster, or a new file.
std::string fresh(const std::string& engine, const std::string& cluster_uri, const fs::path& dir, int n) {
  if (engine == "sqlite") return (dir / ("bench" + std::to_string(n) + ".db")).string();
  const std::string name = "bench" + std::to_string(n);
  admin(cluster_uri, "CREATE DATABASE " + name);
  return cluster_uri.substr(0, cluster_uri.rfind('/') + 1) + name;
}

void fill(job_store& s, int jobs) {
  std::vector<new_job> batch;
  for (int i = 0; i < jobs; ++i) {
    batch.push_back({"{\"n\":" + std::to_string(i) + "}", 0, {}, "single"});
    if (batch.size() == 1000 || i + 1 == jobs) {
      s.submit(batch, std::nullopt);
      batch.clear();
    }
  }
}

// Part 1: P processes claim and complete until the queue is empty.
double coordination(const std::string& location, int processes, int jobs) {
  {
    store_options o;
    o.path = location;
    auto s = open_job_store(o);
    fill(*s, jobs);
  }
  int go[2];
  if (::pipe(go) != 0) return 0;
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
      for (;;) {
        std::optional<shearfoil::server::claimed_job> j;
        try {
          j = s->claim(owner, 60000);
        } catch (const std::exception& e) {
          continue;  // SQLite busy: try again
        }
        if (!j) break;
        for (int attempt = 0; attempt < 100; ++attempt) {
          try {
            s->complete(j->id, owner, "{}", {}, 0.0);
            ++done;
            break;
          } catch (const std::exception& e) {
            // SQLite busy past its timeout: try again
          }
        }
      }
      _exit(done > 0 ? 0 : 1);
    }
    kids.push_back(pid);
  }
  ::close(go[0]);
  std::this_thread::sleep_for(std::chrono::milliseconds(500));  // all connected
  const auto t0 = steady::now();
  ::close(go[1]);  // EOF releases them all
  for (auto k : kids) waitpid(k, nullptr, 0);
  const double seconds = std::chrono::duration<double>(steady::now() - t0).count();
  store_options o;
  o.path = location;
  auto s = open_job_store(o);
  auto counts = s->counts();
  if (counts[shearfoil::server::job_status::succeeded] != jobs)
    std::fprintf(stderr, "warning: %lld of %d jobs succeeded\n",
                 static_cast<long long>(counts[shearfoil::server::job_status::succeeded]), jobs);
  return jobs / seconds;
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

// Part 2: E jobs through the HTTP API, run by the given worker processes.
double end_to_end(const std::string& location, int worker_processes, int jobs, const fs::path& dir) {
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
  for (int w = 0; w < worker_processes && !sqlite; ++w)
    kids.push_back(spawn({"worker", "--db", location, "--workers", "1"},
                         (dir / ("w" + std::to_string(run) + "_" + std::to_string(w) + ".log")).string()));
  std::this_thread::sleep_for(std::chrono::seconds(1));  // workers connected and listening
  httplib::Client c("127.0.0.1", port);
  c.set_read_timeout(60);
  const auto t0 = steady::now();
  for (int posted = 0; posted < jobs; posted += 500) {
    json batch = json::array();
    for (int i = posted; i < std::min(jobs, posted + 500); ++i)
      batch.push_back({{"airfoil", {{"type", "naca4"}, {"code", "2412"}}},
                       {"panels", 24},
                       {"alpha_deg", -5.0 + 0.001 * i},
                       {"onset", {{"type", "uniform"}, {"speed", 1.0}}}});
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
  for (auto k : kids) waitpid(k, nullptr, 0);
  return seconds > 0 ? jobs / seconds : 0;
}

}  // namespace

int main(int argc, char** argv) {
  int processes = 8, jobs = 20000, e2e_jobs = 4000;
  for (int i = 1; i + 1 < argc; i += 2) {
    std::string a = argv[i];
    if (a == "--processes") processes = std::atoi(argv[i + 1]);
    else if (a == "--jobs") jobs = std::atoi(argv[i + 1]);
    else if (a == "--e2e-jobs") e2e_jobs = std::atoi(argv[i + 1]);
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
  int n = 0;
  std::printf("| measure | PostgreSQL | SQLite |\n|---|---|---|\n");
  const double pg = coordination(fresh("postgresql", cluster, dir, n++), processes, jobs);
  const double lite = coordination(fresh("sqlite", cluster, dir, n++), processes, jobs);
  std::printf("| store coordination, %d processes, no-op solves (claim + complete, jobs/s) | %.0f | %.0f |\n",
              processes, pg, lite);
  std::fflush(stdout);
  for (int k : {2, 4, 8}) {
    const double e = end_to_end(fresh("postgresql", cluster, dir, n++), k, e2e_jobs, dir);
    std::printf("| end to end, %d worker processes x 1 thread, %d cheap jobs (jobs/s) | %.0f | |\n", k, e2e_jobs, e);
    std::fflush(stdout);
  }
  const double e = end_to_end(fresh("sqlite", cluster, dir, n++), 0, e2e_jobs, dir);
  std::printf("| end to end, serve --workers 2 (one process), %d cheap jobs (jobs/s) | | %.0f |\n", e2e_jobs, e);
  shell("bash " + script + " stop " + (dir / "pg").string());
  std::error_code ec;
  fs::remove_all(dir, ec);
  return 0;
}
