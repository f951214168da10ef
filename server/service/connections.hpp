// Connection handling of the HTTP server: an epoll reactor in front of
// cpp-httplib's request parser and router, so that sockets which are idle or
// slow do not hold a handler thread.
//
// cpp-httplib 0.11 gives every accepted socket a pool thread for its whole
// life (keep-alive waits included) and reads a request with a per-recv timeout
// only: 64 connections trickling one header byte each 2.5 s, or 64 idle
// keep-alive clients, held all 64 threads and nobody else was answered. Here
// httplib still accepts the socket and parses, routes and answers each
// request (Server::process_request), but in between the socket belongs to one
// reactor thread:
//   - a new or idle connection waits in epoll, costing no thread;
//   - its bytes are read into a buffer until the request head and a body of
//     up to buffered_body bytes have arrived (larger bodies, chunked bodies and
//     Expect: 100-continue are handed over after the head and read by the
//     handler thread); only then is a handler thread taken;
//   - a whole request must arrive within request_seconds of its first byte, or
//     the connection gets 408 and is closed (slowloris);
//   - an idle keep-alive connection is closed after keep_alive_seconds, and at
//     once after its response when the handler threads are nearly all busy;
//   - at most max_per_client connections per client address and
//     max_connections in all: at the cap, a new connection closes the oldest
//     connection of that client (or of anyone) that has no request being
//     handled, and is refused with 503 only when none can be closed.
// The listening socket is bound without SO_REUSEPORT, so a second server on
// the same port fails to start instead of sharing its connections.
#pragma once

#include <httplib.h>

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace shearfoil::server {

struct connection_limits {
  int threads = 64;                       // handler threads (requests handled at once)
  double request_seconds = 20.0;          // a whole request (head and body) must arrive within
  double keep_alive_seconds = 2.0;        // an idle keep-alive connection is closed after
  double write_seconds = 5.0;             // a response write that makes no progress for this long fails
  int max_per_client = 64;                // open connections per client address
  int max_connections = 512;              // open connections in all
  std::size_t buffered_body = 1u << 20;   // bodies up to this size arrive before a thread is taken
  std::size_t max_head = 64u << 10;       // request line and headers (431 beyond)
  int max_requests_per_connection = 1000;
};

struct connection_counts {
  std::int64_t open = 0;        // connections now open
  std::int64_t handling = 0;    // requests being handled now
  std::int64_t accepted = 0;    // connections accepted since start
  std::int64_t evicted = 0;     // closed to make room for a new connection
  std::int64_t refused = 0;     // refused with 503 (every connection busy)
  std::int64_t timed_out = 0;   // closed with 408 (request not complete in time)
};

// An httplib::Server whose connections are handled as described above. Use
// it like httplib::Server (routes, bind, listen_after_bind, stop); call
// close_connections() after stop() returns.
class guarded_server : public httplib::Server {
 public:
  explicit guarded_server(connection_limits limits);
  ~guarded_server() override;
  guarded_server(const guarded_server&) = delete;
  guarded_server& operator=(const guarded_server&) = delete;

  // Waits for the requests being handled, closes every connection and joins
  // the reactor and handler threads. Safe to call twice.
  void close_connections();
  connection_counts counts() const;
  // The bound listening socket (-1 before bind and after stop).
  int listening_socket() const { return svr_sock_; }

 private:
  struct impl;
  // httplib calls this (virtually) from its accept loop for each socket; the
  // socket is handed to the reactor and the call returns at once.
  bool process_and_close_socket(socket_t sock) override;
  // Runs httplib's parser and router on one request of a connection.
  bool handle_one(httplib::Stream& stream, bool close_connection, bool& connection_closed);
  std::unique_ptr<impl> p_;
};

// The header names (lower case) of the request being handled on the calling
// handler thread whose value was empty: cpp-httplib drops such headers, so
// without this "Idempotency-Key:" would look like no key at all.
bool request_had_empty_header(std::string_view lower_case_name);

// Binds nothing: tells why binding host:port would fail right now ("address
// already in use"), for the one-line start-up error; empty when it would not.
std::string bind_failure_reason(const std::string& host, int port);

}  // namespace shearfoil::server
