// A case document to solver types. The JSON Schemas in schema/ are the
// normative description; parse_case() checks a document against
// schema/case.schema.json (schema_check.hpp) and then converts it, filling
// every default, so solver::solve never sees an unchecked value.
//
// The contract layer, one header per concern: schema_check.hpp (schema
// diagnostics), dat_file.hpp (.dat airfoil files), case_json.hpp (this: case
// checks and conversion), result_json.hpp (the result document),
// wind_field.hpp (wind-field documents, JSON and CSV), run_case.hpp
// (running a parsed case, sweep tables), assets.hpp (embedded files).
#pragma once

#include <array>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "contract/schema_check.hpp"
#include "shearfoil/solver.hpp"
#include "shearfoil/solver/flight.hpp"
#include "shearfoil/solver/wind_field.hpp"

namespace shearfoil::contract {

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
  // A gridded field's extent (m): x_min, x_max, z_min, z_max; none for the
  // analytic microburst, which is defined everywhere above the ground.
  std::optional<std::array<double, 4>> grid_bounds;
  bool extrapolate = false;   // onset.extrapolation "edge": hold the edge winds outside the grid
};

// Why the computational square of a station solve (its `square` in chords,
// centred on the station at x_m, z_m, turned by the attitude alpha_deg)
// reaches outside the onset's gridded field, in the case's own units; "" when
// it stays inside, the field is analytic, or extrapolation is "edge". The
// uniform-centre model samples only the station itself.
std::string square_outside_grid(const wind_onset& w, const solver::domain& square, double x_m, double z_m,
                                double alpha_deg);

// A solver message "domain.size: must be > 0" (or "station: local wind gives
// alpha_deg: ...") with its dotted field names as the case's JSON pointers
// ("/domain/size: must be > 0"); other text unchanged.
std::string pointer_message(const std::string& message);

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
using wind_field_resolver = std::function<std::optional<nlohmann::json>(const std::string& id)>;

// Validates against the case schema and converts. Never throws for bad input
// (any JSON value is acceptable input); errors come one per failing field,
// at most 100. Safe to call from several threads at once. Without a resolver
// a stored wind field is an error at /onset/field/id ("stored wind fields need
// the service"); the normalized case keeps {"type": "stored", "id"}.
parsed_case parse_case(const nlohmann::json& document, const wind_field_resolver& resolver = {});

}  // namespace shearfoil::contract
