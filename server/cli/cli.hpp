// What the subcommands of `shearfoil` share: one-line errors on stderr,
// reading a case file (or standard input), printing JSON, and the entry
// point of each subcommand (one file each: solve_command.cpp,
// wind_field_command.cpp, schema_command.cpp, serve_command.cpp; the service
// itself is server/service/, in the separate executable `shearfoil-serve`).
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

namespace shearfoil::cli {

// One line on stderr, prefixed with the program name; control characters
// (a newline in a file name, say) are escaped so that it stays one line.
void error_line(std::string_view text);

// Reads a whole file (or stdin for "-"), at most 16 MiB; on failure returns
// false and sets `error` to a one-line reason.
bool read_input(const std::string& path, std::string& text, std::string& error);

// The document on stdout, compact or indented, then a newline; never throws
// halfway through (invalid UTF-8 is replaced).
void print_json(const nlohmann::json& j, bool pretty);

// The subcommands: `args` are the words after the command's name; each
// returns the process's exit code.
int solve_command(const std::vector<std::string>& args);
int wind_field_command(const std::vector<std::string>& args);
int schema_command(const std::vector<std::string>& args);

// `serve` and `worker`: replaces this process (execv: same pid, stdio,
// signals) with the executable `shearfoil-serve` next to this one, passing
// `mode` ("serve" or "worker") then `argv` (the words after it). Returns only
// on failure (exit code 1, one line on stderr).
int serve_command(const std::string& mode, char** argv);

}  // namespace shearfoil::cli
