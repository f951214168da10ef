// JSON-lines formatter for spdlog. A structured event travels through spdlog
// as its message text prefixed with an ASCII record separator (0x1e) and
// followed by a serialised JSON object of fields; the formatter splices those
// fields into the line instead of escaping them as the message.
#include "service/logging.hpp"

#include <spdlog/cfg/env.h>
#include <spdlog/pattern_formatter.h>
#include <spdlog/sinks/stdout_sinks.h>

#include <chrono>
#include <cstdio>
#include <ctime>
#include <memory>

namespace shearfoil::server {

namespace {

constexpr char field_marker = '\x1e';

std::string json_string(std::string_view s) {
  // nlohmann escapes quotes, backslashes and control characters; invalid
  // UTF-8 is replaced rather than thrown on.
  return nlohmann::json(std::string(s)).dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

std::string utc_time(std::chrono::system_clock::time_point t) {
  using namespace std::chrono;
  return iso_time_ms(duration_cast<milliseconds>(t.time_since_epoch()).count());
}

class json_formatter final : public spdlog::formatter {
 public:
  void format(const spdlog::details::log_msg& msg, spdlog::memory_buf_t& dest) override {
    std::string_view payload(msg.payload.data(), msg.payload.size());
    auto level = spdlog::level::to_string_view(msg.level);
    std::string line =
        format_log_line(utc_time(msg.time), std::string_view(level.data(), level.size()), payload);
    line += '\n';
    dest.append(line.data(), line.data() + line.size());
  }
  std::unique_ptr<spdlog::formatter> clone() const override { return std::make_unique<json_formatter>(); }
};

}  // namespace

std::string format_log_line(std::string_view time, std::string_view level, std::string_view message) {
  std::string line = "{\"time\":" + json_string(time) + ",\"level\":" + json_string(level) + ",\"msg\":";
  std::string_view fields;
  if (!message.empty() && message.front() == field_marker) {
    auto sep = message.find(field_marker, 1);
    if (sep != std::string_view::npos) {
      auto candidate = message.substr(sep + 1);
      if (candidate.size() >= 2 && candidate.front() == '{' && candidate.back() == '}') {
        fields = candidate;
        message = message.substr(1, sep - 1);
      }
    }
  }
  line += json_string(message);
  if (fields.size() > 2) {
    line += ',';
    line.append(fields.substr(1));  // the object's members and its closing brace
  } else {
    line += '}';
  }
  return line;
}

void setup_logging() {
  auto logger = spdlog::default_logger();
  if (!logger || logger->name() != "shearfoil") {
    auto sink = std::make_shared<spdlog::sinks::stderr_sink_mt>();
    logger = std::make_shared<spdlog::logger>("shearfoil", sink);
    spdlog::set_default_logger(logger);
  }
  logger->set_formatter(std::make_unique<json_formatter>());
  logger->set_level(spdlog::level::info);
  logger->flush_on(spdlog::level::info);
  spdlog::cfg::load_env_levels();
}

void log_event(spdlog::level::level_enum level, std::string_view message, const nlohmann::json& fields) {
  auto logger = spdlog::default_logger_raw();
  if (!logger->should_log(level)) return;
  std::string payload;
  payload += field_marker;
  // A message holding the marker itself would confuse the splice: drop it.
  for (char ch : message)
    if (ch != field_marker) payload += ch;
  payload += field_marker;
  payload += fields.is_object() && !fields.empty()
                 ? fields.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace)
                 : std::string("{}");
  logger->log(level, "{}", payload);
}

std::string iso_time_ms(std::int64_t ms) {
  std::time_t secs = static_cast<std::time_t>(ms / 1000);
  std::tm tm{};
  gmtime_r(&secs, &tm);
  char buf[64];
  std::snprintf(buf, sizeof buf, "%04d-%02d-%02dT%02d:%02d:%02d.%03dZ", tm.tm_year + 1900, tm.tm_mon + 1,
                tm.tm_mday, tm.tm_hour, tm.tm_min, tm.tm_sec, static_cast<int>(ms % 1000));
  return buf;
}

}  // namespace shearfoil::server
