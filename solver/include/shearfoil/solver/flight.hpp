// Flights through a wind field (chapter V.D, Figs. 5.15-5.18): the station
// transform from the earth frame to the airfoil's normalised onset (the seed's
// JAWSFL, SORT, JAWSAL), and the quasi-steady crossing sweep.
//
// Frames.
//  - Earth: x horizontal (m), z altitude (m), wind (u, w) in m/s.
//  - Path frame: airfoil coordinates (chords) at zero attitude, x downstream
//    (opposite to the direction of flight), y up. A station (x_s, z_s) is the
//    earth position of the computational square's centre c (domain.center, in
//    chords; the seed centres the square on the leading edge, c = (0, 0)).
//    Flying toward +x (direction s = +1) or -x (s = -1), the path point q sits
//    at X = x_s - s (q.x - c_q.x) chord, Z = z_s + (q.y - c_q.y) chord.
//    The air's velocity relative to the airfoil, normalised by the airspeed,
//    is V_path = ((V_air - s u) / V_air, w / V_air) (SORT: UU = V0 - U with
//    the corners mirrored for the flight direction).
//  - Body frame (the solver's): the airfoil at attitude alpha sits nose-up in
//    the path frame, so body point p is path point q = R(-alpha) p and the
//    body velocity is R(alpha) V_path(q): the whole field rotated about the
//    leading edge, exactly as onset_field applies alpha to analytic onsets.
//    (The seed's JAWSAL rotated the velocity vectors but evaluated them at the
//    unrotated points; over a 50-chord square of a field varying on the scale
//    of hundreds of metres the difference is far below the interpolation
//    error.)
//  - Vorticity, normalised by V_air / chord, is zeta_body = -s zeta_earth
//    chord / V_air (the mirror x -> -s X flips its sign); computed here by
//    central differences of the body velocity (step 1e-4 chord).
//
// The four-corner rule (eq. 4.7) is applied on the path-frame square of side
// domain.size centred on the station, with its corner winds taken from the
// model (for a grid whose cells are the square, as in the seed, those are grid
// values); points outside the square use the clamped rule.
//
// Station models (crossing_options::model):
//  - rotational (the default, the seed's "with wind shear"): the relative wind
//    over the whole square, body frame, normalised by V_air, is the onset
//    (sampled_onset over station_onset::velocity, onset.hpp), solved with the
//    rotational iteration; Cp is referenced to V_air, so the solve's
//    coefficients resolved normal to the flight path are the primed ones,
//    Cl' and Cm' (the seed's). The unprimed ones are referenced to the local
//    speed q at the square's centre and resolved normal to the local wind
//    there: Cl = (Cl' cos theta - Cd' sin theta) / q^2, Cm = Cm' / q^2.
//  - uniform_center (Fig. 5.18, "without wind shear"): the uniform wind at the
//    square's centre, V_c = (a, b) in the path frame, i.e. a uniform onset of
//    speed q = |V_c| (units of V_air) at the angle of attack alpha + theta,
//    theta = atan2(b, a) (a downdraft, b < 0, lowers the effective angle). The
//    solver's Cl, Cd, Cm are then referenced to q and resolved normal/along the
//    local wind, and Cl' = q^2 (Cl cos theta + Cd sin theta), Cm' = q^2 Cm.
//  - linear_center: the centre's wind and its first derivatives as an
//    analytic linear onset (linear_center_case), for checks.
#pragma once

#include <atomic>
#include <optional>
#include <functional>
#include <string>
#include <vector>

#include "shearfoil/solver/case.hpp"
#include "shearfoil/solver/wind_field.hpp"

namespace shearfoil::solver {

struct station {
  double x = 0.0;         // m, earth position of the square's centre
  double altitude = 0.0;  // m
};

struct station_options {
  int direction = +1;        // +1 flying toward +x, -1 toward -x
  double alpha_deg = 0.0;    // attitude relative to the flight path
  domain square{50.0, 41, {0.0, 0.0}};  // computational square (chords), the seed's 50 x 50
  interpolation rule = interpolation::bilinear;
};

// The normalised relative onset at one station. Holds a pointer to the model:
// the model must outlive it.
class station_onset {
 public:
  // chord_m: chord length (m, > 0); airspeed: V_air (m/s, > 0).
  station_onset(const wind_model& model, const station& s, double chord_m, double airspeed,
                const station_options& o = {});

  vec2 velocity(vec2 p) const;        // body frame, units of V_air
  double vorticity(vec2 p) const;     // body frame, units of V_air / chord
  vec2 path_velocity(vec2 q) const;   // path frame, units of V_air
  vec2 earth_point(vec2 q) const;     // m, of path point q
  earth_wind wind_at_center() const;  // m/s, the earth wind at the square's centre
  vec2 center_velocity() const;       // path frame relative velocity at the centre

