// The connection reactor of the HTTP server (see connections.hpp).
#include "service/connections.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/epoll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <condition_variable>
#include <cstring>
#include <deque>
#include <map>
#include <mutex>
#include <thread>
#include <vector>

namespace shearfoil::server {

namespace {

using clock_type = std::chrono::steady_clock;

clock_type::duration seconds(double s) {
  return std::chrono::duration_cast<clock_type::duration>(std::chrono::duration<double>(s));
}

// Runs each task at once on the calling thread: httplib's accept loop hands
// the socket to process_and_close_socket, which only registers it.
class inline_task_queue final : public httplib::TaskQueue {
 public:
  void enqueue(std::function<void()> fn) override { fn(); }
  void shutdown() override {}
};

// The address of a socket's peer (remote) or own end (local) as text.
void socket_address(int fd, bool remote, std::string& ip, int& port) {
  sockaddr_storage addr{};
  socklen_t len = sizeof addr;
  const int rc = remote ? ::getpeername(fd, reinterpret_cast<sockaddr*>(&addr), &len)
                        : ::getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len);
  ip.clear();
  port = 0;
  if (rc != 0) return;
  char host[INET6_ADDRSTRLEN] = "";
  if (addr.ss_family == AF_INET) {
    auto* a = reinterpret_cast<sockaddr_in*>(&addr);
    ::inet_ntop(AF_INET, &a->sin_addr, host, sizeof host);
    port = ntohs(a->sin_port);
  } else if (addr.ss_family == AF_INET6) {
    auto* a = reinterpret_cast<sockaddr_in6*>(&addr);
    ::inet_ntop(AF_INET6, &a->sin6_addr, host, sizeof host);
    port = ntohs(a->sin6_port);
  }
  ip = host;
}

// Waits until fd is readable (POLLIN) or writable (POLLOUT), at most until
// the deadline.
bool wait_for(int fd, short events, clock_type::time_point deadline) {
  for (;;) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - clock_type::now()).count();
    if (left <= 0) return false;
    pollfd p{fd, events, 0};
    const int r = ::poll(&p, 1, static_cast<int>(std::min<long long>(left, 1000)));
    if (r > 0) return true;
    if (r < 0 && errno != EINTR) return false;
  }
}

// A complete problem+json response with Connection: close, written without
// blocking (best effort: the connection is closed right after).
void send_refusal(int fd, int status, const char* title, const std::string& detail, const char* extra_headers = "") {
  std::string body = "{\"type\":\"urn:shearfoil:problem:connection\",\"title\":\"";
  body += title;
  body += "\",\"status\":" + std::to_string(status) + ",\"detail\":\"" + detail + "\"}";
  std::string text = "HTTP/1.1 " + std::to_string(status) + " " + title +
                     "\r\nContent-Type: application/problem+json\r\nConnection: close\r\n" + extra_headers +
                     "Content-Length: " + std::to_string(body.size()) + "\r\n\r\n" + body;
  (void)::send(fd, text.data(), text.size(), MSG_NOSIGNAL | MSG_DONTWAIT);
}

bool iequals_prefix(const std::string& s, std::size_t at, const char* name) {
  const std::size_t n = std::strlen(name);
  if (s.size() < at + n) return false;
  for (std::size_t i = 0; i < n; ++i)
    if (std::tolower(static_cast<unsigned char>(s[at + i])) != name[i]) return false;
  return true;
}

// The names of the empty headers of the request this handler thread serves.
thread_local std::vector<std::string> empty_headers;

// Collects the header names of in[from, head_end) whose value is empty or blank.
void collect_empty_headers(const std::string& in, std::size_t from, std::vector<std::string>& out) {
  out.clear();
  const std::size_t head_end = in.find("\r\n\r\n", from);
  if (head_end == std::string::npos) return;
  for (std::size_t at = in.find("\r\n", from); at != std::string::npos && at < head_end; at = in.find("\r\n", at + 2)) {
    const std::size_t line = at + 2;
    const std::size_t end = std::min(in.find("\r\n", line), head_end + 2);
    const std::size_t colon = in.find(':', line);
    if (colon == std::string::npos || colon >= end) continue;
    if (in.find_first_not_of(" \t", colon + 1) < end) continue;  // has a value
    std::string name = in.substr(line, colon - line);
    for (auto& ch : name) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
    out.push_back(std::move(name));
  }
}

}  // namespace

