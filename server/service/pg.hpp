// A thin RAII layer over libpq for the PostgreSQL job store engine: a
// connection that owns its PGconn and prepares each statement once, a result
// that owns its PGresult, and a parameter list in text format. No ORM: the
// engine writes its SQL by hand (job_store_postgres.cpp).
//
// Every failure throws store_error, classified for the caller: the server
// cannot be reached or went away (connection lost, SQLSTATE classes 08 and
// 57P0x, too many connections) -> unavailable; lock and serialisation
// conflicts -> busy; disk full -> disk_full; anything else -> other.
#pragma once

#include <libpq-fe.h>

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "service/job_store.hpp"

namespace shearfoil::server::pg {

// Parameters of one statement, sent as text ($1, $2, ... in order of add()).
class params {
 public:
  params& add(std::int64_t v);
  params& add(int v) { return add(static_cast<std::int64_t>(v)); }
  params& add(double v);  // shortest text that reads back to the same double
  params& add(bool v) { return add_text(v ? "t" : "f"); }
  params& add(std::string_view v) { return add_text(std::string(v)); }
  params& add(const char* v) { return add_text(std::string(v)); }
  params& add(const std::string& v) { return add_text(v); }
  params& add_null();
  template <class T>
  params& add(const std::optional<T>& v) {
    return v ? add(*v) : add_null();
  }

  int size() const { return static_cast<int>(values_.size()); }
  // Pointers valid while this object lives and is not changed.
  std::vector<const char*> pointers() const;

 private:
  params& add_text(std::string v);
  std::vector<std::optional<std::string>> values_;
};

// PostgreSQL array literals in text form, for passing a whole column of a
// multi-row statement as one parameter ($n::text[], unnest(...)): elements are
// double-quoted with " and \ escaped; nullopt is NULL.
std::string text_array(const std::vector<std::optional<std::string>>& values);
std::string int_array(const std::vector<std::int64_t>& values);

// The rows of a statement that succeeded.
class result {
 public:
  explicit result(PGresult* r) : r_(r) {}
  int rows() const { return PQntuples(r_.get()); }
  // Rows an INSERT/UPDATE/DELETE touched.
  int affected() const;
  bool is_null(int row, int col) const { return PQgetisnull(r_.get(), row, col) != 0; }
  std::string text(int row, int col) const;
  std::int64_t i64(int row, int col) const;
  int i32(int row, int col) const { return static_cast<int>(i64(row, col)); }
  double f64(int row, int col) const;
  bool boolean(int row, int col) const;  // PostgreSQL's 't' / 'f'

 private:
  struct clear {
    void operator()(PGresult* r) const { PQclear(r); }
  };
  std::unique_ptr<PGresult, clear> r_;
};

class connection {
 public:
  // Connects (blocking, connect_timeout 5 s unless the URI says otherwise).
  // Throws store_error(unavailable) when the server cannot be reached.
  explicit connection(const std::string& uri);
  ~connection();
  connection(const connection&) = delete;
  connection& operator=(const connection&) = delete;

  // Runs one or more statements without parameters.
  void exec(const char* sql);
  // Runs `sql` (a string literal: it keys the cache of prepared statements)
  // with text parameters.
  result run(const char* sql, const params& p = {});

  // The connection is usable and outside any transaction (fit to be pooled).
  bool reusable() const;
  bool ok() const { return PQstatus(conn_) == CONNECTION_OK; }
  PGconn* raw() { return conn_; }

 private:
  [[noreturn]] void fail(PGresult* r, std::string_view what);
  PGconn* conn_ = nullptr;
  std::unordered_map<const char*, std::string> prepared_;  // sql -> statement name
};

// The kind of a failure, from its SQLSTATE and the state of the connection.
store_error::kind classify(const char* sqlstate, bool connection_ok);

}  // namespace shearfoil::server::pg
