// `shearfoil solve CASE.json`: one case (a single solve, a station in a wind
// field, a polar or a flight) through contract::run_case, its result JSON on
// stdout, or with --table / --csv a sweep's table alone; for a single case
// --summary prints one line (cl, cd, cm_le, cm_c4, converged, iterations)
// for scripts, --cp-csv the pressure distribution per panel as CSV and
// --shape-dat the paneled shape as a Selig .dat file.
//
// Exit codes: 0 a result was printed (also when the iteration did not
// converge, or some rows of a sweep failed: see "converged", "status" and
// "failed_rows"); 2 the input was unusable (unreadable file, malformed JSON, a
// value outside the case schema, a stored wind field, which only the service
// can resolve), with exactly one line on stderr naming the field and the
// rule; 3 the solver failed on a valid case (bad_geometry, singular), with one
// line on stderr and the result JSON on stdout.
#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include "cli/cli.hpp"
#include "contract/case_json.hpp"
#include "contract/run_case.hpp"
#include "contract/viscous_json.hpp"
#include "contract/shape_dat.hpp"
#include "service/cp_output.hpp"

namespace shearfoil::cli {

namespace solver = shearfoil::solver;
using json = nlohmann::json;

namespace {

constexpr const char* usage =
    "usage: shearfoil solve [--pretty] [--table | --csv | --summary | --cp-csv | --shape-dat] CASE.json   ('-' reads standard input)";

// "cl=0.25 cd=-1e-05 cm_le=-0.06 cm_c4=0.0002 converged=true iterations=12":
// numbers in shortest round-trip form, null where the solver had none.
std::string summary_line(const json& result) {
  std::string line;
  for (const char* key : {"cl", "cd", "cm_le", "cm_c4", "converged", "iterations"}) {
    if (!line.empty()) line += ' ';
    line += key;
    line += '=';
    line += result.value(key, json()).dump();
  }
  return line + "\n";
}

}  // namespace

int solve_command(const std::vector<std::string>& args) {
  bool pretty = false, table = false, csv = false, bl_csv = false, summary = false, cp_csv = false, shape = false;
  std::vector<std::string> files;
  for (const auto& a : args) {
    if (a == "--pretty") pretty = true;
    else if (a == "--bl-csv") bl_csv = true;
    else if (a == "--compact") pretty = false;
    else if (a == "--table") table = true;
    else if (a == "--csv") table = csv = true;
    else if (a == "--summary") summary = true;
    else if (a == "--cp-csv") cp_csv = true;
    else if (a == "--shape-dat") shape = true;
    else if (a == "-h" || a == "--help") {
      std::cout << usage << "\n"
                   "  --table    print only a sweep's table (JSON); --csv  the table as CSV\n"
                   "  --summary  a single case: one line, cl cd cm_le cm_c4 converged iterations\n"
                   "  --cp-csv   a single case: surface,x,y,cp, one row per panel control point\n"
                   "  --shape-dat  a single case: the paneled shape as a Selig .dat file\n"
                   "  --bl-csv   the boundary layers of a viscous case as CSV (x, s, Ue, delta*, theta, H, Cf, N)\n";
      return 0;
    } else if (a.size() > 1 && a[0] == '-') {
      error_line("solve: unknown option '" + a + "' (" + usage + ")");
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

  contract::parsed_case parsed = contract::parse_case(document);
  if (!parsed.errors.empty()) {
    error_line("invalid case: " + contract::summarize(parsed.errors));
    return 2;
  }
  const bool sweep = parsed.kind == contract::case_kind::polar || parsed.kind == contract::case_kind::flight;
  if (table && !sweep) {
    error_line("solve: --table and --csv need a sweep case (\"sweep\": polar or flight); this is a " +
               std::string(contract::to_string(parsed.kind)) + " case");
    return 2;
  }

  if (int(table) + int(summary) + int(cp_csv) + int(shape) + int(bl_csv) > 1) {
    error_line("solve: choose one of --table / --csv, --summary, --cp-csv, --shape-dat, --bl-csv");
    return 2;
  }
  if ((summary || cp_csv || shape) && sweep) {
    error_line(std::string("solve: ") + (summary ? "--summary" : cp_csv ? "--cp-csv" : "--shape-dat") +
               " needs a single case; this is a " + std::string(contract::to_string(parsed.kind)) +
               " sweep (use --table or --csv)");
    return 2;
  }
  if (bl_csv && (sweep || !parsed.normalized.contains("viscous"))) {
    error_line("solve: --bl-csv needs a single case with \"viscous\"");
    return 2;
  }

  const contract::run_outcome outcome = contract::run_case(parsed);
  auto print = [&] {
    if (bl_csv) {
      const std::string text = contract::boundary_layer_csv(outcome.result);
      std::fwrite(text.data(), 1, text.size(), stdout);
      std::fflush(stdout);
    } else if (summary) {
      const std::string text = summary_line(outcome.result);
      std::fwrite(text.data(), 1, text.size(), stdout);
      std::fflush(stdout);
    } else if (cp_csv) {
      const auto cp = server::cp_from_result(outcome.result);
      const std::string text = cp ? server::cp_csv(*cp) : std::string("surface,x,y,cp\n");
      std::fwrite(text.data(), 1, text.size(), stdout);
      std::fflush(stdout);
    } else if (shape) {
      const std::string text = contract::shape_dat(outcome.result).value_or(std::string());
      std::fwrite(text.data(), 1, text.size(), stdout);
      std::fflush(stdout);
    } else if (csv) {
      const std::string text = contract::sweep_csv(outcome.result);
      std::fwrite(text.data(), 1, text.size(), stdout);
      std::fflush(stdout);
    } else if (table) {
      print_json(outcome.result.value("table", json::object()), pretty);
    } else {
      print_json(outcome.result, pretty);
    }
  };
  switch (outcome.status) {
    case solver::solve_status::ok:
    case solver::solve_status::not_converged:
    case solver::solve_status::canceled:
      print();
      return 0;
    case solver::solve_status::bad_input:
      // The contract let through a value the solver refuses: report it as bad
      // input, like any other.
      error_line("invalid case: " + outcome.message);
      return 2;
    case solver::solve_status::bad_geometry:
    case solver::solve_status::singular:
      break;
  }
  print();
  error_line(std::string("solver failed: ") + solver::to_string(outcome.status) +
             (outcome.message.empty() ? std::string() : ": " + outcome.message));
  return 3;
}

}  // namespace shearfoil::cli
