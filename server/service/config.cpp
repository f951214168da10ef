// Flag and environment parsing for `shearfoil serve` (see config.hpp).
#include "service/config.hpp"

#include <charconv>
#include <cmath>
#include <string_view>

namespace shearfoil::server {

namespace {

struct option_spec {
  const char* flag;
  const char* env;
};

bool parse_int(std::string_view text, long long& out) {
  auto [p, ec] = std::from_chars(text.data(), text.data() + text.size(), out);
  return ec == std::errc() && p == text.data() + text.size() && !text.empty();
}

bool parse_double(const std::string& text, double& out) {
  try {
    std::size_t used = 0;
    out = std::stod(text, &used);
    return used == text.size() && std::isfinite(out);
  } catch (...) {
    return false;
  }
}

}  // namespace

std::string config_usage() {
  return "usage: shearfoil serve [options]\n"
         "  --port N          listen port (SHEARFOIL_PORT, default 8080; 0 = any free port)\n"
         "  --bind ADDR       listen address (SHEARFOIL_BIND, default 127.0.0.1)\n"
         "  --db PATH         SQLite database file (SHEARFOIL_DB, default ./shearfoil.db)\n"
         "  --workers N       solver threads, 1 or 2 (SHEARFOIL_WORKERS, default 2)\n"
         "  --max-body BYTES  largest request body (SHEARFOIL_MAX_BODY, default 1048576)\n"
         "  --api-token T     require 'Authorization: Bearer T' on POST and DELETE\n"
         "                    (SHEARFOIL_API_TOKEN, default none)\n"
         "  --grace SECONDS   on SIGTERM/SIGINT, how long running jobs may finish\n"
         "                    (SHEARFOIL_GRACE, default 8)\n"
         "  --http-threads N  HTTP connections served at once (SHEARFOIL_HTTP_THREADS, default 64)\n"
         "  log level from SPDLOG_LEVEL (default info); logs are JSON lines on stderr\n";
}

config_result parse_config(int argc, const char* const* argv,
                           const std::function<const char*(const char*)>& getenv) {
  static const option_spec specs[] = {
      {"--port", "SHEARFOIL_PORT"},       {"--bind", "SHEARFOIL_BIND"},
      {"--db", "SHEARFOIL_DB"},           {"--workers", "SHEARFOIL_WORKERS"},
      {"--max-body", "SHEARFOIL_MAX_BODY"}, {"--api-token", "SHEARFOIL_API_TOKEN"},
      {"--grace", "SHEARFOIL_GRACE"},     {"--http-threads", "SHEARFOIL_HTTP_THREADS"},
  };
  config_result out;
  service_config cfg;

  // Collect values: environment first, then flags override.
  std::vector<std::optional<std::string>> values(std::size(specs));
  for (std::size_t i = 0; i < std::size(specs); ++i)
    if (const char* v = getenv ? getenv(specs[i].env) : nullptr; v && *v) values[i] = v;

  for (int a = 0; a < argc; ++a) {
    std::string_view arg = argv[a];
    if (arg == "--help" || arg == "-h") {
      out.help = true;
      return out;
    }
    std::string_view name = arg, inline_value;
    bool has_inline = false;
    if (auto eq = arg.find('='); eq != std::string_view::npos && arg.starts_with("--")) {
      name = arg.substr(0, eq);
      inline_value = arg.substr(eq + 1);
      has_inline = true;
    }
    std::size_t i = 0;
    while (i < std::size(specs) && name != specs[i].flag) ++i;
    if (i == std::size(specs)) {
      out.error = "unknown option '" + std::string(arg) + "' (see shearfoil serve --help)";
      return out;
    }
    if (has_inline) {
      values[i] = std::string(inline_value);
    } else if (a + 1 < argc) {
      values[i] = argv[++a];
    } else {
      out.error = std::string(specs[i].flag) + ": needs a value";
      return out;
    }
  }

  auto where = [&](std::size_t i) { return std::string(specs[i].flag) + "/" + specs[i].env; };
  auto int_value = [&](std::size_t i, long long lo, long long hi, long long& v) {
    if (!values[i]) return true;
    if (!parse_int(*values[i], v) || v < lo || v > hi) {
      out.error = where(i) + ": must be an integer " + std::to_string(lo) + ".." + std::to_string(hi) +
                  ", got '" + *values[i] + "'";
      return false;
    }
    return true;
  };

  long long v = cfg.port;
  if (!int_value(0, 0, 65535, v)) return out;
  cfg.port = static_cast<int>(v);
  if (values[1]) cfg.bind = *values[1];
  if (cfg.bind.empty()) {
    out.error = where(1) + ": must not be empty";
    return out;
  }
  if (values[2]) cfg.db_path = *values[2];
  if (cfg.db_path.empty()) {
    out.error = where(2) + ": must not be empty";
    return out;
  }
  // One rule for the worker count, as --help and the README state it: 1 or 2
  // (the solver may use at most 2 cores); anything else is an error.
  v = cfg.workers;
  if (!int_value(3, 1, max_workers, v)) return out;
  cfg.workers = static_cast<int>(v);
  v = static_cast<long long>(cfg.max_body);
  if (!int_value(4, 1024, 1LL << 30, v)) return out;
  cfg.max_body = static_cast<std::size_t>(v);
  if (values[5]) cfg.api_token = *values[5];
  if (values[6]) {
    double g = 0;
    if (!parse_double(*values[6], g) || g < 0 || g > 3600) {
      out.error = where(6) + ": must be a number of seconds 0..3600, got '" + *values[6] + "'";
      return out;
    }
    cfg.grace_seconds = g;
  }
  v = cfg.http_threads;
  if (!int_value(7, 4, 1024, v)) return out;
  cfg.http_threads = static_cast<int>(v);

  out.config = cfg;
  return out;
}

}  // namespace shearfoil::server
