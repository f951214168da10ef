// The `shearfoil` executable: one case on the command line (`solve`), the
// embedded schemas (`schema`), and the HTTP service (`serve`, built from
// server/service/ when it is there).
//
// Exit codes of `solve`: 0 a result was printed (also when the iteration did
// not converge: see "converged" and "status"); 2 the input was unusable
// (unreadable file, malformed JSON, a value outside the case schema), with
// exactly one line on stderr naming the field and the rule; 3 the solver
// failed on a valid case (bad_geometry, singular), with one line on stderr and
// the result JSON on stdout.
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <string>
#include <string_view>
#include <vector>

#include "contract/assets.hpp"
#include "contract/case_json.hpp"

#if defined(SHEARFOIL_HAVE_SERVICE) && __has_include("service/service.hpp")
#include "service/service.hpp"
#define SHEARFOIL_SERVE_AVAILABLE 1
#endif

namespace {

namespace server = shearfoil::server;
namespace solver = shearfoil::solver;
using json = nlohmann::json;

constexpr std::size_t max_input_bytes = 16u << 20;  // a case is at most ~400 kB of .dat text

constexpr const char* usage_text =
    "usage: shearfoil <command> [options]\n"
    "\n"
    "Aerodynamic coefficients of airfoils in wind shear (scalar/vector potential panel method).\n"
    "\n"
    "commands:\n"
    "  solve [--pretty] CASE.json   solve one case ('-' reads standard input) and print the\n"
    "                               result JSON on stdout (compact; indented with --pretty)\n"
    "  schema case|result           print the JSON Schema of a case or of a result\n"
    "  serve [options]              run the HTTP service (see 'shearfoil serve --help')\n"
    "  --version                    print the version\n"
    "  --help                       print this help\n"
    "\n"
    "exit codes of solve: 0 result printed (check \"converged\"), 2 bad input (one line on\n"
    "stderr naming the field and the rule), 3 solver failure (bad_geometry, singular; the\n"
    "result JSON is still printed).\n";

// One line on stderr, prefixed with the program name; control characters
// (a newline in a file name, say) are escaped so that it stays one line.
void error_line(std::string_view text) {
  std::string line = "shearfoil: ";
  for (char c : text) {
    auto u = static_cast<unsigned char>(c);
    if (u < 0x20 || u == 0x7f) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x", u);
      line += buf;
    } else {
      line += c;
    }
  }
  line += '\n';
  std::fwrite(line.data(), 1, line.size(), stderr);
}

// Reads a whole file (or stdin for "-"); on failure returns false and sets
// `error` to a one-line reason.
bool read_input(const std::string& path, std::string& text, std::string& error) {
  std::FILE* f = path == "-" ? stdin : std::fopen(path.c_str(), "rb");
  if (!f) {
    error = "cannot read " + path + ": " + std::strerror(errno);
    return false;
  }
  char buf[65536];
  bool ok = true;
  while (true) {
    std::size_t n = std::fread(buf, 1, sizeof buf, f);
    text.append(buf, n);
    if (text.size() > max_input_bytes) {
      error = "cannot read " + path + ": larger than " + std::to_string(max_input_bytes >> 20) + " MiB";
      ok = false;
      break;
    }
    if (n < sizeof buf) {
      if (std::ferror(f)) {
        error = "cannot read " + path + ": " + std::strerror(errno);
        ok = false;
      }
      break;
    }
  }
  if (f != stdin) std::fclose(f);
  return ok;
}

void print_json(const json& j, bool pretty) {
  // Invalid UTF-8 cannot reach here (the parser rejects it), but never let a
  // dump throw halfway through the output: replace, do not abort.
  std::string out = pretty ? j.dump(2, ' ', false, json::error_handler_t::replace)
                           : j.dump(-1, ' ', false, json::error_handler_t::replace);
  out += '\n';
  std::fwrite(out.data(), 1, out.size(), stdout);
  std::fflush(stdout);
}

