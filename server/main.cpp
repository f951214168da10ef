// The `shearfoil` executable: one case on the command line (`solve`: a single
// solve, a station in a wind field, a polar or a flight, all through
// contract::run_case), a wind-field document sampled from the built-in
// microburst (`windfield`), the embedded schemas (`schema`), and the HTTP
// service (`serve`). Each subcommand is one file under server/cli/ (its exit
// codes documented there); this file dispatches on the first word.
#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include "cli/cli.hpp"
#include "contract/result_json.hpp"

namespace {

namespace cli = shearfoil::cli;
namespace contract = shearfoil::contract;
using cli::error_line;

constexpr const char* usage_text =
    "usage: shearfoil <command> [options]\n"
    "\n"
    "Aerodynamic coefficients of airfoils in wind shear (scalar/vector potential panel method).\n"
    "\n"
    "commands:\n"
    "  solve [--pretty] CASE.json   solve one case ('-' reads standard input) and print the\n"
    "                               result JSON on stdout (compact; indented with --pretty);\n"
    "                               a sweep's table alone with --table, as CSV with --csv;\n"
    "                               a viscous case's boundary layers as CSV with --bl-csv\n"
    "  windfield [options]          print a wind-field document sampled from the built-in\n"
    "                               microburst (see 'shearfoil windfield --help')\n"
    "  schema case|result           print the JSON Schema of a case or of a result\n"
    "  serve [options]              run the HTTP service (see 'shearfoil serve --help')\n"
    "  worker --db URI [options]    run solver threads on a PostgreSQL job store shared with\n"
    "                               serve processes (see 'shearfoil worker --help')\n"
    "  --version                    print the version\n"
    "  --help                       print this help\n"
    "\n"
    "exit codes of solve: 0 result printed (check \"converged\"), 2 bad input (one line on\n"
    "stderr naming the field and the rule), 3 solver failure (bad_geometry, singular; the\n"
    "result JSON is still printed).\n";

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fputs(usage_text, stderr);
    return 2;
  }
  const std::string command = argv[1];
  std::vector<std::string> args(argv + 2, argv + argc);

  if (command == "--version" || command == "version") {
    std::cout << "shearfoil " << contract::version() << "\n";
    return 0;
  }
  if (command == "--help" || command == "-h" || command == "help") {
    std::fputs(usage_text, stdout);
    return 0;
  }
  try {
    if (command == "solve") return cli::solve_command(args);
    if (command == "schema") return cli::schema_command(args);
    if (command == "windfield") return cli::wind_field_command(args);
    // The service (its own executable, shearfoil-serve) takes the words that
    // follow "serve"; "worker" runs its solver threads on a shared PostgreSQL
    // job store, no HTTP side.
    if (command == "serve" || command == "worker") return cli::serve_command(command, argv + 2);
  } catch (const std::exception& e) {
    error_line(std::string("internal error: ") + e.what());
    return 1;
  }
  error_line("unknown command '" + command + "' (try 'shearfoil --help')");
  return 2;
}
