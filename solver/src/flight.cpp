// Flights through a wind field: the station transform (JAWSFL, SORT, JAWSAL)
// and the crossing sweep with the uniform-centre-wind model (Fig. 5.18).
#include "shearfoil/solver/flight.hpp"

#include <cmath>
#include <cstdio>
#include <numbers>
#include <stdexcept>

#include "shearfoil/solver/onset.hpp"
#include "shearfoil/solver/solve.hpp"

namespace shearfoil::solver {

namespace {
constexpr double deg = std::numbers::pi / 180.0;
}

station_onset::station_onset(const wind_model& model, const station& s, double chord_m, double airspeed,
                             const station_options& o)
    : model_(&model), st_(s), chord_(chord_m), airspeed_(airspeed), alpha_(o.alpha_deg * deg),
      ca_(std::cos(alpha_)), sa_(std::sin(alpha_)), o_(o), half_(0.5 * o.square.size) {
  if (!(std::isfinite(chord_m) && chord_m > 0.0)) throw std::invalid_argument("chord: must be > 0 (m)");
  if (!(std::isfinite(airspeed) && airspeed > 0.0)) throw std::invalid_argument("airspeed: must be > 0 (m/s)");
  if (o.direction != 1 && o.direction != -1) throw std::invalid_argument("direction: must be +1 or -1");
  if (!(std::isfinite(s.x) && std::isfinite(s.altitude))) throw std::invalid_argument("station: must be finite");
  if (!std::isfinite(alpha_)) throw std::invalid_argument("alpha_deg: must be finite");
  if (!(std::isfinite(o.square.size) && o.square.size > 0.0)) throw std::invalid_argument("domain.size: must be > 0");
  const vec2 c = o.square.center;
  center_q_ = {c.x * ca_ + c.y * sa_, -c.x * sa_ + c.y * ca_};  // R(-alpha) c
  if (o_.rule == interpolation::four_corner) {
    const vec2 q[4] = {{center_q_.x - half_, center_q_.y - half_},
                       {center_q_.x + half_, center_q_.y - half_},
                       {center_q_.x + half_, center_q_.y + half_},
                       {center_q_.x - half_, center_q_.y + half_}};
    for (int i = 0; i < 4; ++i) {
      const vec2 e = earth_point(q[i]);
      const earth_wind w = wind_at(*model_, e.x, e.y);
      corners_.w[i] = {airspeed_ - o_.direction * w.u, w.w};  // relative, m/s (SORT)
    }
  }
}

vec2 station_onset::earth_point(vec2 q) const {
  return {st_.x - o_.direction * (q.x - center_q_.x) * chord_, st_.altitude + (q.y - center_q_.y) * chord_};
}

vec2 station_onset::path_velocity(vec2 q) const {
  if (o_.rule == interpolation::four_corner) {
    const earth_wind r = four_corner(corners_, center_q_.x - half_, center_q_.x + half_, center_q_.y - half_,
                                     center_q_.y + half_, q.x, q.y);
    return {r.u / airspeed_, r.w / airspeed_};
  }
  const vec2 e = earth_point(q);
  const earth_wind w = wind_at(*model_, e.x, e.y);
  return {(airspeed_ - o_.direction * w.u) / airspeed_, w.w / airspeed_};
}

vec2 station_onset::velocity(vec2 p) const {
  const vec2 q{p.x * ca_ + p.y * sa_, -p.x * sa_ + p.y * ca_};
  const vec2 v = path_velocity(q);
  return {v.x * ca_ - v.y * sa_, v.x * sa_ + v.y * ca_};
}

double station_onset::vorticity(vec2 p) const {
  return vorticity_by_differences([this](vec2 q) { return velocity(q); }, p);
}

vec2 station_onset::center_velocity() const { return path_velocity(center_q_); }

earth_wind station_onset::wind_at_center() const {
  const vec2 v = center_velocity();
  return {o_.direction * (airspeed_ - v.x * airspeed_), v.y * airspeed_};
}

std::vector<vec2> station_wind(const wind_model& model, const station& s, double chord_m, double airspeed,
                               const std::vector<vec2>& points, const station_options& o) {
  const station_onset onset(model, s, chord_m, airspeed, o);
  std::vector<vec2> out;
  out.reserve(points.size());
  for (const vec2& p : points) out.push_back(onset.velocity(p));
  return out;
}

solve_case uniform_center_case(const solve_case& base, const station_onset& onset, double& theta_deg) {
  const vec2 v = onset.center_velocity();
  const double q = std::hypot(v.x, v.y);
  theta_deg = std::atan2(v.y, v.x) / deg;
  solve_case c = base;
  c.onset = uniform_flow{q};
  c.vertical_draft.reset();
  c.alpha_deg = base.alpha_deg + theta_deg;
  return c;
}

solve_case linear_center_case(const solve_case& base, const station_onset& onset, double& theta_deg) {
  if (base.grid_domain.center.x != 0.0 || base.grid_domain.center.y != 0.0)
    throw std::invalid_argument("domain.center: the linear-centre model needs the square centred on the leading edge");
  solve_case c = uniform_center_case(base, onset, theta_deg);
  const double ae = c.alpha_deg * deg;
  const vec2 es{std::cos(ae), std::sin(ae)}, en{-std::sin(ae), std::cos(ae)};
  constexpr double h = 1e-4;
  auto along = [&](vec2 d) {  // directional derivative of the body velocity at the LE
    const vec2 a = onset.velocity({h * d.x, h * d.y}), b = onset.velocity({-h * d.x, -h * d.y});
    return vec2{(a.x - b.x) / (2 * h), (a.y - b.y) / (2 * h)};
  };
  const vec2 dn = along(en), ds = along(es);
  const double q = std::get<uniform_flow>(c.onset).speed;
  c.onset = linear_shear{q, dn.x * es.x + dn.y * es.y};  // dV_s/dn
  draft d;
  d.shape = draft_shape::linear;
  d.speed = 0.0;
  const double slope = ds.x * en.x + ds.y * en.y;  // dV_n/ds
  // W = slope * s along +e_n. Stored so that the draft's direction is the one
  // on the upstream half (s < 0), which decides the inflow edges the solver
  // searches for U(y_inf): downward when slope > 0.
  d.downward = slope > 0.0;
  d.shear = d.downward ? -slope : slope;
  c.vertical_draft = d;
  c.cp_reference.stagnation_streamline = false;
  c.cp_reference.speed = q;
  return c;
}

crossing_table solve_crossing_uniform(const wind_model& model, const crossing_options& o) {
  crossing_options u = o;
  u.model = station_model::uniform_center;
  return solve_crossing(model, u);
}

namespace {

// The rows of a crossing, one per altitude, station and attitude (nested in
// that order), with their positions and no results yet.
void lay_out_rows(crossing_table& t, const crossing_options& o, const std::vector<double>& attitudes) {
  t.rows.reserve(o.x.size() * o.altitudes.size() * attitudes.size());
  for (std::size_t a = 0; a < o.altitudes.size(); ++a)
    for (std::size_t i = 0; i < o.x.size(); ++i)
      for (double attitude : attitudes) {
        crossing_row r;
        r.station = static_cast<int>(i);
        r.x = o.x[i];
        r.altitude = o.altitudes[a];
        r.alpha_deg = attitude;
        t.rows.push_back(r);
      }
}

// The table with every row (and, with keep_results, every result) failed
// for one reason.
crossing_table fail_all(crossing_table t, const crossing_options& o, solve_status st, const std::string& msg) {
  t.status = st;
  t.message = msg;
  for (crossing_row& r : t.rows) {
    r.status = st;
    r.message = msg;
    if (o.keep_results) {
      solve_result res;
      res.status = st;
      res.message = msg;
      res.converged = false;
      t.results.push_back(std::move(res));
    }
  }
  return t;
}

// Why the wind model or the options cannot make a crossing ("" when they can).
std::string crossing_input_error(const wind_model& model, const crossing_options& o) {
  if (std::string e = validate(model); !e.empty()) return e;
  if (!(std::isfinite(o.chord) && o.chord > 0.0)) return "chord: must be > 0 (m)";
  if (!(std::isfinite(o.airspeed) && o.airspeed > 0.0)) return "airspeed: must be > 0 (m/s)";
  if (o.direction != 1 && o.direction != -1) return "direction: must be +1 or -1";
  return {};
}

// A row the sweep did not reach because it was canceled.
void cancel_row(crossing_table& t, crossing_row& row, bool keep_results) {
  row.status = solve_status::canceled;
  row.message = "canceled";
  t.status = solve_status::canceled;
  t.message = "canceled";
  if (keep_results) {
    solve_result r;
    r.status = solve_status::canceled;
    r.message = "canceled";
    r.converged = false;
    t.results.push_back(std::move(r));
  }
}

// Altitudes are above ground: the square must not reach below it (the method
// has no ground plane, and the microburst model is not defined there). The
// row's error when it does, "" otherwise.
std::string below_ground_error(const crossing_row& row, const station_options& so, double chord) {
  const double bottom = row.altitude + (so.square.center.y - 0.5 * so.square.size) * chord;
  if (!(std::isfinite(bottom) && bottom < -1e-9 * chord)) return {};
  char text[200];
  std::snprintf(text, sizeof text,
                "station: the computational square reaches %.4g m below the ground at this altitude "
                "(its lower edge is %.4g m below the station); fly higher or use a smaller domain.size",
                -bottom, row.altitude - bottom);
  return text;
}

// The case solved at a station. Rotational: the base case with a unit
// uniform onset (replaced by the station's sampled onset) and V_air as the Cp
// reference, so the solve gives the primed coefficients. Otherwise the
// model's centre-wind case, which may adjust theta_deg (degrees).
solve_case station_case(const solve_case& base, const station_onset& onset, station_model model, double& theta_deg) {
  if (model != station_model::rotational)
    return model == station_model::linear_center ? linear_center_case(base, onset, theta_deg)
                                                 : uniform_center_case(base, onset, theta_deg);
  solve_case c = base;
  c.onset = uniform_flow{1.0};  // replaced by the station's onset below
  c.vertical_draft.reset();
  c.cp_reference.stagnation_streamline = false;
  c.cp_reference.speed = 1.0;  // V_air: the solve gives the primed coefficients
  return c;
}

// The row's coefficients from a solve that gave numbers, both ways: the
// unprimed ones referenced to the local speed q and resolved normal to the
// local wind (at theta_deg to the path), the primed ones referenced to V_air
// and resolved normal to the path.
void set_coefficients(crossing_row& row, const solve_result& r, station_model model, double theta_deg) {
  const double q2 = row.local_speed * row.local_speed, th = theta_deg * deg;
  const double ct = std::cos(th), st = std::sin(th);
  if (model == station_model::rotational) {
    // r is referenced to V_air and resolved normal to the path.
    row.cl_prime = r.cl;
    row.cm_le_prime = r.cm_le;
    row.cm_c4_prime = r.cm_c4;
    row.cl = (r.cl * ct - r.cd * st) / q2;
    row.cd = (r.cd * ct + r.cl * st) / q2;
    row.cm_le = r.cm_le / q2;
    row.cm_c4 = r.cm_c4 / q2;
  } else {
    // r is referenced to q and resolved normal to the local wind.
    row.cl = r.cl;
    row.cd = r.cd;
    row.cm_le = r.cm_le;
    row.cm_c4 = r.cm_c4;
    row.cl_prime = q2 * (r.cl * ct + r.cd * st);
    row.cm_le_prime = q2 * r.cm_le;
    row.cm_c4_prime = q2 * r.cm_c4;
  }
}

// Solves one station row in place (status, message, wind, coefficients; the
// table's status becomes canceled when the solve was). Returns the row's full
// result when o.keep_results, its status made the row's when the row failed
// around an ok solve.
solve_result solve_row(const wind_model& model, const prepared_airfoil& pa, const crossing_options& o,
                       const station_options& so, crossing_row& row, crossing_table& t) {
  solve_result kept;
  kept.converged = false;
  station_options so_row = so;
  so_row.alpha_deg = row.alpha_deg;
  solve_case base = o.base;
  base.alpha_deg = row.alpha_deg;
  std::string refused = o.row_check ? o.row_check(row) : std::string();
  if (refused.empty()) refused = below_ground_error(row, so, o.chord);
  if (std::string e = std::move(refused); !e.empty()) {
    row.status = solve_status::bad_input;
    row.message = e;
    kept.status = row.status;
    kept.message = row.message;
    return kept;
  }
  try {
    const station_onset onset(model, {row.x, row.altitude}, o.chord, o.airspeed, so_row);
    row.wind = onset.wind_at_center();
    const vec2 vc = onset.center_velocity();
    row.local_speed = std::hypot(vc.x, vc.y);
    double theta_deg = std::atan2(vc.y, vc.x) / deg;
    const solve_case c = station_case(base, onset, o.model, theta_deg);
    row.flow_angle_deg = theta_deg;
    if (std::string e = validate(c); !e.empty()) {
      row.status = solve_status::bad_input;
      row.message = "station: local wind gives " + e;
    } else if (!(row.local_speed > 0.0 && std::isfinite(row.local_speed))) {
      row.status = solve_status::bad_input;
      row.message = "station: no relative wind at the square's centre";
    } else {
      solve_result r;
      if (o.model == station_model::rotational) {
        const sampled_onset field([&onset](vec2 p) { return onset.velocity(p); }, c.grid_domain);
        r = solve(pa, c, field, {o.iteration, o.cancel});
      } else {
        r = solve(pa, c, {o.iteration, o.cancel});
      }
      row.status = r.status;
      row.message = r.message;
      row.converged = r.converged;
      if (r.status == solve_status::ok || r.status == solve_status::not_converged) {
        set_coefficients(row, r, o.model, theta_deg);
        if (r.viscous) {
          // Referenced to q like the row's cd (the rotational solve is on V_air).
          row.viscous = summarize(*r.viscous);
          if (o.model == station_model::rotational) {
            const double q2 = row.local_speed * row.local_speed;
            row.viscous->cd /= q2;
            row.viscous->cd_friction /= q2;
            row.viscous->cd_pressure /= q2;
          }
        }
      } else if (r.status == solve_status::canceled) {
        t.status = solve_status::canceled;
        t.message = "canceled";
      }
      if (o.keep_results) kept = std::move(r);
    }
  } catch (const std::exception& ex) {
    row.status = solve_status::bad_input;
    row.message = ex.what();
  }
  if (kept.status == solve_status::ok && row.status != solve_status::ok) {
    kept.status = row.status;
    kept.message = row.message;
  }
  return kept;
}

}  // namespace

// Lays out the rows, checks the inputs, prepares the airfoil once (and its
// grid for the rotational model), then solves row by row, checking the
// cancel flag before each and reporting (done, total) after each.
crossing_table solve_crossing(const wind_model& model, const crossing_options& o) {
  crossing_table t;
  const std::vector<double> attitudes = o.attitudes_deg.empty() ? std::vector<double>{o.base.alpha_deg} : o.attitudes_deg;
  const int total = static_cast<int>(o.x.size() * o.altitudes.size() * attitudes.size());
  lay_out_rows(t, o, attitudes);
  if (std::string e = crossing_input_error(model, o); !e.empty())
    return fail_all(std::move(t), o, solve_status::bad_input, e);

  // The airfoil is prepared once from the base case with a uniform onset
  // (its onset does not enter the prepared systems).
  solve_case prep = o.base;
  prep.onset = uniform_flow{1.0};
  prep.vertical_draft.reset();
  solve_status st;
  std::string msg;
  prepared_airfoil pa = prepare(prep, st, msg, o.cancel);
  if (st != solve_status::ok) return fail_all(std::move(t), o, st, msg);
  if (o.model == station_model::rotational) prepare_grid(pa, o.base.grid_domain, o.base.want_field, o.cancel);

  station_options so;
  so.direction = o.direction;
  so.alpha_deg = o.base.alpha_deg;
  so.square = o.base.grid_domain;
  so.rule = o.rule;
  int done = 0;
  for (crossing_row& row : t.rows) {
    if (o.cancel && o.cancel->load(std::memory_order_relaxed)) {
      cancel_row(t, row, o.keep_results);
      continue;
    }
    solve_result kept = solve_row(model, pa, o, so, row, t);
    if (o.keep_results) t.results.push_back(std::move(kept));
    ++done;
    if (o.progress) o.progress(done, total);
  }
  return t;
}

}  // namespace shearfoil::solver
