// Helpers of the hostile-client suites: raw sockets to 127.0.0.1 (for
// slowloris, idle floods and hand-written requests) and the /healthz probe
// whose median answer time the suites assert. Every attack is bounded in
// connections and time and stops by itself.
#pragma once

#include <arpa/inet.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <string>
#include <thread>
#include <vector>

#include "service/service_test_support.hpp"

namespace shearfoil::server::testing {

// A raw TCP connection to 127.0.0.1:port (closed when destroyed).
class raw_socket {
 public:
  explicit raw_socket(int port) {
    fd_ = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(static_cast<std::uint16_t>(port));
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (::connect(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
      ::close(fd_);
      fd_ = -1;
    }
    int yes = 1;
    if (fd_ >= 0) ::setsockopt(fd_, IPPROTO_TCP, TCP_NODELAY, &yes, sizeof yes);
  }
  ~raw_socket() {
    if (fd_ >= 0) ::close(fd_);
  }
  raw_socket(raw_socket&& o) noexcept : fd_(o.fd_) { o.fd_ = -1; }
  raw_socket(const raw_socket&) = delete;
  raw_socket& operator=(const raw_socket&) = delete;
  bool ok() const { return fd_ >= 0; }
  bool send_text(const std::string& s) {
    return fd_ >= 0 && ::send(fd_, s.data(), s.size(), MSG_NOSIGNAL) == static_cast<ssize_t>(s.size());
  }
  // Reads until the peer closes or `timeout` passes; returns what came.
  std::string read_all(std::chrono::milliseconds timeout) {
    std::string out;
    const auto end = std::chrono::steady_clock::now() + timeout;
    char buf[4096];
    while (fd_ >= 0) {
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(end - std::chrono::steady_clock::now());
      if (left.count() <= 0) break;
      pollfd p{fd_, POLLIN, 0};
      if (::poll(&p, 1, static_cast<int>(left.count())) <= 0) break;
      const ssize_t n = ::recv(fd_, buf, sizeof buf, 0);
      if (n <= 0) break;
      out.append(buf, static_cast<std::size_t>(n));
    }
    return out;
  }
  // True when the server has closed the connection (recv gives 0 or an error).
  bool closed_by_peer(std::chrono::milliseconds timeout) {
    pollfd p{fd_, POLLIN, 0};
    if (::poll(&p, 1, static_cast<int>(timeout.count())) <= 0) return false;
    char c;
    return ::recv(fd_, &c, 1, MSG_PEEK | MSG_DONTWAIT) <= 0;
  }

 private:
  int fd_ = -1;
};

// One GET /healthz on a fresh connection: seconds until the answer, or a
// large number when none came within 5 s.
inline double probe_healthz(int port) {
  const auto t0 = std::chrono::steady_clock::now();
  httplib::Client c("127.0.0.1", port);
  c.set_connection_timeout(5);
  c.set_read_timeout(5);
  auto r = c.Get("/healthz");
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r && r->status == 200 ? s : 99.0;
}

// The median of `count` probes of path, spaced 20 ms apart.
inline double median_probe(int port, int count = 7, const std::string& path = "/healthz") {
  std::vector<double> t;
  for (int i = 0; i < count; ++i) {
    if (path == "/healthz") {
      t.push_back(probe_healthz(port));
    } else {
      const auto t0 = std::chrono::steady_clock::now();
      httplib::Client c("127.0.0.1", port);
      c.set_connection_timeout(5);
      c.set_read_timeout(5);
      auto r = c.Get(path.c_str());
      const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      t.push_back(r && (r->status == 200 || r->status == 503) ? s : 99.0);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  std::sort(t.begin(), t.end());
  return t[t.size() / 2];
}

// `count` connections that each send a request head one byte at a time,
// one byte per `interval`, until stop() (the slowloris attack).
class slowloris {
 public:
  slowloris(int port, int count, std::chrono::milliseconds interval) {
    for (int i = 0; i < count; ++i) socks_.emplace_back(port);
    thread_ = std::thread([this, interval] {
      const std::string head = "GET /healthz HTTP/1.1\r\nHost: 127.0.0.1\r\nX-Slow: ";
      std::size_t at = 0;
      while (!stop_) {
        for (auto& s : socks_) s.send_text(std::string(1, at < head.size() ? head[at] : 'a'));
        ++at;
        for (auto t = std::chrono::milliseconds(0); t < interval && !stop_; t += std::chrono::milliseconds(10))
          std::this_thread::sleep_for(std::chrono::milliseconds(10));
      }
    });
  }
  ~slowloris() { stop(); }
  void stop() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
  }
  std::vector<raw_socket>& sockets() { return socks_; }

 private:
  std::vector<raw_socket> socks_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace shearfoil::server::testing
