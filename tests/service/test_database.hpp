// The database engine the service tests run against, and a fresh database
// for each test.
//
// SHEARFOIL_TEST_ENGINE selects the engine: "sqlite" (default) or
// "postgresql". CTest runs the API suites once per engine (tests/service/
// CMakeLists.txt): the PostgreSQL runs share one throw-away cluster started by
// a fixture (tests/support/pg_cluster.sh), whose URI is in the file named by
// SHEARFOIL_TEST_PG_URI_FILE. A test executable started by hand with the
// engine set but no such file starts a cluster of its own, stopped when the
// process exits. Each test gets its own database (CREATE DATABASE), dropped
// when the test's temp_dir goes away.
#pragma once

#include <libpq-fe.h>
#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <stdexcept>
#include <string>

namespace shearfoil::server::testing {

inline bool engine_is_postgres() {
  const char* e = std::getenv("SHEARFOIL_TEST_ENGINE");
  return e && std::string(e) == "postgresql";
}

inline std::string shell_output(const std::string& command) {
  std::string out;
  if (FILE* p = ::popen(command.c_str(), "r")) {
    char buf[512];
    while (std::fgets(buf, sizeof buf, p)) out += buf;
    if (::pclose(p) != 0) throw std::runtime_error("failed: " + command);
  }
  while (!out.empty() && (out.back() == '\n' || out.back() == ' ')) out.pop_back();
  return out;
}

// A cluster this process started (no fixture): stopped at exit.
class own_cluster {
 public:
  own_cluster() {
    state_ = (std::filesystem::temp_directory_path() / ("shearfoil-pg-state-" + std::to_string(::getpid()))).string();
    uri_ = shell_output("bash " SHEARFOIL_SOURCE_DIR "/tests/support/pg_cluster.sh start " + state_);
  }
  ~own_cluster() {
    std::string cmd = "bash " SHEARFOIL_SOURCE_DIR "/tests/support/pg_cluster.sh stop " + state_;
    (void)std::system(cmd.c_str());
    std::error_code ec;
    std::filesystem::remove_all(state_, ec);
  }
  const std::string& uri() const { return uri_; }
  const std::string& state() const { return state_; }

 private:
  std::string state_, uri_;
};

// The folder of pg_cluster.sh's state (for `restart`), and the superuser URI
// of the cluster's `postgres` database.
struct cluster_info {
  std::string state, uri;
};

inline const cluster_info& pg_cluster() {
  static const cluster_info info = [] {
    if (const char* f = std::getenv("SHEARFOIL_TEST_PG_URI_FILE"); f && std::filesystem::exists(f)) {
      std::ifstream in(f);
      std::string uri;
      std::getline(in, uri);
      return cluster_info{std::filesystem::path(f).parent_path().string(), uri};
    }
    static own_cluster own;
    return cluster_info{own.state(), own.uri()};
  }();
  return info;
}

// The URI of database `name` in the test cluster.
inline std::string pg_database_uri(const std::string& name) {
  std::string base = pg_cluster().uri;
  return base.substr(0, base.rfind('/') + 1) + name;
}

// Runs one statement on the cluster's `postgres` database.
inline void pg_admin(const std::string& sql) {
  PGconn* c = PQconnectdb(pg_cluster().uri.c_str());
  if (PQstatus(c) != CONNECTION_OK) {
    std::string e = PQerrorMessage(c);
    PQfinish(c);
    throw std::runtime_error("test cluster: " + e);
  }
  PGresult* r = PQexec(c, sql.c_str());
  const bool ok = PQresultStatus(r) == PGRES_COMMAND_OK || PQresultStatus(r) == PGRES_TUPLES_OK;
  std::string e = PQresultErrorMessage(r);
  PQclear(r);
  PQfinish(c);
  if (!ok) throw std::runtime_error(sql + ": " + e);
}

// A database of its own for one test, dropped (connections and all) when
// destroyed.
class pg_database {
 public:
  pg_database() {
    static std::atomic<int> counter{0};
    name_ = "t" + std::to_string(::getpid()) + "_" + std::to_string(counter++);
    pg_admin("CREATE DATABASE " + name_ + " STRATEGY file_copy");
    uri_ = pg_database_uri(name_);
  }
  ~pg_database() {
    try {
      pg_admin("DROP DATABASE IF EXISTS " + name_ + " WITH (FORCE)");
    } catch (...) {
      // The cluster goes away with the fixture anyway.
    }
  }
  pg_database(const pg_database&) = delete;
  pg_database& operator=(const pg_database&) = delete;
  const std::string& uri() const { return uri_; }

 private:
  std::string name_, uri_;
};

}  // namespace shearfoil::server::testing
