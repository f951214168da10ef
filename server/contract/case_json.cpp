// A case document to solver types: the checks the case schema cannot
// express (airfoil geometry, panel counts, the grid domain, wind-field onsets
// and sweeps), the conversion to solver::solve_case with every default filled
// in (the schema's defaults, then those that depend on the case's units), and
// parse_case, which runs the schema check first (schema_check.hpp).
#include "contract/case_json.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "contract/dat_file.hpp"
#include "contract/detail.hpp"
#include "contract/viscous_json.hpp"
#include "contract/wind_field.hpp"
#include "shearfoil/solver/geometry.hpp"

namespace shearfoil::contract {
namespace {

using json = nlohmann::json;
using detail::diag;
using detail::tokens;
using detail::has_type;
using detail::number_text;
using detail::printable;
using detail::value_text;

constexpr double max_coordinate = 1e6;  // as in the schema's "point"

std::size_t distinct_points(std::vector<solver::vec2> points) {
  std::sort(points.begin(), points.end(),
            [](const solver::vec2& a, const solver::vec2& b) { return a.x < b.x || (a.x == b.x && a.y < b.y); });
  auto last = std::unique(points.begin(), points.end(),
                          [](const solver::vec2& a, const solver::vec2& b) { return a.x == b.x && a.y == b.y; });
  return static_cast<std::size_t>(last - points.begin());
}

solver::vec2 to_vec2(const json& a) { return {a.at(0).get<double>(), a.at(1).get<double>()}; }

solver::naca_trailing_edge trailing_edge_of(const json& airfoil) {
  return airfoil.value("trailing_edge", "standard_closed") == "closed_form"
             ? solver::naca_trailing_edge::closed_form
             : solver::naca_trailing_edge::standard_closed;
}

// Checks what the schema cannot express, on the schema-valid `document`, and
// builds the airfoil. `normalized` has the defaults filled in.
std::optional<solver::airfoil> check_airfoil(const json& document, const json& normalized, std::vector<diag>& out) {
  const json& given = document.at("airfoil");
  const json& a = normalized.at("airfoil");
  const std::string type = a.at("type").get<std::string>();
  if (type == "naca4") {
    solver::naca4 n;
    n.trailing_edge = trailing_edge_of(a);
    if (a.contains("code")) {
      const std::string code = a.at("code").get<std::string>();
      const int m = code[0] - '0', p = code[1] - '0', t = (code[2] - '0') * 10 + (code[3] - '0');
      if (t == 0) {
        out.push_back({{"airfoil", "code"}, "the thickness digits (the last two) must not be 00"});
        return std::nullopt;
      }
      if (m > 0 && p == 0) {
        out.push_back({{"airfoil", "code"},
                       "a cambered section (first digit > 0) needs a camber position (second digit) of 1 to 9"});
        return std::nullopt;
      }
      n.camber = m / 100.0;
      n.camber_position = m > 0 ? p / 10.0 : 0.0;
      n.thickness = t / 100.0;
    } else {
      n.camber = a.at("camber").get<double>();
      n.camber_position = a.at("camber_position").get<double>();
      n.thickness = a.at("thickness").get<double>();
      if (n.camber > 0 && !(n.camber_position > 0)) {
        out.push_back({{"airfoil", "camber_position"}, "must be > 0 when camber > 0"});
        return std::nullopt;
      }
    }
    return n;
  }
  if (type == "naca5") {
    // "LPQTT": design lift 0.15 L, camber position P, Q = 1 reflexed, thickness TT %.
    const std::string code = a.at("code").get<std::string>();
    solver::naca5 n;
    n.trailing_edge = trailing_edge_of(a);
    n.design_lift = code[0] - '0';
    n.camber_position = code[1] - '0';
    n.reflexed = code[2] == '1';
    n.thickness = ((code[3] - '0') * 10 + (code[4] - '0')) / 100.0;
    solver::naca5_constants k;
    std::string why = code[2] > '1' ? std::string("the third digit must be 0 (standard mean line) or 1 (reflexed)")
                                    : solver::naca5_mean_line(n, k);
    if (why.empty() && n.thickness == 0.0) why = "the thickness digits (the last two) must not be 00";
    if (!why.empty()) {
      out.push_back({{"airfoil", "code"}, why});
      return std::nullopt;
    }
    return n;
  }
  if (type == "joukowski") {
    solver::joukowski j;
    j.center = to_vec2(a.at("center"));
    j.radius = a.at("radius").get<double>();
    const double offset = std::hypot(j.center.x, j.center.y);
    if (!(offset < j.radius)) {
      tokens where = given.contains("radius") || !given.contains("center") ? tokens{"airfoil", "radius"}
                                                                         : tokens{"airfoil", "center"};
      out.push_back({where, "the circle must enclose the origin: radius " + number_text(j.radius) +
                                " must exceed |center| = " + number_text(offset)});
      return std::nullopt;
    }
    return j;
  }
  // coordinates
  solver::coordinates c;
  if (a.contains("points")) {
    for (const auto& p : a.at("points")) c.points.push_back(to_vec2(p));
    if (distinct_points(c.points) < 3) {
      out.push_back({{"airfoil", "points"}, "must contain at least 3 distinct points"});
      return std::nullopt;
    }
    return c;
  }
  dat_airfoil dat = parse_dat(a.at("dat").get<std::string>());
  if (!dat.error.empty()) {
    out.push_back({{"airfoil", "dat"}, dat.error});
    return std::nullopt;
  }
  for (const auto& p : dat.points) {
    if (std::abs(p.x) > max_coordinate || std::abs(p.y) > max_coordinate) {
      out.push_back({{"airfoil", "dat"}, "coordinates must be between -1000000 and 1000000"});
      return std::nullopt;
    }
  }
  if (distinct_points(dat.points) < 3) {
    out.push_back({{"airfoil", "dat"}, "must contain at least 3 distinct points"});
    return std::nullopt;
  }
  c.points = std::move(dat.points);
  return c;
}

// The panel split: upper_panels/lower_panels when given (their sum checked
// against the memory limit and against panels), else panels split evenly.
// Rewrites the three properties of `normalized` to agree.
std::optional<solver::paneling> check_panels(const json& document, json& normalized, std::vector<diag>& out) {
  solver::paneling p;
  p.control_point = normalized.at("control_point").get<double>();
  if (document.contains("upper_panels")) {
    p.upper = document.at("upper_panels").get<int>();
    p.lower = document.at("lower_panels").get<int>();
    const int sum = p.upper + p.lower;
    if (sum > 2000) {
      out.push_back({{"upper_panels"}, "upper_panels + lower_panels must be ≤ 2000 (is " + std::to_string(sum) + ")"});
      return std::nullopt;
    }
    if (document.contains("panels") && document.at("panels").get<int>() != sum) {
      out.push_back({{"panels"}, "must equal upper_panels + lower_panels = " + std::to_string(sum) +
                                     " (or be left out)"});
      return std::nullopt;
    }
    if (sum % 2 == 0) normalized["panels"] = sum;
    else normalized.erase("panels");
  } else {
    const int n = normalized.at("panels").get<int>();
    p.upper = p.lower = n / 2;
    normalized["upper_panels"] = p.upper;
    normalized["lower_panels"] = p.lower;
  }
  return p;
}

// The grid square must hold the airfoil (leading edge at the origin,
// trailing edge at (1, 0)) with a quarter-chord margin on every side, the
// same rule as solver::validate.
bool check_domain(const json& document, const json& normalized, std::vector<diag>& out) {
  const json& dom = normalized.at("domain");
  const double size = dom.at("size").get<double>();
  const solver::vec2 center = to_vec2(dom.at("center"));
  const double half = 0.5 * size;
  if (!(center.x - half > -0.25 || center.x + half < 1.25 || std::abs(center.y) > half - 0.25)) return true;
  const json& given = document.contains("domain") ? document.at("domain") : json::object();
  tokens where = given.contains("size") ? tokens{"domain", "size"}
                 : given.contains("center") ? tokens{"domain", "center"}
                                            : tokens{"domain"};
  out.push_back({where, "the square must contain the airfoil with a quarter-chord margin (x from -0.25 to 1.25, "
                        "y from -0.25 to 0.25); size " + number_text(size) + " centred at [" +
                            number_text(center.x) + ", " + number_text(center.y) + "] spans x from " +
                            number_text(center.x - half) + " to " + number_text(center.x + half) +
                            ", y from " + number_text(center.y - half) + " to " + number_text(center.y + half)});
  return false;
}

solver::headwind onset_of(const json& o) {
  const std::string type = o.at("type").get<std::string>();
  const double speed = o.at("speed").get<double>();
  if (type == "linear_shear") return solver::linear_shear{speed, o.at("shear").get<double>()};
  if (type == "gaussian")
    return solver::gaussian_jet{speed, o.at("amplitude").get<double>(), o.at("width").get<double>()};
  return solver::uniform_flow{speed};
}

solver::draft draft_of(const json& d) {
  solver::draft out;
  const std::string type = d.at("type").get<std::string>();
  out.shape = type == "linear"     ? solver::draft_shape::linear
              : type == "gaussian" ? solver::draft_shape::gaussian
              : type == "cosine"   ? solver::draft_shape::cosine
              : type == "sine"     ? solver::draft_shape::sine
                                   : solver::draft_shape::uniform;
  out.speed = d.at("speed").get<double>();
  out.shear = d.value("shear", 0.0);
  out.amplitude = d.value("amplitude", 0.0);
  out.width = d.value("width", 1.0);
  out.downward = d.value("direction", "down") != "up";
  return out;
}

// JSON Schema (draft 6 on) counts 100.0 as an integer; valijson does not. A
// copy of the document with every integral float (|v| <= 2^53) stored as an
// integer makes "panels": 100.0 acceptable, as the standard says. Iterative,
// so a deeply nested document cannot exhaust the stack.
json integral_floats_as_integers(const json& document) {
  json copy = document;
  std::vector<json*> stack{&copy};
  while (!stack.empty()) {
    json* v = stack.back();
    stack.pop_back();
    if (v->is_number_float()) {
      const double d = v->get<double>();
      if (std::isfinite(d) && d == std::floor(d) && std::abs(d) <= 9007199254740992.0)
        *v = static_cast<std::int64_t>(d);
    } else if (v->is_structured()) {
      for (auto& child : *v) stack.push_back(&child);
    }
  }
  return copy;
}

// ---------------------------------------------------------------- wind fields and sweeps

// A value given in the case's units (SI default `si`, e.g. 250 ft as 76.2 m)
// written into `obj[key]` unless present: exactly the default when the unit
// is the one it is stated in, converted otherwise.
void default_in_units(json& obj, const char* key, double value_m, double value_ft, bool feet) {
  if (!obj.contains(key)) obj[key] = feet ? value_ft : value_m;
}

double metres(const json& v, double factor) { return v.get<double>() * factor; }

// solver messages "microburst.radius: must be > 0" -> (radius, rule).
std::pair<std::string, std::string> split_solver_message(const std::string& m) {
  auto colon = m.find(": ");
  std::string field = colon == std::string::npos ? std::string() : m.substr(0, colon);
  std::string rule = colon == std::string::npos ? m : m.substr(colon + 2);
  if (auto dot = field.rfind('.'); dot != std::string::npos) field = field.substr(dot + 1);
  return {field, rule};
}

// The wind_field onset of a schema-valid, default-filled case: fills the
// unit-dependent defaults into `onset` (the normalized onset) and builds the
// SI wind model. Appends errors (at /onset/...) instead when it cannot.
std::optional<wind_onset> check_wind_onset(json& onset, const wind_field_resolver& resolver, std::vector<diag>& out) {
  wind_onset w;
  const json& units = onset.at("units");
  w.length_name = units.at("length").get<std::string>();
  w.speed_name = units.at("speed").get<std::string>();
  detail::length_unit_of(w.length_name, w.length);
  detail::speed_unit_of(w.speed_name, w.speed);
  const bool feet = w.length == solver::length_unit::ft;
  const double lf = solver::to_metres(w.length), sf = solver::to_metres_per_second(w.speed);
  // Speeds stated in m/s, converted to the case's speed unit for the echo.
  auto speed_default = [&](json& obj, const char* key, double mps) {
    if (obj.contains(key)) return;
    if (w.speed == solver::speed_unit::m_per_s) obj[key] = mps;
    else obj[key] = mps / sf;
  };

  default_in_units(onset, "chord", 3.048, 10.0, feet);
  speed_default(onset, "airspeed", 100.0);
  json& st = onset["station"];
  if (!st.is_object()) st = json::object();
  default_in_units(st, "x", 0.0, 0.0, feet);
  default_in_units(st, "altitude", 76.2, 250.0, feet);
  w.chord = metres(onset.at("chord"), lf);
  w.airspeed = onset.at("airspeed").get<double>() * sf;
  w.station_x_given = st.at("x").get<double>();
  w.station_altitude_given = st.at("altitude").get<double>();
  w.station = {w.station_x_given * lf, w.station_altitude_given * lf};
  w.direction = onset.at("direction").get<std::string>() == "-x" ? -1 : +1;
  w.rule = onset.at("interpolation").get<std::string>() == "four_corner" ? solver::interpolation::four_corner
                                                                          : solver::interpolation::bilinear;
  w.model_kind = onset.at("model").get<std::string>() == "uniform_center" ? solver::station_model::uniform_center
                                                                           : solver::station_model::rotational;

  json& field = onset["field"];
  const std::string type = field.at("type").get<std::string>();
  if (type == "microburst") {
    const solver::microburst_targets d{};
    auto length_default = [&](const char* key, double m) {
      if (!field.contains(key)) field[key] = feet ? m / solver::metres_per_foot : m;
    };
    length_default("radius", d.radius);
    speed_default(field, "max_outflow", d.max_outflow);
    length_default("max_outflow_altitude", d.max_outflow_altitude);
    length_default("outflow_depth", d.outflow_depth);
    length_default("x_center", d.x_center);
    solver::microburst_targets t;
    t.radius = metres(field.at("radius"), lf);
    t.max_outflow = field.at("max_outflow").get<double>() * sf;
    t.max_outflow_altitude = metres(field.at("max_outflow_altitude"), lf);
    t.outflow_depth = metres(field.at("outflow_depth"), lf);
    t.x_center = metres(field.at("x_center"), lf);
    try {
      w.model = std::make_shared<const solver::wind_model>(solver::make_microburst(t));
    } catch (const std::exception& e) {
      auto [name, rule] = split_solver_message(e.what());
      if (name.empty() || !field.contains(name)) name = "max_outflow_altitude";
      if (name == "max_outflow_altitude") rule = "must be below outflow_depth (" + value_text(field.at("outflow_depth")) + ")";
      out.push_back({{"onset", "field", name}, rule});
      return std::nullopt;
    }
  } else {
    solver::gridded_wind g;
    if (type == "grid") {
      std::vector<field_error> errors;
      detail::check_grid_members(field, "/onset/field", errors);
      for (auto& e : errors) {
        tokens path;
        for (std::size_t a = 1; a <= e.pointer.size();) {
          std::size_t b = e.pointer.find('/', a);
          if (b == std::string::npos) b = e.pointer.size();
          path.push_back(e.pointer.substr(a, b - a));
          a = b + 1;
        }
        out.push_back({path, e.message});
      }
      if (!errors.empty()) return std::nullopt;
      g = detail::grid_of(field);
      g.convert_to_si(w.length, w.speed);
    } else {  // stored
      const std::string id = field.at("id").get<std::string>();
      if (!resolver) {
        out.push_back({{"onset", "field", "id"}, "stored wind fields need the service"});
        return std::nullopt;
      }
      std::optional<json> stored;
      try {
        stored = resolver(id);
      } catch (const std::exception& e) {
        out.push_back({{"onset", "field", "id"}, "the wind field could not be read: " + printable(e.what(), 200)});
        return std::nullopt;
      }
      if (!stored) {
        out.push_back({{"onset", "field", "id"}, "no wind field with this id"});
        return std::nullopt;
      }
      parsed_windfield doc = parse_windfield(*stored);
      if (!doc.errors.empty()) {
        out.push_back({{"onset", "field", "id"}, "the stored wind field is not usable: " + summarize(doc.errors)});
        return std::nullopt;
      }
      g = gridded_wind_from_document(doc.normalized);
    }
    if (std::string e = g.validate(); !e.empty()) {
      out.push_back({{"onset", "field"}, e});
      return std::nullopt;
    }
    w.grid_bounds = std::array<double, 4>{g.x0, g.x0 + (g.nx - 1) * g.dx, g.z0, g.z0 + (g.nz - 1) * g.dz};
    w.model = std::make_shared<const solver::wind_model>(std::move(g));
  }
  w.extrapolate = onset.value("extrapolation", "none") == "edge";
  return w;
}

// A length in metres as the case states lengths: "150 ft" (6 significant digits).
std::string length_text(double metres, const wind_onset& w) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.6g", metres / solver::to_metres(w.length) + 0.0);
  return std::string(buf) + " " + w.length_name;
}

// Whether v (m) lies in [lo, hi] (m), within round-off of the extent.
bool within(double v, double lo, double hi) {
  const double slack = 1e-9 * std::max({1.0, std::abs(lo), std::abs(hi)});
  return v >= lo - slack && v <= hi + slack;
}

// The rules every station of a wind-field case must meet before anything is
// solved: its computational square stays above the ground (any field), and the
// station itself lies inside a gridded field unless extrapolation is "edge".
// `at` is the pointer of the station's x and of its altitude.
void check_station(const json& normalized, const wind_onset& w, double x_m, double z_m, const tokens& x_at,
                   const tokens& z_at, std::vector<diag>& out) {
  const json& dom = normalized.at("domain");
  const double half = 0.5 * dom.at("size").get<double>(), center_y = dom.at("center").at(1).get<double>();
  const double bottom = z_m + (center_y - half) * w.chord;
  if (bottom < -1e-9 * w.chord)
    out.push_back({z_at, "the computational square reaches " + length_text(-bottom, w) +
                             " below the ground at altitude " + length_text(z_m, w) + " (its lower edge is " +
                             length_text(z_m - bottom, w) + " below the station: domain.size " +
                             number_text(2 * half) + " chords of " + length_text(w.chord, w) +
                             "); fly higher or use a smaller domain.size"});
  if (!w.grid_bounds || w.extrapolate) return;
  const auto& b = *w.grid_bounds;
  const std::string advice = "; keep it inside the grid, or set /onset/extrapolation to \"edge\" to hold the edge "
                             "winds beyond it";
  if (!within(x_m, b[0], b[1]))
    out.push_back({x_at, "x = " + length_text(x_m, w) + " is outside the wind field's grid (x from " +
                             length_text(b[0], w) + " to " + length_text(b[1], w) + ")" + advice});
  if (!within(z_m, b[2], b[3]))
    out.push_back({z_at, "altitude " + length_text(z_m, w) + " is outside the wind field's grid (altitude from " +
                             length_text(b[2], w) + " to " + length_text(b[3], w) + ")" + advice});
}

// Every station of a station case, wind-field polar or flight.
void check_stations(const json& normalized, const wind_onset& w, case_kind kind, const sweep_plan& plan,
                    std::vector<diag>& out) {
  if (kind != case_kind::flight) {
    check_station(normalized, w, w.station.x, w.station.altitude, {"onset", "station", "x"},
                  {"onset", "station", "altitude"}, out);
    if (kind == case_kind::station && out.empty()) {
      // One station, one attitude: its square is known now.
      solver::domain square;
      const json& dom = normalized.at("domain");
      square.size = dom.at("size").get<double>();
      square.center = to_vec2(dom.at("center"));
      const std::string e =
          square_outside_grid(w, square, w.station.x, w.station.altitude, normalized.at("alpha_deg").get<double>());
      if (!e.empty()) out.push_back({{"domain", "size"}, e});
    }
    return;
  }
  const json& x = normalized.at("sweep").at("x");
  for (std::size_t i = 0; i < plan.x.size(); ++i) {
    // A range is checked at its ends (the stations between lie between them).
    if (x.is_object() && i != 0 && i + 1 != plan.x.size()) continue;
    tokens x_at = x.is_array() ? tokens{"sweep", "x", std::to_string(i)}
                               : tokens{"sweep", "x", i == 0 ? "from" : "to"};
    for (std::size_t a = 0; a < plan.altitudes.size(); ++a) {
      std::vector<diag> found;
      check_station(normalized, w, plan.x[i], plan.altitudes[a], x_at, {"sweep", "altitudes", std::to_string(a)},
                    found);
      for (auto& d : found)
        if (std::none_of(out.begin(), out.end(), [&](const diag& o) { return o.path == d.path; }))
          out.push_back(std::move(d));
    }
  }
}

// The angles of a polar: a list, or from..to by step (to included when it
// lands on a step within 1e-9 step). The step is a magnitude: to < from gives
// a descending sweep from, from - step, ... as XFOIL's ASEQ 10 0 1 does.
std::optional<std::vector<double>> polar_angles(const json& a, std::vector<diag>& out) {
  std::vector<double> alphas;
  if (a.is_array()) {
    for (const auto& v : a) alphas.push_back(v.get<double>());
    return alphas;
  }
  const double from = a.at("from").get<double>(), to = a.at("to").get<double>(), step = a.at("step").get<double>();
  const double direction = to < from ? -1.0 : 1.0;
  const double steps = std::floor(std::abs(to - from) / step + 1e-9);
  if (steps + 1 > 721) {
    out.push_back({{"sweep", "alpha_deg", "step"},
                   "gives " + number_text(steps + 1) + " angles from " + value_text(a.at("from")) + " to " +
                       value_text(a.at("to")) + "; at most 721"});
    return std::nullopt;
  }
  const int n = static_cast<int>(steps) + 1;
  for (int i = 0; i < n; ++i) alphas.push_back(from + direction * i * step);
  if (std::abs(alphas.back() - to) <= 1e-9 * step) alphas.back() = to;
  return alphas;
}

// The flight path: x as a list or {from, to, count}, converted to m.
void flight_path(const json& sweep, double lf, sweep_plan& plan) {
  const json& x = sweep.at("x");
  if (x.is_array()) {
    for (const auto& v : x) plan.x_given.push_back(v.get<double>());
  } else {
    const double from = x.at("from").get<double>(), to = x.at("to").get<double>();
    const int count = x.at("count").get<int>();
    for (int i = 0; i < count; ++i)
      plan.x_given.push_back(count == 1 ? from : i + 1 == count ? to : from + (to - from) * i / (count - 1));
  }
  for (const auto& v : sweep.at("altitudes")) plan.altitudes_given.push_back(v.get<double>());
  for (double v : plan.x_given) plan.x.push_back(v * lf);
  for (double v : plan.altitudes_given) plan.altitudes.push_back(v * lf);
  plan.compare_uniform = sweep.at("compare_uniform").get<bool>();
}
}  // namespace

