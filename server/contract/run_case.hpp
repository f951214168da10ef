// Running a parsed case (one solve, a station in a wind field, a polar, a
// flight) into its result document, with progress and cancellation; the CLI
// and the service's workers both call run_case(). Sweep tables as CSV.
#pragma once

#include <atomic>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "contract/case_json.hpp"

namespace shearfoil::contract {

// ---------------------------------------------------------------- running

struct run_control {
  // Sweeps: after each station or angle, (done, total). Single cases: after
  // each rotational iteration, (iteration, 0). Station solves: (1, 1) at the end.
  std::function<void(int done, int total)> progress;
  // Single cases only: after each rotational iteration, (iteration, max
  // |delta gamma|), as solver::solve_control reports it.
  std::function<void(int iteration, double residual)> iteration;
  // Checked between stations and angles (and inside a single solve between
  // iterations).
  const std::atomic<bool>* cancel = nullptr;
  // The solve of single cases (empty: solver::solve); the service's tests put
  // a fake here that throws, hangs until canceled or reports progress.
  std::function<solver::solve_result(const solver::solve_case&, const solver::solve_control&)> solve;
};

struct run_outcome {
  nlohmann::json result;        // the result document (schema/result.schema.json);
                                // {} when the case had errors
  solver::solve_status status = solver::solve_status::ok;
  std::string message;
  // Summary numbers for job lists: single and station cases set cl, cd, cm_le,
  // cm_c4 (unset when the solve failed); sweeps set rows and failed_rows (rows
  // without numbers: any status but ok and not_converged).
  std::optional<double> cl, cd, cm_le, cm_c4;
  int rows = 0, failed_rows = 0;
  bool converged = true;
};

// Runs a parsed case: solver::solve for single cases, a 1 x 1 crossing for a
// station, solver::solve_polar (or one station solve per angle with a wind
// field) for a polar, solver::solve_crossing for a flight. Per-row failures do
// not fail a sweep (status ok, failed_rows > 0); the sweep's status is
// bad_geometry / singular / bad_input only when nothing could be prepared, and
// canceled when stopped (rows done so far are kept, the rest say "canceled").
// A parsed case with errors gives status bad_input. Never throws for a parsed
// case; no NaN or infinity reaches the document (null instead).
run_outcome run_case(const parsed_case& c, const run_control& control = {});

// A sweep result's table ({"columns", "units", "rows"}) as CSV: a header line
// of column names, then one line per row; RFC 4180 quoting (fields with a
// comma, quote, CR or LF are quoted, quotes doubled), CRLF line ends; null is
// an empty field, booleans true/false, numbers the shortest text that round-
// trips (17 significant digits at most), and magnitudes below 1e-12 (round-off
// residues of a zero, far below any table value) as 0. Returns "" for anything
// that is not such a table.
std::string table_to_csv(const nlohmann::json& table);

// A sweep result document as CSV. A polar reads like XFOIL's polar files: a
// block of comment lines ("# airfoil: NACA 0012", "# panels: ...", "# onset:
// ...", "# viscous: ...", "# shearfoil <version>"), then a header of symbols
// with units in ASCII ("alpha (deg)", "Cl", "Cd", "Cm_le", "Cm_c/4",
// "Cl' (V_air)", ...: plain ASCII so that every spreadsheet and script reads
// it), then table_to_csv's rows. A flight table is table_to_csv of its table
// (field names as headers). "" for a document without a table.
std::string sweep_csv(const nlohmann::json& result);

}  // namespace shearfoil::contract
