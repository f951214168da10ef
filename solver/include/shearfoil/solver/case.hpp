// The solver's input and output types: a case (airfoil, paneling, onset flow,
// domain, iteration controls) and its result (coefficients, surface Cp, panel
// strengths, optional grid fields). Plain value types with no behaviour, so the
// service can translate them to and from JSON without the solver knowing JSON.
//
// Units: lengths in chords (chord = 1, leading edge at the origin, trailing edge
// at (1, 0)); speeds in the user's unit, used consistently; angles in radians
// unless the name ends in _deg.
#pragma once

#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "shearfoil/solver/boundary_layer_types.hpp"

namespace shearfoil::solver {

struct vec2 {
  double x = 0.0;
  double y = 0.0;
};

// ---------------------------------------------------------------- airfoils

// Which quartic coefficient the NACA 4-digit thickness uses.
//  - standard_closed: the published -0.1015 (open trailing edge, thickness
//    0.0021 t/0.2 at x = 1), closed into a sharp trailing edge by subtracting
//    the linear ramp x * y_t(1) from the half thickness (no added curvature; the
//    surface moves by at most 0.126 % chord for t = 0.12). Program AIRFOIL
//    instead moves only the last point onto the mean line, a notch that made
//    the trailing-edge Cp oscillate more as the panels were refined. Default.
//  - closed_form: -0.1036, which closes the section exactly at x = 1.
enum class naca_trailing_edge { standard_closed, closed_form };

struct naca4 {
  double camber = 0.0;           // m, fraction of chord (0.02 for "2412")
  double camber_position = 0.0;  // p, fraction of chord (0.4 for "2412")
  double thickness = 0.12;       // t, fraction of chord
  naca_trailing_edge trailing_edge = naca_trailing_edge::standard_closed;
};

// Joukowski airfoil from the circle |zeta - center| = radius mapped by
// z = zeta + c^2/zeta, with c chosen so the circle passes through zeta = c
// (the cusped trailing edge). Seed defaults: symmetric (-0.092376, 0), 1.092376;
// cambered (-0.05, 0.05), 0.5.
struct joukowski {
  vec2 center{-0.05, 0.05};
  double radius = 0.5;
};

// User coordinates in Selig order: trailing edge -> upper surface -> leading
// edge -> lower surface -> trailing edge. Splined and re-paneled by the solver
// in the file's own frame: not rotated (angles of attack are measured from the
// file's x axis), the trailing edge moved to (1, 0) and lengths divided by the
// chord (see geometry.hpp).
struct coordinates {
  std::vector<vec2> points;
};

// NACA 5-digit section "LPQTT" (Abbott & von Doenhoff 1959, sec. 6.6):
// design lift coefficient 3L/20, maximum camber near x = P/20, Q = 0 for the
// standard mean line, 1 for the reflexed one, thickness TT/100 with the
// 4-digit thickness distribution (and its trailing-edge choice). The standard
// family is P = 1..5 ("210" to "250"), the reflexed P = 2..5 ("221" to
// "251"), both for any L = 1..9 (the mean line scales with the design lift).
struct naca5 {
  int design_lift = 2;      // L: design Cl = 0.15 L
  int camber_position = 3;  // P: maximum camber near x = 0.05 P
  bool reflexed = false;    // Q = 1
  double thickness = 0.12;  // t, fraction of chord
  naca_trailing_edge trailing_edge = naca_trailing_edge::standard_closed;
};

using airfoil = std::variant<naca4, joukowski, coordinates, naca5>;

// Panels on each surface; their sum is the panel count N (even in the seed's
// default of N/2 each, but any split such as 29 upper / 19 lower is allowed).
struct paneling {
  int upper = 50;
  int lower = 50;
  double control_point = 0.6;  // RCP: control point at this fraction of each
                               // panel from its leading-edge end; 0.5 < RCP < 1
};

// ---------------------------------------------------------------- onset flow

// Headwinds, written in the wind frame: n is the distance normal to the onset
// direction, measured from the leading edge (n = -x sin(alpha) + y cos(alpha)).
struct uniform_flow {
  double speed = 1.0;
};
struct linear_shear {  // U(n) = speed + shear * n  (onset vorticity = -shear)
  double speed = 1.0;
  double shear = 0.0;
};
struct gaussian_jet {  // U(n) = speed * (1 + amplitude * exp(-(n/width)^2))
  double speed = 1.0;
  double amplitude = 0.0;
  double width = 1.0;
};
using headwind = std::variant<uniform_flow, linear_shear, gaussian_jet>;

// Vertical drafts superposed on the headwind (seed DBLFL, DBLNS, DBLCS, DBLSN).
// With s = x cos(alpha) + y sin(alpha) the along-wind distance from the leading
// edge and S the domain size, the draft speed is
//   uniform : W = speed
//   linear  : W = speed + shear * s
//   gaussian: W = speed * (1 + amplitude * exp(-(s/width)^2))
//   cosine  : W = speed * (1 - cos((s + S/2) * pi / 20))
//   sine    : W = speed * (1 - sin((s + S/2) * pi / 20))
// The draft blows along -n for "down" and +n for "up".
enum class draft_shape { uniform, linear, gaussian, cosine, sine };
struct draft {
  draft_shape shape = draft_shape::uniform;
  double speed = 0.0;
  double shear = 0.0;
  double amplitude = 0.0;
  double width = 1.0;
  bool downward = true;
};

// ---------------------------------------------------------------- controls

struct domain {
  double size = 10.0;   // S: side of the square, chords
  int grid = 41;        // G: nodes per side of the G x G grid
  vec2 center{0.0, 0.0};  // the seed centres the square on the leading edge
};

struct iteration {
  int max = 100;
  double tolerance = 1e-4;  // on max |gamma^{k+1} - gamma^k| / U0, gamma the
                            // system unknowns gamma/2pi, U0 the headwind speed
  double relaxation = 0.7;  // zeta' <- zeta' + w (zeta'_new - zeta'), 0 < w <= 1
                            // (the seed has none, w = 1)
};

// Cp reference speed: the far-upstream speed on the stagnation streamline
// (the seed's U(y_inf)), or a fixed speed given by the user.
struct reference {
  bool stagnation_streamline = true;
  double speed = 1.0;  // used when stagnation_streamline is false
};

// The datum of a rotational headwind: which layer of the upstream profile
// U_up(n) reaches the body. In steady 2-D Euler flow every streamline keeps
// the vorticity omega_up(n) = -U_up'(n) of the layer it came from, so the flow
// is fixed once the upstream height y_s of the dividing streamline (the one
// that wets the body) is stated: psi_body = psi_up(y_s), psi_up(n) = int_0^n
// U_up, and every point carries omega(psi) = omega_up(Y) with psi_up(Y) = psi
// (psi shifted so the body maps to y_s).
//  - stagnation_height: y_s is the wind-frame height n of the front stagnation
//    point, found with the solution. Independent of the domain size. Default.
//  - inflow_edge: the profile is undisturbed on the inflow edge of the S x S
//    square (the dissertation's VORFLD); the lift then depends on S, since the
//    circulation displaces the layers by about Gamma / (2 pi U) per e-fold of
//    distance upstream. For reproducing the seed.
//  - height: y_s = `height` (chords, wind frame, n measured from the LE).
// Drafts and sampled onsets (wind-field stations) are not parallel Euler flows
// upstream; they always use inflow_edge transport.
enum class datum_kind { stagnation_height, inflow_edge, height };
struct upstream_datum {
  datum_kind kind = datum_kind::stagnation_height;
  double height = 0.0;  // used when kind == height
};

const char* to_string(datum_kind kind);

struct solve_case {
  airfoil shape = naca4{};
  paneling panels{};
  double alpha_deg = 0.0;
  headwind onset = uniform_flow{};
  std::optional<draft> vertical_draft;
  domain grid_domain{};
  iteration iterate{};
  reference cp_reference{};
  upstream_datum datum{};
  // Solve companion cases (coarser grid and panels; half the square) to state
  // the numerical uncertainty of Cl (rotational onsets, solve(case) only).
  bool estimate_uncertainty = true;
  bool want_field = false;  // return the grid fields of the rotational iteration
  // Rotational iterations held by a stated datum converge at second order in
  // the grid spacing h: the result is the Richardson extrapolation h -> 0 of
  // the solve and a companion on the same square with (G - 1)/2 + 1 nodes per
  // side (Cp per panel, then the forces). Not for the inflow-edge transport
  // (drafts, the dissertation's datum), viscous cases or G < 9.
  bool extrapolate_grid = true;
  std::optional<viscous_options> viscous;  // boundary layers and drag; empty: inviscid
};

// ---------------------------------------------------------------- result

enum class solve_status {
  ok,             // converged (or no iteration needed)
  not_converged,  // iteration limit reached; coefficients of the last iterate
  canceled,       // the cancel flag was raised
  bad_input,      // a case value outside its documented range
  bad_geometry,   // the airfoil could not be paneled (crossing, degenerate)
  singular        // a panel system could not be factorised
};

const char* to_string(solve_status status);

struct surface_cp {
  std::vector<double> x, y, cp;  // control points, leading edge -> trailing edge
};

// Grid fields, row-major with index j * G + i (x fastest).
struct grid_field {
  int n = 0;
  std::vector<double> x, y, u, v, onset_vorticity, vorticity, stream_function;
  std::vector<unsigned char> inside;  // 1 where the node lies inside the airfoil
};

struct solve_result {
  solve_status status = solve_status::ok;
  std::string message;  // empty when ok; otherwise names the problem

