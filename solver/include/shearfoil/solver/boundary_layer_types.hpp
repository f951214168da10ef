// Plain value types of the boundary-layer stage (boundary_layer.hpp): the
// viscous options of a case and the per-side and whole-airfoil results, kept
// apart so that case.hpp can hold them without the stage's functions.
#pragma once

#include <optional>
#include <string>
#include <vector>

namespace shearfoil::solver {

enum class layer_state : unsigned char { laminar, laminar_separated, turbulent, turbulent_separated };

struct boundary_layer_side {
  // Per station (as the input), from the stagnation point to the trailing edge.
  std::vector<double> s, x, ue, ue_inviscid, dstar, theta, h, cf, n;
  std::vector<layer_state> state;

  std::optional<double> transition_s, transition_x;  // empty: laminar to the trailing edge
  bool transition_forced = false;
  std::optional<double> laminar_separation_x;        // where H first exceeded 3.8
  std::optional<double> separation_x;                // turbulent separation (H > 2.4), or a
                                                     // laminar separation never followed by transition
  double cd_friction = 0.0;  // int Cf cos ds along this side
  double cd = 0.0;           // Squire-Young contribution of this side
  bool ok = true;            // false when the march failed (message says where)
  std::string message;
};

// none: the boundary layer on the inviscid edge speed. displacement: viscous-
// inviscid interaction by transpiration: the panel system's normal-velocity
// condition becomes V.n = d(Ue delta*)/ds, iterated with the boundary layer.
enum class viscous_coupling { none, displacement };

struct viscous_options {
  double reynolds = 1e6;  // U_ref c / nu, on the chord and the Cp reference speed
  double ncrit = 9.0;     // e^N critical exponent, 1..15
  std::optional<double> xtr_upper, xtr_lower;  // forced transition, x/c on each surface (0..1)
  viscous_coupling coupling = viscous_coupling::displacement;
};

struct viscous_solution {
  boundary_layer_side upper, lower;  // upper: from the stagnation point over the upper surface
  double cd = 0.0, cd_friction = 0.0, cd_pressure = 0.0;
  // separated: a side separated upstream of x/c = trailing_edge_separation_x
  // (stall: cd is then not reliable and the caller must say so); ok: both
  // sides marched to the trailing edge.
  bool separated = false;
  bool ok = true;
  std::string message;
  // The interaction actually used: displacement when requested and its
  // iteration converged, otherwise none (coupling_message says why).
  viscous_coupling coupling = viscous_coupling::none;
  int coupling_iterations = 0;
  std::string coupling_message;
  // True when the coupling converged with the wake model (the decambering of
  // the trailing edge and wake included); false when it converged only
  // without it (coupling_message says so) or did not couple.
  bool wake_coupled = false;
  double wake_cd = 0.0;  // Squire-Young at the wake's end (wake_coupled only)
  int stagnation_panel = 0;  // the stagnation point lies between this panel's
                             // control point and the next one's
  double stagnation_s = 0.0; // its arc length from node 0 along the contour
};

// The few numbers of a viscous solution a sweep row carries (polar and flight
// tables): drag, transition and separation, and whether the numbers stand.
struct viscous_summary {
  double cd = 0.0, cd_friction = 0.0, cd_pressure = 0.0;
  std::optional<double> transition_upper, transition_lower;  // x/c; empty: laminar to the trailing edge
  std::optional<double> separation_upper, separation_lower;  // x/c; empty: attached
  bool separated = false;  // stalled (a side separates ahead of trailing_edge_separation_x)
  bool ok = true;          // both sides marched to the trailing edge
  viscous_coupling coupling = viscous_coupling::none;
  int coupling_iterations = 0;
};

inline viscous_summary summarize(const viscous_solution& v) {
  viscous_summary s;
  s.cd = v.cd;
  s.cd_friction = v.cd_friction;
  s.cd_pressure = v.cd_pressure;
  s.transition_upper = v.upper.transition_x;
  s.transition_lower = v.lower.transition_x;
  s.separation_upper = v.upper.separation_x;
  s.separation_lower = v.lower.separation_x;
  s.separated = v.separated;
  s.ok = v.ok;
  s.coupling = v.coupling;
  s.coupling_iterations = v.coupling_iterations;
  return s;
}

// Separation at or behind this x/c is reported but counts as trailing-edge
// separation, not stall (the Squire-Young drag still stands for it).
inline constexpr double trailing_edge_separation_x = 0.9;

}  // namespace shearfoil::solver
