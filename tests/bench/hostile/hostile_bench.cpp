// Hostile-client benchmark: the real service in-process on 127.0.0.1 (64
// handler threads, the defaults of `shearfoil serve`), and for each attack of
// tests/service/hostile_* the time /healthz takes to answer on a fresh
// connection (median and worst of 21 probes) while the attack lasts, with the
// process's RSS, and the RSS during 64 concurrent reads of an 8 MB wind field.
// Bounded: at most 320 sockets and a few seconds per attack.
// Not a test: it prints a table.
//
// usage: shearfoil_hostile_bench
#include <malloc.h>

#include <cmath>
#include <cstdio>
#include <fstream>

#include "service/hostile_support.hpp"

namespace sf = shearfoil::server;
namespace t = shearfoil::server::testing;

namespace {

long rss_kib() {
  std::ifstream in("/proc/self/status");
  std::string key;
  while (in >> key) {
    if (key == "VmRSS:") {
      long v = 0;
      in >> v;
      return v;
    }
    in.ignore(1 << 12, '\n');
  }
  return 0;
}

void report(const char* attack, int port) {
  std::vector<double> v;
  for (int i = 0; i < 21; ++i) {
    v.push_back(t::probe_healthz(port));
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  std::sort(v.begin(), v.end());
  std::printf("%-44s %10.2f %10.2f %10ld\n", attack, v[v.size() / 2] * 1e3, v.back() * 1e3, rss_kib() / 1024);
}

}  // namespace

int main() {
  t::quiet_logs();
  std::printf("%-44s %10s %10s %10s\n", "attack", "p50 ms", "max ms", "RSS MiB");
  auto defaults = [](sf::service_config& c) {
    c.http_threads = 64;
    c.workers = 0;
  };
  {
    t::test_server s(defaults);
    report("none", s.port());
  }
  {
    t::test_server s(defaults);
    t::slowloris attack(s.port(), 64, std::chrono::milliseconds(250));
    report("64 slowloris (1 byte / 250 ms)", s.port());
  }
  {
    t::test_server s([&](sf::service_config& c) { defaults(c); c.max_client_connections = 320; });
    std::vector<t::raw_socket> idle;
    for (int i = 0; i < 256; ++i) idle.emplace_back(s.port());
    report("256 idle sockets", s.port());
  }
  {
    t::test_server s(defaults);
    std::atomic<bool> stop{false};
    std::vector<std::thread> pollers;
    for (int i = 0; i < 64; ++i)
      pollers.emplace_back([&, port = s.port()] {
        httplib::Client c("127.0.0.1", port);
        c.set_keep_alive(true);
        while (!stop) {
          c.Get("/healthz");
          for (int k = 0; k < 180 && !stop; ++k) std::this_thread::sleep_for(std::chrono::milliseconds(10));
        }
      });
    report("64 keep-alive pollers (every 1.8 s)", s.port());
    stop = true;
    for (auto& p : pollers) p.join();
  }
  {
    t::test_server s(defaults);
    auto c = s.client();
    auto r = t::post_json(c, "/v1/jobs", t::uniform_case());
    const std::string id = t::body_json(r).value("id", "");
    std::vector<std::thread> polls;
    for (int i = 0; i < 64; ++i)
      polls.emplace_back([&, port = s.port()] {
        httplib::Client k("127.0.0.1", port);
        k.set_read_timeout(10);
        k.Get(("/v1/jobs/" + id + "?wait=3").c_str());
      });
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    report("64 long-polls (?wait=3, job queued)", s.port());
    for (auto& p : polls) p.join();
  }
  {
    // 64 concurrent GETs of an 8 MB stored wind field (bodies discarded by
    // the clients, so the RSS is the server's); the RSS column is the largest
    // VmRSS sampled every 10 ms while the reads ran.
    t::test_server s([&](sf::service_config& c) { defaults(c); c.max_client_connections = 128; });
    auto c = s.client();
    const int nx = 500, nz = 430;
    nlohmann::json u = nlohmann::json::array(), w = nlohmann::json::array();
    for (int j = 0; j < nz; ++j)
      for (int i = 0; i < nx; ++i) {
        u.push_back(10.0 + 3.0 * std::sin(0.013 * i + 0.7) * std::exp(-0.002 * j) + 1e-9 * (i * 7 + j));
        w.push_back(-1.5 * std::cos(0.011 * j + 0.3 * i) / (1.0 + 0.001 * i));
      }
    nlohmann::json f = {{"name", "bench"}, {"units", {{"length", "m"}, {"speed", "m/s"}}}, {"x0", -10000.0},
                        {"z0", 0.0}, {"dx", 20000.0 / (nx - 1)}, {"dz", 2000.0 / (nz - 1)}, {"nx", nx}, {"nz", nz},
                        {"u", u}, {"w", w}};
    auto r = t::post_json(c, "/v1/windfields", f);
    const std::string path = "/v1/windfields/" + t::body_json(r).value("id", "");
    f = nlohmann::json();
    u = w = nlohmann::json();
    malloc_trim(0);
    const long before = rss_kib();
    std::atomic<bool> reading{true};
    std::atomic<long> peak{before};
    std::thread sampler([&] {
      while (reading) {
        peak = std::max(peak.load(), rss_kib());
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
      }
    });
    std::vector<std::thread> readers;
    for (int i = 0; i < 64; ++i)
      readers.emplace_back([&, port = s.port()] {
        httplib::Client k("127.0.0.1", port);
        k.set_read_timeout(60);
        k.Get(path.c_str(), [](const char*, std::size_t) {
          std::this_thread::sleep_for(std::chrono::microseconds(200));
          return true;
        });
      });
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    report("64 GETs of an 8.1 MB wind field", s.port());
    for (auto& t : readers) t.join();
    reading = false;
    sampler.join();
    std::printf("%-44s %10s %10s %10ld   (RSS before the reads: %ld MiB)\n", "  peak RSS during the 64 GETs", "", "",
                peak.load() / 1024, before / 1024);
  }
  return 0;
}
