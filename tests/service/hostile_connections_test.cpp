// Hostile clients against the connection layer of the real server on
// 127.0.0.1: slowloris, idle floods, keep-alive pollers, long-polls, the
// whole-request deadline, the per-client cap, and a second server on a taken
// port. Each attack is bounded (at most 320 sockets, a few seconds) and the
// health endpoints must answer within 100 ms (median of several probes)
// while it lasts.
#include <sys/wait.h>

#include "service/hostile_support.hpp"

namespace shearfoil::server::testing {
namespace {

constexpr double max_probe_seconds = 0.100;  // the acceptance limit for /healthz, /readyz, /metrics

void expect_health_answers_fast(int port, const std::string& during) {
  for (const char* path : {"/healthz", "/readyz", "/metrics"}) {
    const double t = median_probe(port, 5, path);
    EXPECT_LT(t, max_probe_seconds) << path << " during " << during << ": median " << t << " s";
  }
}

TEST(HostileConnections, SlowlorisHoldsNoThreadAndGets408AtTheRequestDeadline) {
  test_server s([](service_config& c) {
    c.http_threads = 16;
    c.request_timeout_seconds = 2.0;
    c.max_client_connections = 128;
  });
  // 64 connections each adding one header byte every 250 ms: more than the
  // 16 handler threads, and no request ever completes.
  slowloris attack(s.port(), 64, std::chrono::milliseconds(250));
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  expect_health_answers_fast(s.port(), "64 slowloris connections");
  // The first one is answered 408 and closed once its request is 2 s old.
  std::string got = attack.sockets().front().read_all(std::chrono::milliseconds(3500));
  attack.stop();
  EXPECT_NE(got.find("HTTP/1.1 408"), std::string::npos) << got;
  EXPECT_NE(got.find("application/problem+json"), std::string::npos) << got;
  EXPECT_GE(s.app().connections().timed_out, 1);
}

TEST(HostileConnections, IdleFloodOf256AndKeepAlivePollersDoNotDelayNewClients) {
  test_server s([](service_config& c) {
    c.http_threads = 16;
    c.max_client_connections = 320;
    c.max_connections = 512;
  });
  std::vector<raw_socket> idle;
  for (int i = 0; i < 256; ++i) idle.emplace_back(s.port());
  for (auto& k : idle) ASSERT_TRUE(k.ok());
  // 32 keep-alive clients polling every 0.5 s besides.
  std::atomic<bool> stop{false};
  std::vector<std::thread> pollers;
  for (int i = 0; i < 32; ++i)
    pollers.emplace_back([&, port = s.port()] {
      httplib::Client c("127.0.0.1", port);
      c.set_keep_alive(true);
      c.set_read_timeout(5);
      while (!stop) {
        c.Get("/healthz");
        for (int t = 0; t < 50 && !stop; ++t) std::this_thread::sleep_for(std::chrono::milliseconds(10));
      }
    });
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  expect_health_answers_fast(s.port(), "256 idle sockets and 32 keep-alive pollers");
  stop = true;
  for (auto& t : pollers) t.join();
  EXPECT_GE(s.app().connections().accepted, 256 + 32);
}

TEST(HostileConnections, SixtyFourLongPollsLeaveHandlerThreadsFree) {
  test_server s([](service_config& c) {
    c.workers = 0;  // the job stays queued: every wait runs to its end
    c.http_threads = 16;
  });
  auto c = s.client();
  const std::string id = submit(c, uniform_case());
  ASSERT_FALSE(id.empty());
  std::atomic<int> answered_at_once{0};
  std::vector<std::thread> polls;
  for (int i = 0; i < 64; ++i)
    polls.emplace_back([&, port = s.port()] {
      httplib::Client k("127.0.0.1", port);
      k.set_read_timeout(10);
      const auto t0 = std::chrono::steady_clock::now();
      auto r = k.Get(("/v1/jobs/" + id + "?wait=4").c_str());
      if (r && r->status == 200 && std::chrono::steady_clock::now() - t0 < std::chrono::seconds(1)) {
        EXPECT_EQ(body_json(r)["status"], "queued");
        ++answered_at_once;
      }
    });
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  expect_health_answers_fast(s.port(), "64 long-polls");
  for (auto& t : polls) t.join();
  // A quarter of the handler threads (4 of 16) may wait; the rest answer at once.
  EXPECT_GE(answered_at_once.load(), 64 - 4);
}

TEST(HostileConnections, AtThePerClientCapANewConnectionClosesTheOldestIdleOne) {
  test_server s([](service_config& c) { c.max_client_connections = 8; });
  std::vector<raw_socket> idle;
  for (int i = 0; i < 8; ++i) {
    idle.emplace_back(s.port());
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  EXPECT_LT(probe_healthz(s.port()), 1.0) << "the ninth connection is served";
  EXPECT_TRUE(idle.front().closed_by_peer(std::chrono::milliseconds(1000))) << "the oldest idle one was closed";
  EXPECT_FALSE(idle.back().closed_by_peer(std::chrono::milliseconds(50))) << "the newest idle one stays";
  EXPECT_GE(s.app().connections().evicted, 1);
}

TEST(HostileConnections, PipelinedAndSplitRequestsAreAnswered) {
  test_server s;
  raw_socket k(s.port());
  // Two requests in one write, the second split across two writes.
  ASSERT_TRUE(k.send_text("GET /healthz HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\nGET /healthz HTTP/1.1\r\nHo"));
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  ASSERT_TRUE(k.send_text("st: 127.0.0.1\r\nConnection: close\r\n\r\n"));
  const std::string got = k.read_all(std::chrono::milliseconds(3000));
  std::size_t n = 0;
  for (std::size_t at = got.find("HTTP/1.1 200"); at != std::string::npos; at = got.find("HTTP/1.1 200", at + 1)) ++n;
  EXPECT_EQ(n, 2u) << got;
}

TEST(HostileConnections, AnOversizedRequestHeadGets431) {
  test_server s;
  raw_socket k(s.port());
  ASSERT_TRUE(k.send_text("GET /healthz HTTP/1.1\r\nX-Big: " + std::string(70 * 1024, 'a')));
  const std::string got = k.read_all(std::chrono::milliseconds(3000));
  EXPECT_NE(got.find("HTTP/1.1 431"), std::string::npos) << got.substr(0, 200);
}

// Runs `shearfoil serve ARGS`; returns its exit status and stderr, or -1 when
// it was still running after `timeout` (then it is killed).
std::pair<int, std::string> run_serve(const std::vector<std::string>& extra, const std::string& err_path,
                                      std::chrono::milliseconds timeout) {
  std::vector<std::string> args = {SHEARFOIL_EXE, "serve"};
  args.insert(args.end(), extra.begin(), extra.end());
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  const int err_fd = ::open(err_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  const pid_t pid = fork();
  if (pid == 0) {
    if (err_fd >= 0) dup2(err_fd, 2);
    execv(argv[0], argv.data());
    _exit(127);
  }
  if (err_fd >= 0) ::close(err_fd);
  int code = -1;
  const auto give_up = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < give_up) {
    int status = 0;
    if (waitpid(pid, &status, WNOHANG) == pid) {
      code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  if (code == -1) {
    ::kill(pid, SIGKILL);
    waitpid(pid, nullptr, 0);
  }
  std::ifstream in(err_path);
  std::stringstream ss;
  ss << in.rdbuf();
  return {code, ss.str()};
}

TEST(HostileConnections, ASecondServerOnATakenPortExitsWithOneClearLine) {
  test_server first;
  temp_dir d;
  const std::string port = std::to_string(first.port());
  auto [code, err] = run_serve({"--port", port, "--db", d.file("other.db")}, d.file("err.txt"),
                               std::chrono::seconds(15));
  EXPECT_EQ(code, 1) << err;
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
  EXPECT_NE(err.find("cannot listen on 127.0.0.1:" + port + ": Address already in use"), std::string::npos) << err;
  // Every request still reaches the first server.
  auto c = first.client();
  for (int i = 0; i < 20; ++i) {
    auto r = c.Get("/healthz");
    ASSERT_TRUE(r);
    EXPECT_EQ(r->status, 200);
  }
  // The server stopped before opening its store: the file its lock created is empty.
  ASSERT_TRUE(fs::exists(d.file("other.db")));
  EXPECT_EQ(fs::file_size(d.file("other.db")), 0u);
}

}  // namespace
}  // namespace shearfoil::server::testing
