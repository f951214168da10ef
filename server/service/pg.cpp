// The RAII layer over libpq (see pg.hpp).
#include "service/pg.hpp"

#include <charconv>
#include <cstdlib>
#include <cstring>

namespace shearfoil::server::pg {

// ------------------------------------------------------------------ params

params& params::add(std::int64_t v) { return add_text(std::to_string(v)); }

params& params::add(double v) {
  char buf[64];
  auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v);  // shortest round-trip form
  return add_text(std::string(buf, ec == std::errc() ? end : buf));
}

params& params::add_null() {
  values_.emplace_back(std::nullopt);
  return *this;
}

params& params::add_text(std::string v) {
  values_.emplace_back(std::move(v));
  return *this;
}

std::vector<const char*> params::pointers() const {
  std::vector<const char*> out;
  out.reserve(values_.size());
  for (auto& v : values_) out.push_back(v ? v->c_str() : nullptr);
  return out;
}

std::string text_array(const std::vector<std::optional<std::string>>& values) {
  std::string out = "{";
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (i) out += ',';
    if (!values[i]) {
      out += "NULL";
      continue;
    }
    out += '"';
    for (char c : *values[i]) {
      if (c == '"' || c == '\\') out += '\\';
      out += c;
    }
    out += '"';
  }
  out += '}';
  return out;
}

std::string int_array(const std::vector<std::int64_t>& values) {
  std::string out = "{";
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (i) out += ',';
    out += std::to_string(values[i]);
  }
  out += '}';
  return out;
}

// ------------------------------------------------------------------ result

int result::affected() const {
  const char* n = PQcmdTuples(r_.get());
  return n && *n ? std::atoi(n) : 0;
}

std::string result::text(int row, int col) const {
  if (is_null(row, col)) return {};
  return std::string(PQgetvalue(r_.get(), row, col), static_cast<std::size_t>(PQgetlength(r_.get(), row, col)));
}

std::int64_t result::i64(int row, int col) const {
  if (is_null(row, col)) return 0;
  const char* p = PQgetvalue(r_.get(), row, col);
  std::int64_t v = 0;
  std::from_chars(p, p + PQgetlength(r_.get(), row, col), v);
  return v;
}

double result::f64(int row, int col) const {
  if (is_null(row, col)) return 0.0;
  // strtod also reads PostgreSQL's "Infinity" / "NaN".
  return std::strtod(PQgetvalue(r_.get(), row, col), nullptr);
}

bool result::boolean(int row, int col) const {
  return !is_null(row, col) && PQgetvalue(r_.get(), row, col)[0] == 't';
}

// ------------------------------------------------------------------ errors

store_error::kind classify(const char* sqlstate, bool connection_ok) {
  using k = store_error::kind;
  if (!connection_ok) return k::unavailable;
  std::string_view s = sqlstate ? sqlstate : "";
  if (s.starts_with("08") || s == "57P01" || s == "57P02" || s == "57P03" || s == "53300") return k::unavailable;
  if (s == "40001" || s == "40P01" || s == "55P03") return k::busy;
  if (s == "53100") return k::disk_full;
  return k::other;
}

// ------------------------------------------------------------------ connection

connection::connection(const std::string& uri) {
  // Earlier keywords are defaults: what the URI says (expanded from dbname) wins.
  const char* keys[] = {"connect_timeout", "application_name", "dbname", nullptr};
  const char* values[] = {"5", "shearfoil", uri.c_str(), nullptr};
  conn_ = PQconnectdbParams(keys, values, 1);
  if (!conn_ || PQstatus(conn_) != CONNECTION_OK) {
    std::string message = conn_ ? PQerrorMessage(conn_) : "out of memory";
    while (!message.empty() && (message.back() == '\n' || message.back() == ' ')) message.pop_back();
    for (auto& c : message)
      if (c == '\n') c = ' ';
    if (conn_) PQfinish(conn_);
    conn_ = nullptr;
    throw store_error(store_error::kind::unavailable, "cannot connect to PostgreSQL: " + message);
  }
  // libpq prints NOTICEs ("relation ... already exists, skipping") to stderr,
  // where they would break the JSON log lines; they carry nothing we act on.
  PQsetNoticeProcessor(conn_, [](void*, const char*) {}, nullptr);
}

connection::~connection() {
  if (conn_) PQfinish(conn_);
}

bool connection::reusable() const {
  return conn_ && PQstatus(conn_) == CONNECTION_OK && PQtransactionStatus(conn_) == PQTRANS_IDLE;
}

void connection::fail(PGresult* r, std::string_view what) {
  const char* state = r ? PQresultErrorField(r, PG_DIAG_SQLSTATE) : nullptr;
  std::string sqlstate = state ? state : "";
  std::string message = r && *PQresultErrorMessage(r) ? PQresultErrorMessage(r) : PQerrorMessage(conn_);
  while (!message.empty() && (message.back() == '\n' || message.back() == ' ')) message.pop_back();
  for (auto& c : message)
    if (c == '\n') c = ' ';
  if (r) PQclear(r);
  auto kind = classify(sqlstate.c_str(), PQstatus(conn_) == CONNECTION_OK);
  throw store_error(kind, std::string(what) + ": " + message, sqlstate);
}

void connection::exec(const char* sql) {
  PGresult* r = PQexec(conn_, sql);
  auto status = r ? PQresultStatus(r) : PGRES_FATAL_ERROR;
  if (status != PGRES_COMMAND_OK && status != PGRES_TUPLES_OK) fail(r, std::string_view(sql).substr(0, 40));
  PQclear(r);
}

result connection::run(const char* sql, const params& p) {
  auto it = prepared_.find(sql);
  if (it == prepared_.end()) {
    // Appended, not "s" + std::to_string(...): GCC 12 reports a false
    // -Wrestrict for operator+(const char*, std::string&&) (GCC bug 105329).
    std::string name = "s";
    name += std::to_string(prepared_.size());
    PGresult* r = PQprepare(conn_, name.c_str(), sql, 0, nullptr);
    if (!r || PQresultStatus(r) != PGRES_COMMAND_OK) fail(r, std::string("prepare ") + std::string(sql).substr(0, 60));
    PQclear(r);
    it = prepared_.emplace(sql, std::move(name)).first;
  }
  auto values = p.pointers();
  PGresult* r = PQexecPrepared(conn_, it->second.c_str(), p.size(), values.data(), nullptr, nullptr, 0);
  auto status = r ? PQresultStatus(r) : PGRES_FATAL_ERROR;
  if (status != PGRES_COMMAND_OK && status != PGRES_TUPLES_OK)
    fail(r, std::string_view(sql).substr(0, 60));
  return result(r);
}

}  // namespace shearfoil::server::pg
