// Wind fields in the earth frame: what an airfoil flies through in a
// quasi-steady crossing (chapter V.D). Two kinds:
//  - gridded_wind: a vertical corridor (x horizontal, z altitude) of measured or
//    user-supplied winds on a regular grid, as the JAWS corridor the seed read
//    (JAWSFL); interpolated bilinearly over the whole grid, or by the seed's
//    area-weighted four-corner rule (eq. 4.7, SUBAREA/WINTPL) on a rectangle.
//  - microburst: the analytic axisymmetric downburst of Oseguera & Bowles
//    (1988, NASA TM-100632), sliced by the vertical plane through its axis.
//
// Units: metres and metres per second throughout (earth frame: x horizontal,
// z altitude above ground, u along +x, w upward). The helpers below convert
// feet, ft/s and knots at the edge; nothing inside assumes another unit.
//
// The 2-D slice of the microburst. In the vertical plane through the axis
// (y = 0) the slice velocity is u_x(x, z) = sign(x - x_c) u(|x - x_c|, z) and
// w(x, z) = w(|x - x_c|, z). The 3-D field is divergence-free in cylindrical
// form, (1/r) d(r u)/dr + dw/dz = 0 (checked below and in the tests), but the
// slice is NOT divergence-free in 2-D: du_x/dx + dw/dz = du/dr + dw/dz = -u/r,
// a sink where the outflow leaves the plane sideways (dv_y/dy = u/r at y = 0).
// Its in-plane vorticity zeta = dw/dx - du_x/dz = sign(x - x_c) (dw/dr -
// du/dz) is minus the azimuthal vorticity of the ring; in axisymmetric flow it
// is not conserved along streamlines (eta/r is), so the 2-D rotational
// iteration's transport of onset vorticity along streamlines is only an
// approximation for this slice. See flight.hpp for how stations use it.
//
// Outside a gridded field's extent the wind is clamped to the edge: the
// position is clamped into the grid rectangle before interpolating, so the
// field continues constant along the outward normal.
#pragma once

#include <array>
#include <string>
#include <variant>
#include <vector>

namespace shearfoil::solver {

// ---------------------------------------------------------------- units

inline constexpr double metres_per_foot = 0.3048;
inline constexpr double metres_per_second_per_knot = 1852.0 / 3600.0;

enum class length_unit { m, ft };
enum class speed_unit { m_per_s, ft_per_s, knot };

// Factor that converts a value in `u` to metres (or metres per second).
double to_metres(length_unit u);
double to_metres_per_second(speed_unit u);

// ---------------------------------------------------------------- winds

struct earth_wind {
  double u = 0.0;  // m/s along +x
  double w = 0.0;  // m/s upward
};

enum class interpolation {
  bilinear,     // bilinear over the grid cell that holds the point (default)
  four_corner,  // the seed's eq. 4.7 on the computational square's corners
};

// A regular (x, z) grid of winds; node (i, j) sits at (x0 + i dx, z0 + j dz)
// and its values at index k = j * nx + i (x fastest).
struct gridded_wind {
  double x0 = 0.0, z0 = 0.0;  // m, position of node (0, 0)
  double dx = 1.0, dz = 1.0;  // m, spacing (> 0)
  int nx = 0, nz = 0;         // nodes in x and z (>= 2 each)
  std::vector<double> u, w;   // m/s, nx * nz each

  // Empty when usable; otherwise "field: rule" for the first violation.
  std::string validate() const;

  // Bilinear interpolation, clamped to the edge outside the grid. Requires a
  // valid field (validate() empty).
  earth_wind at(double x, double z) const;
  // Derivatives of the bilinear interpolant (1/s): du/dx, du/dz, dw/dx, dw/dz.
  // Zero across a clamped direction.
  std::array<double, 4> gradient(double x, double z) const;