 private:
  const wind_model* model_;
  station st_;
  double chord_, airspeed_, alpha_, ca_, sa_;
  station_options o_;
  vec2 center_q_;
  corner_winds corners_{};  // relative velocities (in m/s) at the path-frame square's corners
  double half_;
};

// The normalised relative onset velocity (body frame, units of V_air) at
// airfoil points (chords).
std::vector<vec2> station_wind(const wind_model& model, const station& s, double chord_m, double airspeed,
                               const std::vector<vec2>& points, const station_options& o = {});

// The uniform-centre-wind case for a station (Fig. 5.18): `base` with its onset
// replaced by uniform_flow{q}, no draft, alpha_deg = base.alpha_deg + theta.
// theta_deg receives theta.
solve_case uniform_center_case(const solve_case& base, const station_onset& onset, double& theta_deg);

// The closest existing analytic onset with the centre's shear: in the local
// wind frame (alpha + theta, as above) a linear headwind U(n) = q + (dV_s/dn) n
// and a linear draft W(s) = (dV_n/ds) s, the two gradients taken at the
// square's centre (central differences, 1e-4 chord). This keeps the speed, the
// direction and the onset vorticity zeta = dV_n/ds - dV_s/dn at the centre
// (constant over the square, so no iteration is needed); it drops the strain
// dV_s/ds, dV_n/dn and all curvature of the field. Cp and the coefficients
// are referenced to q (cp_reference fixed at q). The square's centre must be
// the leading edge (domain.center = (0, 0), the seed's), where the analytic
// onsets are anchored; throws std::invalid_argument otherwise.
solve_case linear_center_case(const solve_case& base, const station_onset& onset, double& theta_deg);

// ---------------------------------------------------------------- crossing

enum class station_model {
  rotational,      // the non-uniform onset over the whole square (station_onset),
                   // solved with the rotational iteration: the seed's "w. shear"
  uniform_center,  // the uniform wind at the square's centre (Fig. 5.18, "w/o shear")
  linear_center,   // linear_center_case: the centre's wind and shear
};

struct crossing_row;

struct crossing_options {
  // Airfoil, panels, iteration and reference controls; alpha_deg is the
  // attitude. Its onset and draft are ignored. grid_domain is the
  // computational square (its centre is where the station sits).
  solve_case base{};
  double chord = 10.0 * metres_per_foot;  // m (the seed's 10 ft)
  double airspeed = 100.0;                // m/s
  int direction = +1;
  interpolation rule = interpolation::bilinear;
  station_model model = station_model::rotational;
  // Keep each station's full solve_result (Cp, panels, and the grid field
  // when base.want_field) in crossing_table::results.
  bool keep_results = false;
  std::vector<double> x;          // m, stations along the path
  std::vector<double> altitudes;  // m, one pass per altitude
  // When not empty, every station is solved at each of these attitudes (an
  // alpha polar per station, one prepared airfoil and grid for all) instead
  // of at base.alpha_deg; rows are then altitude-major, station, attitude.
  std::vector<double> attitudes_deg;
  // Called after each station with (stations done, total).
  std::function<void(int, int)> progress;
  // Passed to each station's solve: called after each rotational iteration
  // with (iteration, max |delta gamma|) (solve_control::progress).
  std::function<void(int, double)> iteration;
  // Checked between stations; the remaining rows are marked canceled.
  const std::atomic<bool>* cancel = nullptr;
  // Asked before each row is solved (its station, x, altitude in m and its
  // attitude set): a non-empty reason fails the row with bad_input and that
  // message, unsolved. The caller's own rules, in the caller's words and
  // units (the contract refuses squares that leave a gridded field).
  std::function<std::string(const crossing_row&)> row_check;
};

struct crossing_row {
  int station = 0;        // index along the path (into crossing_options::x)
  double x = 0.0, altitude = 0.0;  // m
  double alpha_deg = 0.0;  // the attitude the row was solved at
  earth_wind wind;        // m/s at the square's centre
  double local_speed = 0.0;      // q = |V_rel| / V_air at the centre
  double flow_angle_deg = 0.0;   // theta, added to the attitude
  double cl_prime = 0.0, cm_le_prime = 0.0, cm_c4_prime = 0.0;  // referenced to V_air
  double cl = 0.0, cd = 0.0, cm_le = 0.0, cm_c4 = 0.0;          // referenced to q
  // When the case is viscous: the row's boundary-layer summary, its drag
  // coefficients referenced to q like cd (the Reynolds number is on the case's
  // reference speed).
  std::optional<viscous_summary> viscous;
  bool converged = false;
  solve_status status = solve_status::ok;
  std::string message;
};

struct crossing_table {
  std::vector<crossing_row> rows;  // altitude-major: all x for altitudes[0], ... (then
                                   // attitude, with crossing_options::attitudes_deg)
  solve_status status = solve_status::ok;  // bad_input/bad_geometry/singular for the whole sweep,
                                           // canceled when stopped; ok otherwise (per-row
                                           // failures are in the rows)
  std::string message;
  // With crossing_options::keep_results: one result per row, same order (a
  // default result with the row's status for rows that were not solved).
  std::vector<solve_result> results;
};

// The crossing with the station model of `o` (the rotational model by
// default), one prepared airfoil for all stations. One failed station does
// not stop the others.
// A station whose computational square reaches below the ground (altitude
// less than the square's lower half, e.g. 250 ft for the seed's 10 ft chord
// and 50-chord square) is a failed row with status bad_input saying so.
crossing_table solve_crossing(const wind_model& model, const crossing_options& o);
// solve_crossing with o.model = uniform_center.
crossing_table solve_crossing_uniform(const wind_model& model, const crossing_options& o);

}  // namespace shearfoil::solver
