// Running a parsed case and writing its result document: the one function the
// CLI (`shearfoil solve`) and the service's workers both call, so a case means
// the same thing wherever it runs.
//
//   single  -> solver::solve, result_to_json.
//   station -> a 1 x 1 solver::solve_crossing with keep_results (so Cp, the
//              panels and, when asked, the grid field are there), written as
//              a single result plus a "station" object. The top-level cl, cd,
//              cm are the crossing row's: referenced to the local speed q at
//              the square's centre and resolved normal to the local wind; the
//              primed ones (referenced to V_air, normal to the path) are under
//              "station". Cp and "reference" are as the solver formed them.
//   polar   -> solver::solve_polar (one factorisation) for analytic onsets;
//              with a wind field, one station solve per angle (the attitude).
//   flight  -> solver::solve_crossing over the path, plus (compare_uniform)
//              the same path with station_model::uniform_center, whose primed
//              coefficients become the *_uniform columns (Fig. 5.18).
//
// Tables never carry NaN: a row whose solve failed (any status but ok and
// not_converged) keeps only what identifies it (alpha, or altitude, station
// and x) and has null for every computed number. Positions and winds are
// written in the case's own units; for positions the case's own numbers are
// echoed (no m -> ft -> m round trip).
#include <charconv>
#include <cmath>
#include <iterator>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "contract/run_case.hpp"

#include "contract/result_json.hpp"