std::string square_outside_grid(const wind_onset& w, const solver::domain& square, double x_m, double z_m,
                                double alpha_deg) {
  if (!w.grid_bounds || w.extrapolate || w.model_kind == solver::station_model::uniform_center) return {};
  // The square in the path frame: turned by the attitude for the rotational
  // model over the grid (its nodes are sampled), axis-aligned corners for the
  // four-corner rule (eq. 4.7).
  const double a = alpha_deg * std::numbers::pi / 180.0;
  const double turn = w.rule == solver::interpolation::four_corner ? 1.0 : std::abs(std::cos(a)) + std::abs(std::sin(a));
  const double reach = 0.5 * square.size * w.chord * turn;
  const auto& b = *w.grid_bounds;
  const double x_lo = x_m - reach, x_hi = x_m + reach, z_lo = z_m - reach, z_hi = z_m + reach;
  std::string beyond;
  if (!within(x_lo, b[0], b[1])) beyond = "x = " + length_text(x_lo, w);
  else if (!within(x_hi, b[0], b[1])) beyond = "x = " + length_text(x_hi, w);
  else if (!within(z_lo, b[2], b[3])) beyond = "altitude " + length_text(z_lo, w);
  else if (!within(z_hi, b[2], b[3])) beyond = "altitude " + length_text(z_hi, w);
  if (beyond.empty()) return {};
  return "the computational square around the station (x = " + length_text(x_m, w) + ", altitude " +
         length_text(z_m, w) + ", " + length_text(reach, w) + " each way at this attitude) reaches " + beyond +
         ", outside the wind field's grid (x from " + length_text(b[0], w) + " to " + length_text(b[1], w) +
         ", altitude " + length_text(b[2], w) + " to " + length_text(b[3], w) +
         "); use a smaller domain.size, keep the station farther inside, or set /onset/extrapolation to \"edge\"";
}