  // Converts positions given in `length` and winds given in `speed` to m and
  // m/s in place.
  void convert_to_si(length_unit length, speed_unit speed);
};

// The four corner winds of a rectangle, counter-clockwise from lower left
// (the seed's SUBAREA numbering 1..4: corner i carries the area of the
// sub-rectangle diagonally opposite it).
struct corner_winds {
  std::array<earth_wind, 4> w;  // lower-left, lower-right, upper-right, upper-left
};

// The seed's area-weighted interpolation (eq. 4.7, SUBAREA + WINTPL):
//   W_p = sum_i W_i A_i / sum_j A_j,
// with A_i the area between p and the corner diagonally opposite corner i, on
// the rectangle [xl, xr] x [zl, zu]. Inside the rectangle the weights are
// A_1/sum A = (1 - t)(1 - s) etc. with t, s the fractional position, i.e. the
// rule IS bilinear interpolation of the four corner values (tested). Points
// outside are clamped onto the rectangle (SUBAREA's absolute values would
// extrapolate with wrong weights there).
earth_wind four_corner(const corner_winds& c, double xl, double xr, double zl, double zu, double x, double z);

// ---------------------------------------------------------------- microburst

// Oseguera & Bowles (1988, NASA TM-100632) axisymmetric downburst:
//   u(r, z) = (lambda R^2 / 2r) [1 - exp(-(r/R)^2)] [exp(-z/z*) - exp(-z/eps)]
//   w(r, z) = -lambda exp(-(r/R)^2) [eps (exp(-z/eps) - 1) - z* (exp(-z/z*) - 1)]
// u radial (outward positive), w vertical (upward positive; negative: a
// downdraft). Checked here against continuity: (1/r) d(r u)/dr =
// lambda exp(-(r/R)^2) h(z) with h(z) = exp(-z/z*) - exp(-z/eps), and
// dw/dz = -lambda exp(-(r/R)^2) h(z), so the sum vanishes identically; w = 0 at
// the ground and u = 0 on the axis and at the ground. The transcription is
// consistent as given (no correction was needed).
//
// Derived facts (ours, tested):
//  - at each height the outflow peaks at r/R = x_p with (1 + 2 x_p^2)
//    exp(-x_p^2) = 1, x_p = 1.12091..., where u = 0.31908... lambda R h(z);
//  - h(z) peaks at z_m = ln(z*/eps) z* eps / (z* - eps) (for z* > eps), so the
//    overall maximum outflow is 0.31908 lambda R h(z_m);
//  - the downdraft is strongest on the axis and tends to -lambda (z* - eps)
//    with altitude.
// The defaults are ours (the paper's tables were not available to us), chosen
// for JAWS-like strength as the dissertation describes its data (winds below
// about 20 kt): R = 1000 m, maximum outflow 10 m/s at 60 m, z* = 200 m, which
// gives eps = 25.37 m, lambda = 0.04845 1/s and an axis downdraft of 1.9, 5.4,
// 7.0 and 7.8 m/s at 250, 750, 1250 and 1750 ft; see default_microburst(). A
// default-constructed microburst has lambda = 0: calm air.
struct microburst {
  double lambda = 0.0;      // 1/s, scaling
  double radius = 1000.0;   // m, R: downdraft radius
  double z_star = 200.0;    // m, z*: characteristic depth of the outflow
  double epsilon = 25.0;    // m, eps: characteristic height of the ground layer
  double x_center = 0.0;    // m, axis position along the corridor

  std::string validate() const;  // empty when usable, else "field: rule"

  double radial(double r, double z) const;    // u(r, z), m/s
  double vertical(double r, double z) const;  // w(r, z), m/s
  // d u / d r, d u / d z, d w / d r (analytic).
  double radial_dr(double r, double z) const;
  double radial_dz(double r, double z) const;
  double vertical_dr(double r, double z) const;

  // The slice through the axis (see the file comment).
  earth_wind at(double x, double z) const;
  double slice_vorticity(double x, double z) const;   // dw/dx - du_x/dz, 1/s
  double slice_divergence(double x, double z) const;  // du_x/dx + dw/dz = -u/r
};

// Physical targets for a microburst.
struct microburst_targets {
  double radius = 1000.0;               // m, R
  double max_outflow = 10.0;            // m/s, peak radial wind (at r = 1.1209 R)
  double max_outflow_altitude = 60.0;   // m, z_m: altitude of that peak
  double outflow_depth = 200.0;         // m, z* (> z_m)
  double x_center = 0.0;                // m
};

// The microburst with those targets: eps solves z_m = ln(z*/eps) z* eps /
// (z* - eps) (monotone in eps on (0, z*), bisection), then lambda = u_max /
// (0.31908 R h(z_m)). Throws std::invalid_argument naming the field when a
// target is out of range (all > 0, z_m < z*).
microburst make_microburst(const microburst_targets& t);
microburst default_microburst();

// x_p = r/R of the peak outflow: the root of (1 + 2x^2) exp(-x^2) = 1.
double microburst_peak_radius_ratio();
// max over x of (1 - exp(-x^2)) / (2x): u_peak = this * lambda R h(z).
double microburst_peak_factor();
// z_m = argmax h(z) for the given z*, eps (z* != eps).
double microburst_peak_altitude(double z_star, double epsilon);

// ---------------------------------------------------------------- either

using wind_model = std::variant<microburst, gridded_wind>;

std::string validate(const wind_model& m);
earth_wind wind_at(const wind_model& m, double x, double z);
// In-plane vorticity dw/dx - du/dz of the model (1/s).
double wind_vorticity(const wind_model& m, double x, double z);

}  // namespace shearfoil::solver
