// JSON <-> solver types: the case and result contract shared by `shearfoil solve`
// and the HTTP API. The JSON Schemas in schema/ are the normative description;
// parse_case() checks a document against schema/case.schema.json (valijson) and
// then converts it, filling every default, so solver::solve never sees an
// unchecked value. run_case() runs any parsed case (one solve, a station in a
// wind field, a polar, a flight) and writes its result document; the CLI and
// the service's workers both call it.
//
// Where things live: case_json.cpp (schemas, parse_case, result_to_json, .dat
// files), windfield.cpp (wind-field documents, JSON and CSV), run_case.cpp
// (run_case, sweep tables, table_to_csv).
#pragma once

#include <atomic>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "shearfoil/solver.hpp"
#include "shearfoil/solver/flight.hpp"
#include "shearfoil/solver/wind_field.hpp"

namespace shearfoil::server {

// One failing field: a JSON pointer into the submitted document ("/panels",
// "/airfoil/points/3") and a one-line rule ("must be an even integer 4..2000").
struct field_error {
  std::string pointer;
  std::string message;
};

// What a case asks for: one solve (an analytic onset), one station in a wind
// field (a wind_field onset, no sweep), an angle-of-attack polar (any onset),
// or a flight through a wind field.
enum class case_kind { single, station, polar, flight };
const char* to_string(case_kind kind);  // "single", "station", "polar", "flight"

// A wind_field onset, converted to SI (m, m/s). The *_given values are the
// case's own numbers, in its units, for writing results back in them.
struct wind_onset {
  std::shared_ptr<const solver::wind_model> model;  // shared: a grid can be 4 MB
  solver::length_unit length = solver::length_unit::m;
  solver::speed_unit speed = solver::speed_unit::m_per_s;
  std::string length_name = "m", speed_name = "m/s";  // as in the case ("ft", "kt")
  double chord = 3.048;       // m
  double airspeed = 100.0;    // m/s
  int direction = +1;         // +1 flying toward +x
  solver::interpolation rule = solver::interpolation::bilinear;
  solver::station_model model_kind = solver::station_model::rotational;
  solver::station station;    // m (used by station solves and wind-field polars)
  double station_x_given = 0.0, station_altitude_given = 0.0;  // case units
};

// A sweep: the angles of a polar, or the path of a flight.
struct sweep_plan {
  std::vector<double> alphas_deg;                 // polar
  std::vector<double> x, altitudes;               // flight, m
  std::vector<double> x_given, altitudes_given;   // flight, case units
  bool compare_uniform = true;                    // flight
};

struct parsed_case {
  std::optional<solver::solve_case> value;  // set when errors is empty; for station,
                                            // polar and flight cases the base case
                                            // (airfoil, panels, alpha = attitude,
                                            // domain, iteration; its onset unused
                                            // with a wind field)
  nlohmann::json normalized;                // the case with every default filled in
                                            // (null when there are errors)
  std::vector<field_error> errors;
  case_kind kind = case_kind::single;
  std::optional<wind_onset> wind;           // set for a wind_field onset
  sweep_plan sweep;                         // for polar and flight cases
};

// Looks up a stored wind field by id: the document as parse_windfield
// normalized it (the keys "id", "created_at", "links" and the metadata
// "x_max", "z_max" may be present too), or nullopt when there is no such id.
// Called at most once per parse.
using windfield_resolver = std::function<std::optional<nlohmann::json>(const std::string& id)>;

// Validates against the case schema and converts. Never throws for bad input
// (any JSON value is acceptable input); errors come one per failing field,
// at most 100. Safe to call from several threads at once. Without a resolver
// a stored wind field is an error at /onset/field/id ("stored wind fields need
// the service"); the normalized case keeps {"type": "stored", "id"}.
parsed_case parse_case(const nlohmann::json& document, const windfield_resolver& resolver = {});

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
// trips (17 significant digits at most). Returns "" for anything that is not
// such a table.
std::string table_to_csv(const nlohmann::json& table);

// ---------------------------------------------------------------- wind fields

// A wind-field document (the body of POST /v1/windfields):
//   {"name", "units": {"length": "m"|"ft", "speed": "m/s"|"ft/s"|"kt"},
//    "x0", "z0", "dx", "dz", "nx", "nz", "u": [nx*nz], "w": [nx*nz]}
// node (i, j) at (x0 + i dx, z0 + j dz), values at j*nx + i (x fastest).
// Limits: 2 <= nx, nz; nx*nz <= 250000; dx, dz > 0; every value finite,
// positions within 1e7 and winds within 1e4 (in the document's units).
struct parsed_windfield {
  nlohmann::json normalized;        // name (default ""), units (defaults m, m/s) and the
                                    // grid; null when there are errors
  std::vector<field_error> errors;  // JSON pointers into the body ("/u/17"), or for CSV
                                    // "/csv/line/N" and "/csv"
};

// Checks a JSON body. The keys "id", "created_at", "links", "x_max" and
// "z_max" (what GET adds) are accepted and dropped; any other unknown key is an
// error. Never throws.
parsed_windfield parse_windfield(const nlohmann::json& body);

// A CSV body: a header naming the columns x, z, u, w (any order, any case,
// optionally quoted), then one line per node in any order; blank lines and
// lines starting with '#' are skipped. The grid is inferred from the distinct
// x and z values, which must be equally spaced (within 1e-6 of the spacing),
// and every (x, z) node must appear exactly once. `length` and `speed` name
// the units ("" for the defaults m and m/s). Never throws.
parsed_windfield windfield_from_csv(std::string_view text, const std::string& length, const std::string& speed,
                                    const std::string& name);

// The solver's grid from a document parse_windfield accepted (its normalized
// JSON), converted to SI with the document's own units.
solver::gridded_wind gridded_wind_from_document(const nlohmann::json& normalized);

// The result document (schema/result.schema.json); `normalized_case` is echoed
// back under "case".
nlohmann::json result_to_json(const solver::solve_result& result,
                              const nlohmann::json& normalized_case);

// ---------------------------------------------------------------- helpers
// (added by the contract layer; everything valijson lives in case_json.cpp)

// The shearfoil version, e.g. "0.1.0", as written under "solver" in a result.
std::string_view version();

// Checks `document` against an embedded schema, by asset path
// ("schema/case.schema.json", "schema/result.schema.json"), with the same
// error reporting as parse_case (one field_error per failing leaf, JSON
// pointers, oneOf narrowed by the "type" discriminator). Empty when valid.
// Throws std::runtime_error only if the asset is missing or not a schema.
std::vector<field_error> check_against_schema(std::string_view schema_path,
                                              const nlohmann::json& document);

// The points of a .dat file. Selig: an optional name line, then "x y" pairs
// trailing edge -> upper -> leading edge -> lower -> trailing edge. Lednicer:
// a name line, a line with the two counts ("17. 17."), the upper surface
// leading edge -> trailing edge, a blank line, the lower surface leading edge
// -> trailing edge; converted to Selig order (the shared leading-edge point
// kept once). Lines starting with '#' are ignored. On failure `error` names
// the line: "line 7: expected two numbers, found \"0.5\"".
struct dat_airfoil {
  std::string name;                  // the name line, if any
  bool lednicer = false;             // which format was recognised
  std::vector<solver::vec2> points;  // Selig order; empty on error
  std::string error;                 // empty on success
};
dat_airfoil parse_dat(std::string_view text);

// One line for a terminal: the first error as "POINTER: RULE", with
// " (and N more)" when there are more; "(root)" stands for the empty pointer.
std::string summarize(const std::vector<field_error>& errors);

}  // namespace shearfoil::server