std::string pointer_message(const std::string& message) {
  // The leading "name.sub: " of a solver message, when it is one.
  std::size_t end = 0;
  while (end < message.size() && (std::islower(static_cast<unsigned char>(message[end])) || message[end] == '_' ||
                                  message[end] == '.' || std::isdigit(static_cast<unsigned char>(message[end]))))
    ++end;
  if (end == 0 || end + 1 >= message.size() || message[end] != ':' || message[end + 1] != ' ') return message;
  std::string name = message.substr(0, end), rest = message.substr(end + 2);
  static const std::pair<const char*, const char*> renamed[] = {
      {"station", "onset/station"},     {"chord", "onset/chord"},       {"airspeed", "onset/airspeed"},
      {"direction", "onset/direction"}, {"microburst", "onset/field"},  {"wind_field", "onset/field"}};
  std::string pointer = name;
  for (auto [from, to] : renamed) {
    const std::string f = from;
    if (name == f || name.starts_with(f + ".")) {
      pointer = to + name.substr(f.size());
      if (f == "wind_field") pointer = to;  // size, origin: the grid as a whole
      break;
    }
  }
  std::replace(pointer.begin(), pointer.end(), '.', '/');
  const std::string gives = "local wind gives ";
  if (rest.starts_with(gives)) rest = gives + pointer_message(rest.substr(gives.size()));
  return "/" + pointer + ": " + rest;
}