bool request_had_empty_header(std::string_view lower_case_name) {
  for (const auto& n : empty_headers)
    if (n == lower_case_name) return true;
  return false;
}

struct guarded_server::impl {
  struct connection {
    int fd = -1;
    std::uint64_t id = 0;
    std::string peer_ip, local_ip;
    int peer_port = 0, local_port = 0;
    std::string in;          // received bytes; in[offset..] not yet consumed
    std::size_t offset = 0;
    enum class phase { idle, reading, busy } state = phase::idle;
    clock_type::time_point opened, request_start, deadline;
    int served = 0;
    bool peer_closed = false;  // the client shut down its sending side
    std::size_t pending() const { return in.size() - offset; }
  };
  using connection_ptr = std::shared_ptr<connection>;

  // The Stream httplib reads one request from and writes its response to:
  // buffered bytes first, then the socket, never past the request deadline.
  class request_stream final : public httplib::Stream {
   public:
    request_stream(connection& c, const connection_limits& lim) : c_(c), lim_(lim) {}
    bool is_readable() const override { return c_.pending() > 0 || wait_for(c_.fd, POLLIN, c_.deadline); }
    bool is_writable() const override {
      return wait_for(c_.fd, POLLOUT, clock_type::now() + seconds(lim_.write_seconds));
    }
    ssize_t read(char* ptr, size_t size) override {
      if (c_.pending() > 0) {
        const std::size_t n = std::min(size, c_.pending());
        std::memcpy(ptr, c_.in.data() + c_.offset, n);
        c_.offset += n;
        return static_cast<ssize_t>(n);
      }
      for (;;) {
        const ssize_t r = ::recv(c_.fd, ptr, size, 0);
        if (r >= 0) return r;
        if (errno == EINTR) continue;
        if ((errno == EAGAIN || errno == EWOULDBLOCK) && wait_for(c_.fd, POLLIN, c_.deadline)) continue;
        return -1;
      }
    }
    ssize_t write(const char* ptr, size_t size) override {
      std::size_t done = 0;
      while (done < size) {
        const ssize_t r = ::send(c_.fd, ptr + done, size - done, MSG_NOSIGNAL);
        if (r > 0) {
          done += static_cast<std::size_t>(r);
          continue;
        }
        if (r < 0 && errno == EINTR) continue;
        if (r < 0 && (errno == EAGAIN || errno == EWOULDBLOCK) &&
            wait_for(c_.fd, POLLOUT, clock_type::now() + seconds(lim_.write_seconds)))
          continue;
        return -1;
      }
      return static_cast<ssize_t>(size);
    }
    void get_remote_ip_and_port(std::string& ip, int& port) const override {
      ip = c_.peer_ip;
      port = c_.peer_port;
    }
    void get_local_ip_and_port(std::string& ip, int& port) const override {
      ip = c_.local_ip;
      port = c_.local_port;
    }
    socket_t socket() const override { return c_.fd; }

   private:
    connection& c_;
    const connection_limits& lim_;
  };

  impl(guarded_server& owner, connection_limits lim) : owner_(owner), lim_(lim) {
    lim_.threads = std::max(lim_.threads, 1);
    lim_.max_per_client = std::max(lim_.max_per_client, 1);
    lim_.max_connections = std::max(lim_.max_connections, lim_.max_per_client);
    epoll_fd_ = ::epoll_create1(EPOLL_CLOEXEC);
    reactor_ = std::thread([this] { run_reactor(); });
    for (int i = 0; i < lim_.threads; ++i) handlers_.emplace_back([this] { run_handler(); });
  }

  // ---- called with mutex_ held ----

  void close_connection(const connection_ptr& c) {
    if (c->state != connection::phase::busy) ::epoll_ctl(epoll_fd_, EPOLL_CTL_DEL, c->fd, nullptr);
    ::close(c->fd);
    if (auto it = per_client_.find(c->peer_ip); it != per_client_.end() && --it->second <= 0) per_client_.erase(it);
    connections_.erase(c->id);
  }

