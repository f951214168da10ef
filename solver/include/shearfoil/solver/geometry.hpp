// Geometry stage: airfoil shapes (NACA 4- and 5-digit, Joukowski, user coordinates),
// their paneling, and the zero-lift angle.
//
// Panel order follows program AIRFOIL (BDYCORD): node 0 is the trailing edge,
// nodes run along the lower surface to the leading edge (node `lower`) and back
// along the upper surface to the trailing edge (node N). Traversal is clockwise,
// so the left-hand normal (-sin theta, cos theta) of each panel points out of the
// body. Chord = 1, leading edge at the origin, trailing edge at (1, 0). User
// coordinates keep their file's axes instead: the trailing edge is at (1, 0)
// and the chord is 1, but the leading edge (the contour point farthest from
// the trailing edge) lies wherever the file puts it relative to the trailing
// edge, e.g. 0.0016 above the origin for a NACA 2412, whose nose point is (0, 0).
#pragma once

#include <string>
#include <vector>

#include "shearfoil/solver/case.hpp"

namespace shearfoil::solver {

struct panel_geometry {
  std::vector<vec2> nodes;       // N + 1 nodes, nodes.front() == nodes.back() == TE
  int lower = 0, upper = 0;      // panels on each surface; N = lower + upper
  double control_point = 0.6;    // RCP
  // Per panel j (size N): orientation theta_j = atan2(dy, dx), length l_j,
  // direction cosines, the control point (the panel midpoint: where the onset
  // is sampled, the source system's normal condition is imposed and the
  // surface speed and Cp are evaluated) and its distance from the panel's start
  // node (l/2), and the collocation point of the vortex system's normal
  // condition with its distance from the start node (RCP*l on the upper
  // surface, (1-RCP)*l on the lower, so that on both surfaces it sits at RCP
  // from the leading-edge end, as CNTCORD).
  std::vector<double> theta, length, cos_t, sin_t, cp_offset, collocation_offset;
  std::vector<vec2> control, collocation;

  int size() const { return lower + upper; }
  vec2 normal(int j) const { return {-sin_t[j], cos_t[j]}; }
  vec2 tangent(int j) const { return {cos_t[j], sin_t[j]}; }
};

// The nodes of a shape before control points are placed.
struct airfoil_nodes {
  std::vector<vec2> nodes;
  int lower = 0, upper = 0;
  double zero_lift_angle = 0.0;  // radians, angle of attack of zero lift
};

// Builds the nodes of `shape` with `lower` and `upper` panels. Throws
// std::invalid_argument (with a message naming the field) for an unusable shape.
airfoil_nodes make_airfoil(const airfoil& shape, int lower, int upper);

// Places control points and computes panel orientations; throws
// std::invalid_argument for zero-length panels or self-crossing contours.
panel_geometry make_panels(const airfoil_nodes& a, double control_point);

// NACA 4-digit pieces, exposed for tests.
double naca4_thickness(const naca4& n, double x);            // half thickness y_t(x)
double naca4_camber(const naca4& n, double x);               // y_c(x)
double naca4_camber_slope(const naca4& n, double x);         // dy_c/dx
double naca4_zero_lift_angle(const naca4& n);                // closed form (ZLANGL)

// NACA 5-digit pieces, exposed for tests: the mean line's constants (m, k1
// and k2/k1, the last 0 for the standard line), y_c and its slope, and the
// thin-airfoil zero-lift angle of the mean line (radians). naca5_mean_line
// returns "" or the reason the digits name no tabulated mean line.
struct naca5_constants {
  double m = 0.0, k1 = 0.0, k2_over_k1 = 0.0;
};
std::string naca5_mean_line(const naca5& n, naca5_constants& out);
double naca5_camber(const naca5& n, double x);
double naca5_camber_slope(const naca5& n, double x);
double naca5_zero_lift_angle(const naca5& n);
double naca5_thickness(const naca5& n, double x);  // the 4-digit half thickness

// Thin-airfoil zero-lift angle of a mean line given as (x, y_c) samples with x
// increasing from 0 to 1: alpha_L0 = -(1/pi) int_0^pi y_c'(x) (cos t - 1) dt,
// x = (1 - cos t)/2.
double thin_airfoil_zero_lift_angle(const std::vector<double>& x, const std::vector<double>& yc);

// Joukowski pieces: trailing-edge circle angle, map constant c, zero-lift angle.
struct joukowski_map {
  double xz, yz, a, c;      // circle centre, radius, map constant
  double theta_te;          // circle angle of the trailing edge (= -beta)
  double theta_le;          // circle angle of the leading edge (min x)
  double x_min, chord;      // z-plane leading-edge x and chord length
  vec2 point(double theta) const;  // normalised airfoil point at circle angle
};
joukowski_map make_joukowski_map(const joukowski& j);

// Point-in-polygon (even-odd rule) against the closed node polygon.
bool inside_contour(const std::vector<vec2>& nodes, vec2 p);
// Distance from p to the nearest panel.
double distance_to_contour(const std::vector<vec2>& nodes, vec2 p);

}  // namespace shearfoil::solver