const char* to_string(case_kind kind) {
  switch (kind) {
    case case_kind::single: return "single";
    case case_kind::station: return "station";
    case case_kind::polar: return "polar";
    case case_kind::flight: return "flight";
  }
  return "single";
}

parsed_case parse_case(const json& submitted, const wind_field_resolver& resolver) {
  parsed_case result;
  const json document = integral_floats_as_integers(submitted);
  std::vector<diag> diags = detail::explain_case(document);
  if (!diags.empty()) {
    result.errors = detail::field_errors_of(diags);
    return result;
  }

  json normalized = document;
  const bool wind = has_type(document.at("onset"), "wind_field");
  if (wind) {
    // The seed's 50-chord square is the default with a wind field.
    json& dom = normalized["domain"];
    if (!dom.is_object()) dom = json::object();
    if (!dom.contains("size")) dom["size"] = 50;
  }
  detail::fill_case_defaults(normalized);

  solver::solve_case c;
  auto shape = check_airfoil(document, normalized, diags);
  auto panels = check_panels(document, normalized, diags);
  check_domain(document, normalized, diags);
  std::optional<wind_onset> onset_wind;
  if (wind) {
    if (document.contains("draft"))
      diags.push_back({{"draft"}, "is not allowed with a wind_field onset (the field carries its own vertical wind)"});
    onset_wind = check_wind_onset(normalized["onset"], resolver, diags);
  }
  if (normalized.at("datum").is_object() && (wind || document.contains("draft")))
    diags.push_back({{"datum"}, "a stated height needs a headwind without a draft (drafts and wind fields are "
                                "transported from the square's inflow edge)"});
  sweep_plan plan;
  case_kind kind = wind ? case_kind::station : case_kind::single;
  if (normalized.contains("sweep")) {
    const json& sw = normalized.at("sweep");
    if (sw.at("type").get<std::string>() == "polar") {
      kind = case_kind::polar;
      if (auto a = polar_angles(sw.at("alpha_deg"), diags)) plan.alphas_deg = std::move(*a);
    } else {
      kind = case_kind::flight;
      if (!wind) {
        diags.push_back({{"sweep", "type"}, "a flight sweep needs a wind_field onset"});
      } else {
        const solver::length_unit lu =
            normalized.at("onset").at("units").at("length").get<std::string>() == "ft" ? solver::length_unit::ft
                                                                                       : solver::length_unit::m;
        flight_path(sw, solver::to_metres(lu), plan);
        const std::size_t total = plan.x.size() * plan.altitudes.size();
        if (total > 2000)
          diags.push_back({{"sweep"}, "at most 2000 stations x altitudes in all (" + std::to_string(plan.x.size()) +
                                          " x " + std::to_string(plan.altitudes.size()) + " = " +
                                          std::to_string(total) + ")"});
      }
    }
  }
  if (diags.empty() && onset_wind) check_stations(normalized, *onset_wind, kind, plan, diags);
  if (!diags.empty()) {
    result.errors = detail::field_errors_of(diags);
    return result;
  }
  c.shape = std::move(*shape);
  c.panels = *panels;
  c.alpha_deg = normalized.at("alpha_deg").get<double>();
  if (!wind) c.onset = onset_of(normalized.at("onset"));
  if (normalized.contains("draft")) c.vertical_draft = draft_of(normalized.at("draft"));
  const json& dom = normalized.at("domain");
  c.grid_domain.size = dom.at("size").get<double>();
  c.grid_domain.grid = dom.at("grid").get<int>();
  c.grid_domain.center = to_vec2(dom.at("center"));
  const json& it = normalized.at("iteration");
  c.iterate.max = it.at("max").get<int>();
  c.iterate.tolerance = it.at("tolerance").get<double>();
  c.iterate.relaxation = it.at("relaxation").get<double>();
  const json& ref = normalized.at("reference");
  c.cp_reference.stagnation_streamline = ref.is_string();
  if (ref.is_object()) c.cp_reference.speed = ref.at("speed").get<double>();
  const json& datum = normalized.at("datum");
  c.datum.kind = datum.is_object()            ? solver::datum_kind::height
                 : datum == "inflow_edge"     ? solver::datum_kind::inflow_edge
                                              : solver::datum_kind::stagnation_height;
  if (datum.is_object()) c.datum.height = datum.at("height").get<double>();
  c.want_field = normalized.at("output").at("field").get<bool>();
  c.viscous = viscous_options_of(normalized);

  result.value = std::move(c);
  result.normalized = std::move(normalized);
  result.kind = kind;
  result.wind = std::move(onset_wind);
  result.sweep = std::move(plan);
  return result;
}

}  // namespace shearfoil::contract
