// Wind fields and cases shared by the flight tests.
#pragma once

#include "shearfoil/solver.hpp"
#include "shearfoil/solver/wind_field.hpp"

namespace shearfoil::solver::testing {

// A constant wind (u, w) on a 13 x 5 grid over x = -3000..3000 m, z = 0..2000 m.
inline gridded_wind constant_field(double u, double w) {
  gridded_wind g;
  g.x0 = -3000.0;
  g.z0 = 0.0;
  g.dx = 500.0;
  g.dz = 500.0;
  g.nx = 13;
  g.nz = 5;
  g.u.assign(65, u);
  g.w.assign(65, w);
  return g;
}

// u = a + b z, w = c + d x (m/s, x and z in m): bilinear, so interpolated
// exactly; divergence free; vorticity d - b everywhere.
inline gridded_wind linear_field(double a, double b, double c, double d) {
  gridded_wind g = constant_field(0, 0);
  for (int j = 0; j < g.nz; ++j)
    for (int i = 0; i < g.nx; ++i) {
      const std::size_t k = static_cast<std::size_t>(j) * g.nx + i;
      g.u[k] = a + b * (g.z0 + j * g.dz);
      g.w[k] = c + d * (g.x0 + i * g.dx);
    }
  return g;
}

// The seed's cambered Joukowski airfoil at an attitude.
inline solve_case cambered_joukowski(double alpha_deg) {
  solve_case c;
  c.shape = joukowski{{-0.05, 0.05}, 0.5};
  c.alpha_deg = alpha_deg;
  return c;
}

}  // namespace shearfoil::solver::testing