  // The connection to close for a newcomer: the oldest one without a request
  // being handled (idle before reading), of this client or of anyone.
  connection_ptr eviction_candidate(const std::string* ip) {
    connection_ptr best;
    auto rank = [](const connection& c) {
      return c.state == connection::phase::idle ? std::make_pair(0, c.opened) : std::make_pair(1, c.request_start);
    };
    for (auto& [id, c] : connections_) {
      if (c->state == connection::phase::busy || (ip && c->peer_ip != *ip)) continue;
      if (!best || rank(*c) < rank(*best)) best = c;
    }
    return best;
  }

  void admit(int fd) {
    std::lock_guard lock(mutex_);
    if (stopping_) {
      ::close(fd);
      return;
    }
    ++counts_.accepted;
    auto c = std::make_shared<connection>();
    c->fd = fd;
    socket_address(fd, true, c->peer_ip, c->peer_port);
    socket_address(fd, false, c->local_ip, c->local_port);
    while (per_client_[c->peer_ip] >= lim_.max_per_client || static_cast<int>(connections_.size()) >= lim_.max_connections) {
      const bool client_full = per_client_[c->peer_ip] >= lim_.max_per_client;
      connection_ptr victim = eviction_candidate(client_full ? &c->peer_ip : nullptr);
      if (!victim) {
        ++counts_.refused;
        send_refusal(fd, 503, "Service Unavailable",
                     client_full ? "too many connections from this address are busy"
                                 : "too many connections are busy",
                     "Retry-After: 1\r\n");
        ::close(fd);
        if (per_client_[c->peer_ip] == 0) per_client_.erase(c->peer_ip);
        return;
      }
      ++counts_.evicted;
      close_connection(victim);
    }
    ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL, 0) | O_NONBLOCK);
    int yes = 1;
    ::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &yes, sizeof yes);
    c->id = next_id_++;
    c->opened = clock_type::now();
    c->deadline = c->opened + seconds(lim_.request_seconds);
    epoll_event ev{};
    ev.events = EPOLLIN | EPOLLRDHUP;
    ev.data.u64 = c->id;
    if (::epoll_ctl(epoll_fd_, EPOLL_CTL_ADD, fd, &ev) != 0) {
      ::close(fd);
      return;
    }
    ++per_client_[c->peer_ip];
    connections_[c->id] = std::move(c);
  }

  void begin_request(connection& c) {
    c.state = connection::phase::reading;
    c.request_start = clock_type::now();
    c.deadline = c.request_start + seconds(lim_.request_seconds);
  }

  void on_readable(const connection_ptr& c) {
    char buf[16384];
    const std::size_t cap = lim_.max_head + lim_.buffered_body + sizeof buf;
    for (;;) {
      if (c->pending() >= cap) break;
      const ssize_t r = ::recv(c->fd, buf, std::min(sizeof buf, cap - c->pending()), 0);
      if (r > 0) {
        if (c->state == connection::phase::idle) begin_request(*c);
        c->in.append(buf, static_cast<std::size_t>(r));
        continue;
      }
      if (r == 0) {
        c->peer_closed = true;
        break;
      }
      if (errno == EINTR) continue;
      if (errno != EAGAIN && errno != EWOULDBLOCK) c->peer_closed = true;
      break;
    }
    if (!evaluate(c) && c->peer_closed) close_connection(c);
  }

  // Hands the connection to a handler thread when its request has arrived
  // (true), answers 431 to an oversized head; false while it waits for more.
  bool evaluate(const connection_ptr& c) {
    if (c->pending() == 0) return false;
    const std::string& s = c->in;
    std::size_t head_end = s.find("\r\n\r\n", c->offset);
    if (head_end == std::string::npos) {
      if (c->pending() > lim_.max_head) {
        send_refusal(c->fd, 431, "Request Header Fields Too Large",
                     "the request line and headers exceed " + std::to_string(lim_.max_head) + " bytes");
        close_connection(c);
        return true;
      }
      return false;
    }
    const std::size_t head_len = head_end + 4 - c->offset;
    if (head_len > lim_.max_head) {
      send_refusal(c->fd, 431, "Request Header Fields Too Large",
                   "the request line and headers exceed " + std::to_string(lim_.max_head) + " bytes");
      close_connection(c);
      return true;
    }
    // The headers that say how much body follows.
    std::size_t content_length = 0;
    bool has_length = false, streamed = false;
    for (std::size_t at = s.find("\r\n", c->offset); at != std::string::npos && at < head_end; at = s.find("\r\n", at + 2)) {
      const std::size_t line = at + 2;
      if (iequals_prefix(s, line, "content-length:")) {
        std::size_t p = line + 15;
        while (p < head_end && (s[p] == ' ' || s[p] == '\t')) ++p;
        std::size_t v = 0;
        bool digits = false;
        while (p < head_end && s[p] >= '0' && s[p] <= '9' && v < (std::size_t(1) << 40)) {
          v = v * 10 + static_cast<std::size_t>(s[p++] - '0');
          digits = true;
        }
        has_length = digits;
        content_length = v;
      } else if (iequals_prefix(s, line, "transfer-encoding:") || iequals_prefix(s, line, "expect:")) {
        streamed = true;  // chunked body, or the client waits for 100 Continue
      }
    }
    std::size_t need = head_len;
    if (has_length && !streamed && content_length <= lim_.buffered_body) need += content_length;
    if (c->pending() < need && !c->peer_closed && c->pending() < lim_.max_head + lim_.buffered_body) return false;
    c->state = connection::phase::busy;
    ::epoll_ctl(epoll_fd_, EPOLL_CTL_DEL, c->fd, nullptr);
    ++handling_;
    ready_.push_back(c);
    ready_cv_.notify_one();
    return true;
  }

  // ---- threads ----

  void run_reactor() {
    std::vector<epoll_event> events(128);
    for (;;) {
      const int n = ::epoll_wait(epoll_fd_, events.data(), static_cast<int>(events.size()), 50);
      std::lock_guard lock(mutex_);
      if (stopping_) return;
      for (int i = 0; i < n; ++i) {
        auto it = connections_.find(events[i].data.u64);
        if (it == connections_.end() || it->second->state == connection::phase::busy) continue;
        connection_ptr c = it->second;
        on_readable(c);
      }
      // Deadlines: a request that did not arrive in time gets 408; an idle
      // connection is closed silently.
      const auto now = clock_type::now();
      std::vector<connection_ptr> expired;
      for (auto& [id, c] : connections_)
        if (c->state != connection::phase::busy && c->deadline <= now) expired.push_back(c);
      for (auto& c : expired) {
        if (c->state == connection::phase::reading && c->pending() > 0) {
          ++counts_.timed_out;
          send_refusal(c->fd, 408, "Request Timeout",
                       "the request did not arrive within " + std::to_string(lim_.request_seconds) + " s");
        }
        close_connection(c);
      }
    }
  }

  void run_handler() {
    for (;;) {
      connection_ptr c;
      {
        std::unique_lock lock(mutex_);
        ready_cv_.wait(lock, [&] { return handlers_stop_ || !ready_.empty(); });
        if (ready_.empty()) return;
        c = std::move(ready_.front());
        ready_.pop_front();
      }
      const bool close_after = c->peer_closed || c->served + 1 >= lim_.max_requests_per_connection || stopping_;
      bool closed_by_request = false;
      bool ok = false;
      collect_empty_headers(c->in, c->offset, empty_headers);
      try {
        request_stream stream(*c, lim_);
        ok = owner_.handle_one(stream, close_after, closed_by_request);
      } catch (...) {
        ok = false;  // httplib's own handler catches route exceptions; this is a write failure at worst
      }
      ++c->served;
      std::lock_guard lock(mutex_);
      --handling_;
      idle_cv_.notify_all();
      // Nearly every handler thread busy: keep no idle connection open.
      const bool crowded = handling_ + static_cast<int>(ready_.size()) >= lim_.threads - std::max(1, lim_.threads / 8);
      c->in.erase(0, c->offset);
      c->offset = 0;
      if (!ok || closed_by_request || close_after || stopping_ || (crowded && c->pending() == 0)) {
        close_connection(c);
        continue;
      }
      c->state = connection::phase::idle;
      c->deadline = clock_type::now() + seconds(lim_.keep_alive_seconds);
      if (c->pending() > 0) begin_request(*c);  // a pipelined request
      epoll_event ev{};
      ev.events = EPOLLIN | EPOLLRDHUP;
      ev.data.u64 = c->id;
      if (::epoll_ctl(epoll_fd_, EPOLL_CTL_ADD, c->fd, &ev) != 0) {
        c->state = connection::phase::busy;  // not in epoll: close without EPOLL_CTL_DEL
        close_connection(c);
        continue;
      }
      evaluate(c);
    }
  }

  void close_all() {
    {
      std::unique_lock lock(mutex_);
      if (closed_) return;
      closed_ = true;
      stopping_ = true;
      std::vector<connection_ptr> open;
      for (auto& [id, c] : connections_)
        if (c->state != connection::phase::busy) open.push_back(c);
      for (auto& c : open) close_connection(c);
      idle_cv_.wait(lock, [&] { return handling_ == 0; });
      handlers_stop_ = true;
    }
    ready_cv_.notify_all();
    if (reactor_.joinable()) reactor_.join();
    for (auto& t : handlers_)
      if (t.joinable()) t.join();
    std::lock_guard lock(mutex_);
    for (auto& [id, c] : connections_) ::close(c->fd);
    connections_.clear();
    if (epoll_fd_ >= 0) ::close(epoll_fd_);
    epoll_fd_ = -1;
  }

  guarded_server& owner_;
  connection_limits lim_;
  int epoll_fd_ = -1;
  mutable std::mutex mutex_;
  std::condition_variable ready_cv_, idle_cv_;
  std::map<std::uint64_t, connection_ptr> connections_;
  std::map<std::string, int> per_client_;
  std::deque<connection_ptr> ready_;
  std::uint64_t next_id_ = 1;
  bool stopping_ = false, handlers_stop_ = false, closed_ = false;
  int handling_ = 0;
  connection_counts counts_;
  std::thread reactor_;
  std::vector<std::thread> handlers_;
};

