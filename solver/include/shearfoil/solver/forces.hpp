// Forces stage: pressure coefficient from Bernoulli along the stagnation
// streamline, and Cl, Cd, Cm by integrating it over the closed contour.
//
// Cp_i = (U_inf^2 - V_s,i^2) / U_ref^2 (eq. 2.10 with the total head of the body
// streamline). Cp is taken piecewise linear along the contour through its
// control-point values (node values interpolated by arc length; the trailing
// edge node gets the mean of the two trailing-edge panels, as AEROFR), and the
// integrals are exact for that interpolant. Moments are nose-up positive.
#pragma once

#include <Eigen/Dense>

#include "shearfoil/solver/geometry.hpp"

namespace shearfoil::solver {

struct force_coefficients {
  double cl = 0, cd = 0;     // normal and along the headwind direction (cos a, sin a)
  double cx = 0, cy = 0;     // body axes
  double cm_le = 0, cm_c4 = 0;
};

force_coefficients integrate_forces(const panel_geometry& g, const Eigen::VectorXd& cp, double alpha);

}  // namespace shearfoil::solver
