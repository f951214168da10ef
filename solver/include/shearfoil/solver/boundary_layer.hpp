// Boundary-layer stage: integral boundary layers on the two sides of the
// airfoil from the stagnation point to the trailing edge, on a given edge speed,
// with e^N transition, separation and the profile drag.
//
// Model (incompressible, two-dimensional, thin layer):
//  - laminar: the two-equation integral method (momentum and kinetic-energy
//    integral equations) with Drela & Giles' (1987) closures in the shape
//    factor H: H*(H), Cf Re_theta(H), 2 CD / H* Re_theta(H) (the closures of
//    XFOIL). It starts from the exact stagnation-point similarity solution.
//    Where H exceeds 3.8 (laminar separation: Cf = 0 at H ~ 3.83) the direct
//    march is singular (H* has its minimum near H = 4); from there the layer is
//    marched in inverse mode with H prescribed to grow by 0.03 per momentum
//    thickness, as XFOIL's initial march does, and the edge speed it implies is
//    used (a separation bubble's pressure plateau) until transition.
//  - transition: the e^N envelope method in Drela & Giles' approximate form
//    dN/dxi(H, theta), with the critical Re_theta(H) onset ramp; transition
//    where N reaches ncrit, or at a forced trip, whichever comes first.
//  - turbulent: Head's entrainment method (Head 1958) with the Ludwieg-
//    Tillmann skin friction; it starts at transition with the laminar theta and
//    H = 1.4. Turbulent separation where H exceeds 2.4.
//  - drag: Squire & Young (1938) from theta, H and Ue at the trailing edge of
//    each side: cd = 2 theta (Ue/U_ref)^((H + 5)/2); friction drag by
//    integrating Cf along the surface in the drag direction; pressure drag =
//    cd - friction drag (as XFOIL reports CDp).
//
// Units: lengths in chords, speeds relative to the reference speed U_ref (so
// the kinematic viscosity is 1/Re with Re = U_ref c / nu). Cf is referenced to
// U_ref (tau_w / (rho U_ref^2 / 2)), as XFOIL's dump file gives it.
//
// Thin-layer assumption: the layer is taken to see only the edge speed of the
// outer (inviscid, possibly rotational) solution; onset shear across the layer
// is neglected, which holds when the onset's shear length U/|dU/dn| is much
// larger than the layer thickness (delta* ~ 1e-3 to 1e-2 chords).
//
// Accuracy (tests/solver/test_boundary_layer.cpp): the flat plate gives
// Blasius' Cf = 0.664/sqrt(Re_x) within 3 % and the 1/7-power law turbulent
// Cf = 0.0576 Re_x^-0.2 within 10 %; Falkner-Skan wedge flows give the exact
// similarity H and theta; NACA sections are compared with XFOIL (live).
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "shearfoil/solver/boundary_layer_types.hpp"
#include "shearfoil/solver/geometry.hpp"
#include "shearfoil/solver/panel_system.hpp"

namespace shearfoil::solver {

// One side's edge-speed distribution, from the stagnation point to the
// trailing edge.
struct boundary_layer_input {
  std::vector<double> s;          // arc length from the stagnation point, chords; > 0, increasing
  std::vector<double> ue;         // edge speed / U_ref, > 0
  std::vector<double> x;          // x/c of each station (reported only)
  std::vector<double> drag_cos;   // cos of the angle between the local flow direction
                                  // (increasing s) and the drag direction; empty: 1
  std::optional<double> trip_s;   // forced transition at this arc length (empty: free)
};

// Marches one side. reynolds = U_ref c / nu (> 0), ncrit the critical
// amplification exponent. Never returns NaN: a failure is ok = false with the
// stations computed so far.
boundary_layer_side march_boundary_layer(const boundary_layer_input& in, double reynolds, double ncrit);

// Boundary layers on both sides of a paneled airfoil from its tangential
// surface speed at the control points (solver order: vs > 0 along the panel
// direction, so the lower side has vs < 0), reference speed u_ref, angle of
// attack alpha (radians; drag along (cos alpha, sin alpha)).
viscous_solution analyze_boundary_layers(const panel_geometry& g, const Eigen::VectorXd& vs, double u_ref,
                                         double alpha, const viscous_options& o);

// The viscous stage of a solve: boundary layers on the surface speed vs of the
// panel solution (onset v0 at the control points, perturbation-vorticity
// velocity extra, as panel_system::surface_speed takes them), and with
// o.coupling == displacement the transpiration iteration: sources whose normal
// velocity is d(Ue delta*)/ds are added (so that V.n = d(Ue delta*)/ds on the
// surface) and the vortices re-solved with the Kutta condition (on the
// surface speeds, which include the displacement effect), in two stages:
//  1. with the wake: a straight line of source panels one chord long from
//     the trailing edge along the onset there (onset_velocity; empty: the
//     mean of v0 at the two trailing-edge panels), its layer in Squire &
//     Young's wake model (no friction, H relaxing to 1 with the edge speed)
//     from the two sides' trailing-edge theta and mass defect, its sources
//     d(Ue delta*_w)/ds acting on the body as an extra velocity;
//     transpiration on the whole chord; Anderson mixing (depth 5, 0.3);
//     converged when the surface speed changes by less than 1e-4 U_ref, at
//     most 60 passes, given up after 30 above 1e-2. The wake's edge speed is
//     the panel solution's (held at least at the trailing-edge speed), without
//     the perturbation vorticity of a rotational solve.
//  2. if 1 did not converge, without the wake: no transpiration on the last
//     2 % of chord, under-relaxed (one half, reduced by 0.7 whenever a pass
//     does not reduce the change) to 1e-5 U_ref, at most 80 passes, given up
//     after 40 above 1e-3 (coupling_message says so).
// vs is replaced by the coupled surface speed when the interaction converged;
// otherwise it is left inviscid and the solution says why (coupling_message,
// coupling = none).
viscous_solution solve_viscous(const panel_system& sys, const std::vector<vec2>& v0, const std::vector<vec2>& extra,
                               double u_ref, double alpha, const viscous_options& o, Eigen::VectorXd& vs,
                               const std::function<vec2(vec2)>& onset_velocity = {});

// Drela-Giles closures, exposed for tests (H the kinematic shape factor,
// rt = Re_theta).
double laminar_hstar(double h);
double laminar_cf_ret(double h);         // Cf Re_theta (Cf on the local edge speed)
double laminar_dissipation_ret(double h);  // (2 CD / H*) Re_theta
double amplification_rate(double h, double theta, double rt);  // dN/dxi, 1/chord

}  // namespace shearfoil::solver
