// Logs of the service: spdlog, one JSON object per line on stderr,
//   {"time":"2026-01-02T03:04:05.678Z","level":"info","msg":"...", ...fields}
// with every string JSON-escaped (spdlog's %v is not). The level comes from
// SPDLOG_LEVEL (default info).
#pragma once

#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>
#include <cstdint>
#include <string>
#include <string_view>

namespace shearfoil::server {

// Installs the JSON formatter on the default logger and reads SPDLOG_LEVEL.
// Safe to call more than once.
void setup_logging();

// Formats one log line (without the newline): exposed for tests.
std::string format_log_line(std::string_view time, std::string_view level, std::string_view message);

// UTC time of a Unix-epoch millisecond count as ISO 8601 with milliseconds,
// "2026-12-13T07:04:43.123Z" (log lines and the API's timestamps).
std::string iso_time_ms(std::int64_t ms_since_epoch);

// True when a line at `level` would be written (check it before building
// fields for a frequent event).
inline bool log_enabled(spdlog::level::level_enum level) { return spdlog::default_logger_raw()->should_log(level); }

// Logs `message` with extra structured fields merged into the line.
void log_event(spdlog::level::level_enum level, std::string_view message, const nlohmann::json& fields);

}  // namespace shearfoil::server