int cmd_solve(const std::vector<std::string>& args) {
  bool pretty = false;
  std::vector<std::string> files;
  for (const auto& a : args) {
    if (a == "--pretty") pretty = true;
    else if (a == "--compact") pretty = false;
    else if (a == "-h" || a == "--help") {
      std::cout << "usage: shearfoil solve [--pretty] CASE.json   ('-' reads standard input)\n";
      return 0;
    } else if (a.size() > 1 && a[0] == '-') {
      error_line("solve: unknown option '" + a + "' (usage: shearfoil solve [--pretty] CASE.json)");
      return 2;
    } else {
      files.push_back(a);
    }
  }
  if (files.size() != 1) {
    error_line("solve: expected one case file (usage: shearfoil solve [--pretty] CASE.json, '-' for stdin)");
    return 2;
  }
  const std::string& path = files.front();
  const std::string shown = path == "-" ? std::string("standard input") : path;

  std::string text, error;
  if (!read_input(path, text, error)) {
    error_line(error);
    return 2;
  }
  json document;
  try {
    document = json::parse(text);
  } catch (const json::parse_error& e) {
    std::string what = e.what();
    // "[json.exception.parse_error.101] parse error at line 1, column 5: syntax error ..."
    auto colon = what.find(": ", what.find("parse error"));
    std::string reason = colon == std::string::npos ? what : what.substr(colon + 2);
    error_line("malformed JSON in " + shown + " at byte " + std::to_string(e.byte) + ": " + reason);
    return 2;
  }

  server::parsed_case parsed = server::parse_case(document);
  if (!parsed.errors.empty()) {
    error_line("invalid case: " + server::summarize(parsed.errors));
    return 2;
  }

  solver::solve_result result = solver::solve(*parsed.value);
  switch (result.status) {
    case solver::solve_status::ok:
    case solver::solve_status::not_converged:
    case solver::solve_status::canceled:
      print_json(server::result_to_json(result, parsed.normalized), pretty);
      return 0;
    case solver::solve_status::bad_input:
      // The contract let through a value the solver refuses: report it as bad
      // input, like any other.
      error_line("invalid case: " + result.message);
      return 2;
    case solver::solve_status::bad_geometry:
    case solver::solve_status::singular:
      break;
  }
  print_json(server::result_to_json(result, parsed.normalized), pretty);
  error_line(std::string("solver failed: ") + solver::to_string(result.status) +
             (result.message.empty() ? std::string() : ": " + result.message));
  return 3;
}

int cmd_schema(const std::vector<std::string>& args) {
  if (args.size() != 1 || (args[0] != "case" && args[0] != "result")) {
    error_line("schema: expected 'case' or 'result' (usage: shearfoil schema case|result)");
    return 2;
  }
  auto text = server::find_asset("schema/" + args[0] + ".schema.json");
  if (!text) {
    error_line("schema: " + args[0] + " schema not embedded in this build");
    return 1;
  }
  std::fwrite(text->data(), 1, text->size(), stdout);
  if (text->empty() || text->back() != '\n') std::fputc('\n', stdout);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fputs(usage_text, stderr);
    return 2;
  }
  const std::string command = argv[1];
  std::vector<std::string> args(argv + 2, argv + argc);

  if (command == "--version" || command == "version") {
    std::cout << "shearfoil " << server::version() << "\n";
    return 0;
  }
  if (command == "--help" || command == "-h" || command == "help") {
    std::fputs(usage_text, stdout);
    return 0;
  }
  try {
    if (command == "solve") return cmd_solve(args);
    if (command == "schema") return cmd_schema(args);
    if (command == "serve") {
#if defined(SHEARFOIL_SERVE_AVAILABLE)
      // The service takes the arguments that follow the word "serve".
      return shearfoil::server::run_service(argc - 2, argv + 2);
#else
      error_line("serve: not built");
      return 2;
#endif
    }
  } catch (const std::exception& e) {
    error_line(std::string("internal error: ") + e.what());
    return 1;
  }
  error_line("unknown command '" + command + "' (try 'shearfoil --help')");
  return 2;
}