namespace shearfoil::contract {
namespace {

using json = nlohmann::json;
using solver::solve_status;

json number_or_null(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

// A row has numbers when its solve produced coefficients.
bool has_numbers(solve_status s) { return s == solve_status::ok || s == solve_status::not_converged; }

json solver_block() { return {{"name", "shearfoil"}, {"version", std::string(version())}}; }

// The status of a whole sweep from its rows: canceled if any row was; the
// common failure when every row failed the same way before solving
// (bad_input / bad_geometry / singular: nothing could be prepared); ok
// otherwise.
solve_status sweep_status(const std::vector<solve_status>& rows, const std::vector<std::string>& messages,
                          std::string& message) {
  for (std::size_t i = 0; i < rows.size(); ++i)
    if (rows[i] == solve_status::canceled) {
      message = "canceled";
      return solve_status::canceled;
    }
  if (!rows.empty()) {
    const solve_status first = rows.front();
    const bool fatal = first == solve_status::bad_input || first == solve_status::bad_geometry ||
                       first == solve_status::singular;
    bool same = fatal;
    for (std::size_t i = 1; same && i < rows.size(); ++i) same = rows[i] == first && messages[i] == messages[0];
    if (same) {
      message = messages.front();
      return first;
    }
  }
  return solve_status::ok;
}

// The sweep result document around a finished table.
run_outcome sweep_outcome(const char* kind, json table, const std::vector<solve_status>& statuses,
                          const std::vector<std::string>& messages, const std::vector<bool>& converged,
                          const json& normalized) {
  run_outcome out;
  out.rows = static_cast<int>(statuses.size());
  for (solve_status s : statuses)
    if (!has_numbers(s)) ++out.failed_rows;
  out.converged = true;
  for (bool c : converged) out.converged = out.converged && c;
  out.status = sweep_status(statuses, messages, out.message);
  if (out.status == solve_status::ok && out.failed_rows > 0)
    out.message = std::to_string(out.failed_rows) + " of " + std::to_string(out.rows) +
                  " rows failed (see their status and message)";
  json doc;
  doc["status"] = solver::to_string(out.status);
  doc["message"] = out.message;
  doc["converged"] = out.converged;
  doc["kind"] = kind;
  doc["table"] = std::move(table);
  doc["rows"] = out.rows;
  doc["failed_rows"] = out.failed_rows;
  doc["case"] = normalized.is_object() ? normalized : json::object();
  doc["solver"] = solver_block();
  out.result = std::move(doc);
  return out;
}

solver::crossing_options crossing_of(const parsed_case& c, const run_control& control) {
  const wind_onset& w = *c.wind;
  solver::crossing_options o;
  o.base = *c.value;
  o.chord = w.chord;
  o.airspeed = w.airspeed;
  o.direction = w.direction;
  o.rule = w.rule;
  o.model = w.model_kind;
  o.cancel = control.cancel;
  // A square that leaves a gridded field fails its row, in the case's units.
  o.row_check = [&w, square = o.base.grid_domain](const solver::crossing_row& r) {
    return square_outside_grid(w, square, r.x, r.altitude, r.alpha_deg);
  };
  return o;
}

double in_units(double si, double factor) { return si / factor; }

// ------------------------------------------------------- viscous columns
// A viscous case's sweep rows carry these after the coefficients (documented
// in schema/result.schema.json#/definitions/table): the viscous drag and its
// parts (null when the layer separated ahead of x/c 0.9 or failed, as in a
// single result's "viscous" object), transition and separation x/c per side
// (null: none), whether the section is stalled, the layer's status and the
// coupling used.
constexpr const char* viscous_column_names[] = {"cd_viscous",       "cd_friction",      "cd_pressure",
                                                "transition_upper", "transition_lower", "separation_upper",
                                                "separation_lower", "separated",        "viscous_status",
                                                "coupling"};

void add_viscous_columns(json& columns, json& units) {
  for (const char* k : viscous_column_names) columns.push_back(k);
  for (const char* k : {"cd_viscous", "cd_friction", "cd_pressure"}) units[k] = "1";
  for (const char* k : {"transition_upper", "transition_lower", "separation_upper", "separation_lower"}) units[k] = "x/c";
}

json optional_or_null(const std::optional<double>& v) { return v ? number_or_null(*v) : json(nullptr); }

// The row's viscous cells (all null when the row has no viscous solution).
void push_viscous_cells(json& row, const std::optional<solver::viscous_summary>& v, bool ok) {
  if (!ok || !v) {
    for (std::size_t i = 0; i < std::size(viscous_column_names); ++i) row.push_back(nullptr);
    return;
  }
  const bool reliable = v->ok && !v->separated;
  for (double d : {v->cd, v->cd_friction, v->cd_pressure}) row.push_back(reliable ? number_or_null(d) : json(nullptr));
  for (const auto* x : {&v->transition_upper, &v->transition_lower, &v->separation_upper, &v->separation_lower})
    row.push_back(optional_or_null(*x));
  row.push_back(v->separated);
  row.push_back(!v->ok ? "failed" : v->separated ? "separated" : "ok");
  row.push_back(v->coupling == solver::viscous_coupling::displacement ? "displacement" : "none");
}

// ---------------------------------------------------------------- single

run_outcome run_single(const parsed_case& c, const run_control& control) {
  solver::solve_control sc;
  if (control.progress || control.iteration)
    sc.progress = [&control](int iteration, double residual) {
      if (control.iteration) control.iteration(iteration, residual);
      if (control.progress) control.progress(iteration, 0);
    };
  sc.cancel = control.cancel;
  solver::solve_result r = control.solve ? control.solve(*c.value, sc) : solver::solve(*c.value, sc);
  r.message = pointer_message(r.message);
  run_outcome out;
  out.result = result_to_json(r, c.normalized);
  out.status = r.status;
  out.message = r.message;
  out.converged = r.converged;
  if (has_numbers(r.status)) {
    out.cl = r.cl;
    out.cd = r.cd;
    out.cm_le = r.cm_le;
    out.cm_c4 = r.cm_c4;
  }
  return out;
}

// ---------------------------------------------------------------- station

run_outcome run_station(const parsed_case& c, const run_control& control) {
  const wind_onset& w = *c.wind;
  solver::crossing_options o = crossing_of(c, control);
  o.x = {w.station.x};
  o.altitudes = {w.station.altitude};
  o.keep_results = true;
  if (control.iteration || control.progress)
    o.iteration = [&control](int iteration, double residual) {  // as a single case reports
      if (control.iteration) control.iteration(iteration, residual);
      if (control.progress) control.progress(iteration, 0);
    };
  const solver::crossing_table t = solver::solve_crossing(*w.model, o);

  solver::solve_result r;
  if (!t.results.empty()) r = t.results.front();
  solver::crossing_row row;
  if (!t.rows.empty()) row = t.rows.front();
  if (t.rows.empty() || t.results.empty()) {
    row.status = r.status = t.status == solve_status::ok ? solve_status::bad_input : t.status;
    row.message = r.message = t.message.empty() ? "the station was not solved" : t.message;
  }
  // The row's status is the station's (a failure before solving is in both).
  row.message = pointer_message(row.message);
  r.status = row.status;
  r.message = row.message;
  if (!has_numbers(row.status)) r.converged = false;

  run_outcome out;
  json doc = result_to_json(r, c.normalized);
  const double sf = solver::to_metres_per_second(w.speed);
  const bool ok = has_numbers(row.status);
  auto computed = [&](double v) { return ok ? number_or_null(v) : json(nullptr); };
  if (ok) {
    // Referenced to the local speed at the square's centre (see the file comment).
    // (The single-result schema has numbers here, never null.)
    auto finite = [](double v) { return std::isfinite(v) ? v : 0.0; };
    doc["cl"] = finite(row.cl);
    doc["cd"] = finite(row.cd);
    doc["cm_le"] = finite(row.cm_le);
    doc["cm_c4"] = finite(row.cm_c4);
    out.cl = row.cl;
    out.cd = row.cd;
    out.cm_le = row.cm_le;
    out.cm_c4 = row.cm_c4;
  }
  doc["converged"] = ok && row.converged;
  doc["station"] = {{"x", w.station_x_given},
                    {"altitude", w.station_altitude_given},
                    {"wind_u", computed(in_units(row.wind.u, sf))},
                    {"wind_w", computed(in_units(row.wind.w, sf))},
                    {"local_speed", computed(row.local_speed)},
                    {"flow_angle_deg", computed(row.flow_angle_deg)},
                    {"cl_prime", computed(row.cl_prime)},
                    {"cm_le_prime", computed(row.cm_le_prime)},
                    {"cm_c4_prime", computed(row.cm_c4_prime)}};
  out.result = std::move(doc);
  out.status = row.status;
  out.message = row.message;
  out.converged = ok && row.converged;
  if (control.progress) control.progress(1, 1);
  return out;
}

// ---------------------------------------------------------------- polar

json polar_columns(bool wind, bool viscous) {
  json cols = {"alpha_deg", "cl", "cd", "cm_le", "cm_c4"};
  if (wind)
    for (const char* k : {"cl_prime", "cm_le_prime", "cm_c4_prime", "local_speed", "flow_angle_deg"}) cols.push_back(k);
  if (viscous)
    for (const char* k : viscous_column_names) cols.push_back(k);
  for (const char* k : {"converged", "iterations", "status", "message"}) cols.push_back(k);
  return cols;
}

json polar_units(bool wind, bool viscous) {
  json u = {{"alpha_deg", "deg"}, {"cl", "1"}, {"cd", "1"}, {"cm_le", "1"}, {"cm_c4", "1"}, {"iterations", "count"}};
  if (wind) {
    u["cl_prime"] = u["cm_le_prime"] = u["cm_c4_prime"] = "1";
    u["local_speed"] = "V_air";
    u["flow_angle_deg"] = "deg";
  }
  if (viscous) {
    json unused = json::array();
    add_viscous_columns(unused, u);
  }
  return u;
}

run_outcome run_polar(const parsed_case& c, const run_control& control) {
  const std::vector<double>& alphas = c.sweep.alphas_deg;
  const int total = static_cast<int>(alphas.size());
  const bool wind = c.wind.has_value();
  const bool viscous = c.value->viscous.has_value();
  json rows = json::array();
  std::vector<solve_status> statuses;
  std::vector<std::string> messages;
  std::vector<bool> converged;

  auto coefficient_row = [&](double alpha, const solver::solve_result& r, const solver::crossing_row* station) {
    const bool ok = has_numbers(r.status);
    auto computed = [&](double v) { return ok ? number_or_null(v) : json(nullptr); };
    json row = {alpha};
    if (station) {
      for (double v : {station->cl, station->cd, station->cm_le, station->cm_c4, station->cl_prime,
                       station->cm_le_prime, station->cm_c4_prime, station->local_speed, station->flow_angle_deg})
        row.push_back(computed(v));
    } else {
      for (double v : {r.cl, r.cd, r.cm_le, r.cm_c4}) row.push_back(computed(v));
    }
    if (viscous) {
      std::optional<solver::viscous_summary> vs;
      if (station)
        vs = station->viscous;
      else if (r.viscous)
        vs = solver::summarize(*r.viscous);
      push_viscous_cells(row, vs, ok);
    }
    row.push_back(ok && r.converged);
    row.push_back(ok ? json(std::max(0, r.iterations)) : json(nullptr));
    const std::string message = pointer_message(r.message);
    row.push_back(solver::to_string(r.status));
    row.push_back(message);
    rows.push_back(std::move(row));
    statuses.push_back(r.status);
    messages.push_back(message);
    converged.push_back(ok && r.converged);
  };

  if (!wind) {
    solver::solve_case base = *c.value;
    base.want_field = false;  // a polar reports coefficients only
    solver::solve_control sc;
    if (control.progress) sc.progress = [&control, total](int done, double) { control.progress(done, total); };
    sc.cancel = control.cancel;
    const std::vector<solver::solve_result> results = solver::solve_polar(base, alphas, sc);
    for (std::size_t i = 0; i < alphas.size(); ++i) {
      solver::solve_result missing;
      missing.status = solve_status::bad_input;
      missing.message = "not solved";
      missing.converged = false;
      coefficient_row(alphas[i], i < results.size() ? results[i] : missing, nullptr);
    }
  } else {
    const wind_onset& w = *c.wind;
    solver::crossing_options o = crossing_of(c, control);
    o.base.want_field = false;
    o.x = {w.station.x};
    o.altitudes = {w.station.altitude};
    o.keep_results = true;
    o.attitudes_deg = alphas;  // one prepared airfoil and grid for every angle
    if (control.progress) o.progress = [&control](int done, int all) { control.progress(done, all); };
    const solver::crossing_table t = solver::solve_crossing(*w.model, o);
    for (int i = 0; i < total; ++i) {
      const auto k = static_cast<std::size_t>(i);
      solver::solve_result r = k < t.results.size() ? t.results[k] : solver::solve_result{};
      solver::crossing_row row = k < t.rows.size() ? t.rows[k] : solver::crossing_row{};
      if (k >= t.rows.size() || k >= t.results.size()) {
        row.status = t.status == solve_status::ok ? solve_status::bad_input : t.status;
        row.message = t.message.empty() ? "not solved" : t.message;
      }
      r.status = row.status;
      r.message = row.message;
      r.converged = row.converged;
      coefficient_row(alphas[k], r, &row);
    }
  }
  json table = {{"columns", polar_columns(wind, viscous)}, {"units", polar_units(wind, viscous)}, {"rows", std::move(rows)}};
  return sweep_outcome("polar", std::move(table), statuses, messages, converged, c.normalized);
}

// ---------------------------------------------------------------- flight

run_outcome run_flight(const parsed_case& c, const run_control& control) {
  const wind_onset& w = *c.wind;
  const sweep_plan& plan = c.sweep;
  solver::crossing_options o = crossing_of(c, control);
  o.base.want_field = false;
  o.x = plan.x;
  o.altitudes = plan.altitudes;
  o.progress = control.progress;
  const bool compare = plan.compare_uniform;

  // The comparison first: it needs no iteration, so it is quick, and the
  // progress the user sees is the main pass's.
  solver::crossing_table uniform;
  if (compare && w.model_kind != solver::station_model::uniform_center) {
    solver::crossing_options u = o;
    u.model = solver::station_model::uniform_center;
    u.progress = nullptr;
    uniform = solver::solve_crossing(*w.model, u);
  }
  const solver::crossing_table t = solver::solve_crossing(*w.model, o);
  const solver::crossing_table& cmp = (compare && w.model_kind == solver::station_model::uniform_center) ? t : uniform;

  json columns = {"altitude", "station", "x", "wind_u", "wind_w", "local_speed", "flow_angle_deg", "cl_prime",
                  "cm_le_prime", "cm_c4_prime", "cl", "cd", "cm_le", "cm_c4", "converged", "status", "message"};
  json units = {{"altitude", w.length_name}, {"station", "index"},     {"x", w.length_name},
                {"wind_u", w.speed_name},    {"wind_w", w.speed_name}, {"local_speed", "V_air"},
                {"flow_angle_deg", "deg"},   {"cl_prime", "1"},        {"cm_le_prime", "1"},
                {"cm_c4_prime", "1"},        {"cl", "1"},              {"cd", "1"},
                {"cm_le", "1"},              {"cm_c4", "1"}};
  if (compare)
    for (const char* k : {"cl_prime_uniform", "cm_le_prime_uniform", "cm_c4_prime_uniform"}) {
      columns.push_back(k);
      units[k] = "1";
    }
  const bool viscous = c.value->viscous.has_value();
  if (viscous) add_viscous_columns(columns, units);

  const double sf = solver::to_metres_per_second(w.speed);
  const std::size_t nx = plan.x.size();
  json rows = json::array();
  std::vector<solve_status> statuses;
  std::vector<std::string> messages;
  std::vector<bool> converged;
  for (std::size_t k = 0; k < t.rows.size(); ++k) {
    const solver::crossing_row& r = t.rows[k];
    const std::size_t a = nx ? k / nx : 0;
    const auto s = static_cast<std::size_t>(r.station);
    const bool ok = has_numbers(r.status);
    auto computed = [&](double v) { return ok ? number_or_null(v) : json(nullptr); };
    json row = json::array();
    row.push_back(a < plan.altitudes_given.size() ? json(plan.altitudes_given[a]) : number_or_null(r.altitude));
    row.push_back(r.station);
    row.push_back(s < plan.x_given.size() ? json(plan.x_given[s]) : number_or_null(r.x));
    for (double v : {in_units(r.wind.u, sf), in_units(r.wind.w, sf), r.local_speed, r.flow_angle_deg, r.cl_prime,
                     r.cm_le_prime, r.cm_c4_prime, r.cl, r.cd, r.cm_le, r.cm_c4})
      row.push_back(computed(v));
    row.push_back(ok && r.converged);
    const std::string message = pointer_message(r.message);
    row.push_back(solver::to_string(r.status));
    row.push_back(message);
    if (compare) {
      const solver::crossing_row* u = k < cmp.rows.size() ? &cmp.rows[k] : nullptr;
      const bool uok = u && has_numbers(u->status);
      for (double v : {u ? u->cl_prime : 0.0, u ? u->cm_le_prime : 0.0, u ? u->cm_c4_prime : 0.0})
        row.push_back(uok ? number_or_null(v) : json(nullptr));
    }
    if (viscous) push_viscous_cells(row, r.viscous, ok);
    rows.push_back(std::move(row));
    statuses.push_back(r.status);
    messages.push_back(message);
    converged.push_back(ok && r.converged);
  }
  json table = {{"columns", std::move(columns)}, {"units", std::move(units)}, {"rows", std::move(rows)}};
  run_outcome out = sweep_outcome("flight", std::move(table), statuses, messages, converged, c.normalized);
  // The crossing knows when nothing could be prepared, even for one row.
  if (t.status != solve_status::ok && t.status != out.status) {
    out.status = t.status;
    out.message = pointer_message(t.message);
    out.result["status"] = solver::to_string(t.status);
    out.result["message"] = out.message;
  }
  return out;
}

// Shortest text that round-trips (17 significant digits at most).
// Magnitudes below this are printed as 0: every table value (coefficients of
// order 1e-3..10, angles in degrees, positions and winds in the case's units)
// is far above it, and the sums behind a coefficient leave residues of about
// n_panels * 1e-16 (Cl = -1.4e-15 for a symmetric section at 0 deg).
constexpr double csv_round_off = 1e-12;

std::string csv_number(const json& v) {
  if (v.is_number_integer()) return v.dump();
  const double d = v.get<double>();
  if (!std::isfinite(d)) return {};
  if (std::abs(d) < csv_round_off) return "0";
  char buf[40];
  auto r = std::to_chars(buf, buf + sizeof buf, d);
  return r.ec == std::errc() ? std::string(buf, r.ptr) : std::string();
}

std::string csv_field(const json& v) {
  if (v.is_null()) return {};
  if (v.is_boolean()) return v.get<bool>() ? "true" : "false";
  if (v.is_number()) return csv_number(v);
  const std::string s = v.is_string() ? v.get<std::string>() : v.dump(-1, ' ', false, json::error_handler_t::replace);
  if (s.find_first_of(",\"\r\n") == std::string::npos) return s;
  std::string out = "\"";
  for (char ch : s) {
    if (ch == '"') out += '"';
    out += ch;
  }
  return out + "\"";
}

}  // namespace

run_outcome run_case(const parsed_case& c, const run_control& control) {
  if (!c.value || !c.errors.empty()) {
    run_outcome out;
    out.status = solve_status::bad_input;
    out.message = c.errors.empty() ? std::string("the case was not parsed") : summarize(c.errors);
    out.converged = false;
    out.result = json::object();
    return out;
  }
  try {
    switch (c.kind) {
      case case_kind::single: return run_single(c, control);
      case case_kind::station:
        if (c.wind) return run_station(c, control);
        break;
      case case_kind::polar: return run_polar(c, control);
      case case_kind::flight:
        if (c.wind) return run_flight(c, control);
        break;
    }
    run_outcome out;
    out.status = solve_status::bad_input;
    out.message = "the case has no wind field";
    out.converged = false;
    out.result = json::object();
    return out;
  } catch (const std::exception& e) {
    // The solver reports failures as statuses; an exception here is a bug or
    // memory exhaustion. Report it as a failed run rather than crash a worker.
    run_outcome out;
    out.status = solve_status::bad_input;
    out.message = std::string("internal error: ") + e.what();
    out.converged = false;
    out.result = json::object();
    return out;
  }
}

std::string table_to_csv(const json& table) {
  if (!table.is_object()) return {};
  auto cols = table.find("columns");
  auto rows = table.find("rows");
  if (cols == table.end() || rows == table.end() || !cols->is_array() || !rows->is_array()) return {};
  std::string out;
  auto line = [&](const json& values) {
    bool first = true;
    for (const auto& v : values) {
      if (!first) out += ',';
      first = false;
      out += csv_field(v);
    }
    out += "\r\n";
  };
  line(*cols);
  for (const auto& r : *rows)
    if (r.is_array()) line(r);
  return out;
}

namespace {

// One line of a case's scalar members: "speed 1, shear 0.5"; nested objects
// by their type (and a grid by its size), long arrays left out.
std::string members_text(const json& o) {
  std::string out;
  auto add = [&](const std::string& part) { out += (out.empty() ? "" : ", ") + part; };
  for (auto it = o.begin(); it != o.end(); ++it) {
    const json& v = it.value();
    if (it.key() == "type") continue;
    if (v.is_number() || v.is_string() || v.is_boolean()) {
      add(it.key() + " " + (v.is_string() ? v.get<std::string>() : v.is_boolean() ? v.dump() : csv_number(v)));
    } else if (v.is_object() && v.contains("type") && v["type"].is_string()) {
      std::string t = it.key() + " " + v["type"].get<std::string>();
      if (v.contains("nx") && v.contains("nz")) t += " " + v["nx"].dump() + " x " + v["nz"].dump() + " nodes";
      if (v.contains("id") && v["id"].is_string()) t += " " + v["id"].get<std::string>();
      add(t);
    } else if (v.is_object()) {
      std::string inner;
      for (auto m = v.begin(); m != v.end(); ++m)
        if (m.value().is_number() || m.value().is_string())
          inner += (inner.empty() ? "" : " ") + m.key() + " " +
                   (m.value().is_string() ? m.value().get<std::string>() : csv_number(m.value()));
      if (!inner.empty()) add(it.key() + " (" + inner + ")");
    }
  }
  return out;
}

std::string airfoil_text(const json& a) {
  const std::string type = a.value("type", std::string());
  if (a.contains("code") && a["code"].is_string()) return "NACA " + a["code"].get<std::string>();
  if (type == "naca4")
    return "NACA 4-digit, camber " + csv_number(a.value("camber", json(0.0))) + " at " +
           csv_number(a.value("camber_position", json(0.0))) + ", thickness " + csv_number(a.value("thickness", json(0.0)));
  if (type == "joukowski") return "Joukowski, " + members_text(a);
  if (a.contains("name") && a["name"].is_string() && !a["name"].get<std::string>().empty())
    return a["name"].get<std::string>() + " (coordinates)";
  return type;
}

// One comment line: no line breaks inside.
std::string comment(const std::string& text) {
  std::string out = "# ";
  for (char ch : text) out += (ch == '\r' || ch == '\n') ? ' ' : ch;
  return out + "\r\n";
}

}  // namespace

std::string sweep_csv(const json& result) {
  if (!result.is_object() || !result.contains("table")) return {};
  const json& table = result["table"];
  if (result.value("kind", std::string()) != "polar" || !table.is_object() || !table.contains("columns"))
    return table_to_csv(table);
  static const std::pair<const char*, const char*> labels[] = {
      {"alpha_deg", "alpha (deg)"},      {"cl", "Cl"},
      {"cd", "Cd"},                      {"cm_le", "Cm_le"},
      {"cm_c4", "Cm_c/4"},               {"cl_prime", "Cl' (V_air)"},
      {"cm_le_prime", "Cm_le' (V_air)"}, {"cm_c4_prime", "Cm_c/4' (V_air)"},
      {"local_speed", "q (V_air)"},      {"flow_angle_deg", "theta (deg)"}};
  json labelled = table;
  for (auto& col : labelled["columns"])
    for (auto [name, label] : labels)
      if (col.is_string() && col.get<std::string>() == name) col = label;

  const json& c = result.value("case", json::object());
  std::string out = comment("shearfoil " + std::string(version()) + " polar");
  if (c.contains("airfoil") && c["airfoil"].is_object()) out += comment("airfoil: " + airfoil_text(c["airfoil"]));
  if (c.contains("upper_panels") && c.contains("lower_panels"))
    out += comment("panels: " + csv_field(c.value("panels", json(nullptr))) + " (" + csv_field(c["upper_panels"]) +
                   " upper, " + csv_field(c["lower_panels"]) + " lower), control point " +
                   csv_field(c.value("control_point", json(nullptr))));
  if (c.contains("onset") && c["onset"].is_object())
    out += comment("onset: " + c["onset"].value("type", std::string()) + ", " + members_text(c["onset"]));
  if (c.contains("draft") && c["draft"].is_object())
    out += comment("draft: " + c["draft"].value("type", std::string()) + ", " + members_text(c["draft"]));
  if (c.contains("viscous") && c["viscous"].is_object()) out += comment("viscous: " + members_text(c["viscous"]));
  else out += comment("viscous: none (inviscid; Cd is the surface-pressure integral)");
  out += comment("Cl, Cd normal to and along the headwind; Cm_le about the leading edge, Cm_c/4 about (0.25, 0); "
                 "nose-up positive");
  return out + table_to_csv(labelled);
}

}  // namespace shearfoil::contract
