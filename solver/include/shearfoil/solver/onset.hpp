// Onset stage: the undisturbed wind field V0(x, y) the airfoil flies through,
// with its vorticity, in airfoil coordinates (chords, LE at origin).
//
// Angle of attack is applied by rotating the whole field about the leading edge
// (seed ROTATE/ROTJR): with s = x cos a + y sin a (along the wind) and
// n = -x sin a + y cos a (normal to it), the headwind U(n) blows along
// e_s = (cos a, sin a) and a draft W(s) along -e_n (down) or +e_n (up).
// Vorticity zeta = dv/dx - du/dy (counter-clockwise positive).
//
// Two kinds of onset share one interface (onset_model):
//  - onset_field: the analytic headwinds and drafts of the case, with closed-form
//    stream functions;
//  - sampled_onset: any velocity function over the square (a station in a wind
//    field, flight.hpp), with its stream function tabulated by line integrals.
#pragma once

#include <functional>
#include <vector>

#include "shearfoil/solver/case.hpp"

namespace shearfoil::solver {

// What the solver needs of an onset flow V0 in airfoil coordinates.
class onset_model {
 public:
  virtual ~onset_model() = default;
  virtual vec2 velocity(vec2 p) const = 0;
  virtual double vorticity(vec2 p) const = 0;  // for checks; the grid uses differences
  // Stream function (u = d psi/dy, v = -d psi/dx), zero at the leading edge.
  virtual double stream_function(vec2 p) const = 0;
  // True when the vorticity is the same everywhere: then no iteration is needed.
  virtual bool constant_vorticity() const = 0;
  // A representative speed scale (the iteration tolerance is relative to it).
  virtual double speed_scale() const = 0;

  // A parallel headwind U_up(n) (no draft) is a steady Euler flow upstream:
  // the rotational iteration can then hold a stated datum (upstream_datum,
  // case.hpp) instead of transporting vorticity from the inflow edge.
  virtual bool parallel_headwind() const { return false; }
  // Wind-frame height n = -x sin(alpha) + y cos(alpha) of p (chords).
  virtual double wind_height(vec2 p) const { return p.y; }
  // Upstream profile, for parallel headwinds: U_up(n), psi_up(n) = int_0^n
  // U_up and omega_up(n) = -U_up'(n).
  virtual double upstream_speed(double) const { return speed_scale(); }
  virtual double upstream_stream(double n) const { return speed_scale() * n; }
  virtual double upstream_vorticity(double) const { return 0.0; }
  // Half-width of the band |n| < w outside which omega_up vanishes to double
  // precision (infinity when it does not: linear shear).
  virtual double vorticity_band() const { return 0.0; }
};

class onset_field final : public onset_model {
 public:
  onset_field(const headwind& h, const std::optional<draft>& d, double alpha_rad, double domain_size);

  vec2 velocity(vec2 p) const override;
  double vorticity(vec2 p) const override;  // analytic
  double stream_function(vec2 p) const override;  // closed form
  // True for uniform and linear headwinds with uniform and linear drafts.
  bool constant_vorticity() const override;
  // The headwind's reference speed.
  double speed_scale() const override;
  bool parallel_headwind() const override { return !draft_; }
  double wind_height(vec2 p) const override { return -p.x * sa_ + p.y * ca_; }
  double upstream_speed(double n) const override { return headwind_speed(n); }
  double upstream_stream(double n) const override { return headwind_integral(n); }
  double upstream_vorticity(double n) const override { return -headwind_shear(n); }
  double vorticity_band() const override;

 private:
  double headwind_speed(double n) const;
  double headwind_shear(double n) const;  // dU/dn
  double draft_speed(double s) const;
  double draft_slope(double s) const;     // dW/ds
  double headwind_integral(double n) const;  // int_0^n U
  double draft_integral(double s) const;     // int_0^s W

  headwind head_;
  std::optional<draft> draft_;
  double ca_, sa_, size_;
};

// zeta = dv/dx - du/dy of a velocity function at p by central differences of
// step h (for onsets known only by their velocity).
template <class Velocity>
double vorticity_by_differences(const Velocity& v, vec2 p, double h = 1e-4) {
  const double dvdx = (v(vec2{p.x + h, p.y}).y - v(vec2{p.x - h, p.y}).y) / (2 * h);
  const double dudy = (v(vec2{p.x, p.y + h}).x - v(vec2{p.x, p.y - h}).x) / (2 * h);
  return dvdx - dudy;
}

// An onset given only by its velocity over the square `square` (a station in
// a measured or modelled wind field). The velocity is evaluated directly
// wherever the solver asks (control points, grid nodes, the inflow boundary).
// The stream function is tabulated on a (refine (G - 1) + 1)^2 lattice over
// the square (plus one ghost node beyond each side, for the interpolation
// stencil; the velocity must be defined there) by the line integrals of eq. 4.1, psi(x, y) = int_{y_b}^{y}
// u(x_l, y') dy' - int_{x_l}^{x} v(x', y) dx' (up the inflow edge, then
// downstream along each row; Simpson's rule on every lattice interval), and
// interpolated bicubically (Catmull-Rom) between lattice nodes; points outside
// the square are clamped onto it. For a divergence-free field this is its
// stream function. A sampled field need not be divergence-free (a slice
// through an axisymmetric microburst is not, wind_field.hpp); then psi is exact
// on the inflow edge and along rows, and its error elsewhere is the
// divergence integrated from the inflow edge, which the vorticity transport
// inherits. The vorticity is not assumed constant: every sampled onset goes
// through the rotational iteration.
class sampled_onset final : public onset_model {
 public:
  // velocity must be finite over the square; refine >= 1.
  sampled_onset(std::function<vec2(vec2)> velocity, const domain& square, int refine = 2);

  vec2 velocity(vec2 p) const override { return v_(p); }
  // vorticity_by_differences of the velocity (step 1e-4 chord).
  double vorticity(vec2 p) const override { return vorticity_by_differences(v_, p); }
  double stream_function(vec2 p) const override;
  bool constant_vorticity() const override { return false; }
  // |V0| at the leading edge (1 if that is zero).
  double speed_scale() const override { return scale_; }

 private:
  std::function<vec2(vec2)> v_;
  int m_ = 0;  // lattice nodes per side, one ghost node beyond each side of the square
  double x0_ = 0.0, y0_ = 0.0, h_ = 1.0, scale_ = 1.0, psi_le_ = 0.0;  // x0_, y0_: ghost corner
  std::vector<double> psi_;  // m_ * m_, index j * m_ + i
  double lattice_psi(double x, double y) const;
};

// The inflow part of the boundary of `square` sampled at n nodes per side (a
// G-node grid's boundary when n = G), as (i, j) node indices walked so that
// psi increases along it: the bottom edge right to left, the left edge bottom
// to top, the top edge left to right -- the contiguous run of nodes where V0
// enters the square (V0 . inward normal > 1e-9 |V0|; the left-edge corners
// count as left edge) that holds the left-edge node nearest the leading
// edge's height. The right edge is never inflow (a tailwind faster than the
// airspeed is outside the method). An analytic onset gets the seed's inflow
// edges back: the left edge, plus the top for downdrafts and the bottom for
// updrafts.
struct boundary_node {
  int i = 0, j = 0;
};
std::vector<boundary_node> inflow_boundary(const onset_model& onset, const domain& square, int n);

}  // namespace shearfoil::solver