guarded_server::guarded_server(connection_limits limits) {
  new_task_queue = [] { return new inline_task_queue; };
  // httplib's default options add SO_REUSEPORT, with which a second server
  // binds the same port and takes half of the connections.
  set_socket_options([](socket_t sock) {
    int yes = 1;
    ::setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
  });
  p_ = std::make_unique<impl>(*this, limits);
}

guarded_server::~guarded_server() {
  stop();
  close_connections();
}

void guarded_server::close_connections() { p_->close_all(); }

connection_counts guarded_server::counts() const {
  std::lock_guard lock(p_->mutex_);
  connection_counts c = p_->counts_;
  c.open = static_cast<std::int64_t>(p_->connections_.size());
  c.handling = p_->handling_;
  return c;
}

bool guarded_server::process_and_close_socket(socket_t sock) {
  p_->admit(sock);
  return true;
}

bool guarded_server::handle_one(httplib::Stream& stream, bool close_connection, bool& connection_closed) {
  return process_request(stream, close_connection, connection_closed, nullptr);
}

std::string bind_failure_reason(const std::string& host, int port) {
  addrinfo hints{};
  hints.ai_socktype = SOCK_STREAM;
  hints.ai_flags = AI_PASSIVE | AI_NUMERICSERV;
  addrinfo* found = nullptr;
  const std::string service = std::to_string(port);
  if (int rc = ::getaddrinfo(host.c_str(), service.c_str(), &hints, &found); rc != 0)
    return std::string("cannot resolve the address: ") + ::gai_strerror(rc);
  std::string reason;
  for (addrinfo* a = found; a; a = a->ai_next) {
    const int fd = ::socket(a->ai_family, a->ai_socktype | SOCK_CLOEXEC, a->ai_protocol);
    if (fd < 0) {
      reason = std::strerror(errno);
      continue;
    }
    int yes = 1;
    ::setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
    const bool bound = ::bind(fd, a->ai_addr, a->ai_addrlen) == 0;
    if (!bound) reason = std::strerror(errno);
    ::close(fd);
    if (bound) {
      reason.clear();
      break;
    }
  }
  ::freeaddrinfo(found);
  return reason;
}

}  // namespace shearfoil::server