  double cl = 0.0, cd = 0.0, cm_le = 0.0, cm_c4 = 0.0;
  double zero_lift_angle_deg = 0.0;  // angle of attack of zero lift (negative
                                     // for positive camber)
  bool converged = true;
  int iterations = 0;
  std::vector<double> residual_history;

  bool reference_is_stagnation = true;
  double reference_speed = 0.0;  // speed used for Cp
  double u_upstream = 0.0;       // U(y_inf): the onset speed where the
                                 // stagnation streamline, traced back through the
                                 // onset flow, enters the square (inflow boundary)
  double y_upstream = 0.0;       // y_inf: that point's height (for alpha != 0 it
                                 // lies x tan(alpha) below the leading edge, since
                                 // the onset is rotated about the leading edge)
  double x_upstream = 0.0;       // that point's x (the left edge, or on the top
                                 // or bottom edge when a draft carries it there)

  // The datum the rotational iteration held (see upstream_datum) and the
  // upstream height y_s of the dividing streamline it implies (chords, wind
  // frame). For irrotational onsets the datum plays no part: kind is the
  // case's, height the stagnation point's.
  datum_kind datum_used = datum_kind::stagnation_height;
  double datum_height = 0.0;

  // Numerical uncertainty of Cl for rotational onsets: the larger of (a) the
  // size of the grid extrapolation's correction (solve_case::extrapolate_grid)
  // or, unextrapolated, the change to a grid of half the resolution with half
  // the panels, and (b) for headwinds, the change to half the square at the
  // same spacing (compared on the case's own grid). Absent for irrotational
  // onsets, prepared-airfoil solves (polars, flights) and when no companion
  // could be solved.
  std::optional<double> cl_uncertainty;
  // The Cl of the solve on the case's own grid when the result is the grid
  // extrapolation (solve_case::extrapolate_grid), absent otherwise.
  std::optional<double> cl_unextrapolated;

  // Per panel, in solver order (trailing edge -> lower -> leading edge ->
  // upper -> trailing edge). x, y are control points; nodes has N + 1 points.
  std::vector<vec2> nodes;
  std::vector<double> x, y, sigma, gamma, vs, cp;
  int lower_panels = 0, upper_panels = 0;

  surface_cp upper, lower;
  std::optional<grid_field> field;
  // Boundary layers, viscous drag, transition and separation (when the case
  // asks for them). With displacement coupling, cp, cl and cm above are the
  // coupled ones.
  std::optional<viscous_solution> viscous;
};

}  // namespace shearfoil::solver
