// Forces stage (PRESUR, AEROFR), integrating a piecewise-linear Cp exactly.
#include "shearfoil/solver/forces.hpp"

#include <cmath>

namespace shearfoil::solver {

force_coefficients integrate_forces(const panel_geometry& g, const Eigen::VectorXd& cp, double alpha) {
  const int n = g.size();
  // Cp at the nodes.
  std::vector<double> cn(n + 1);
  cn[0] = cn[n] = 0.5 * (cp[0] + cp[n - 1]);
  for (int k = 1; k < n; ++k) {
    const double d0 = g.length[k - 1] - g.cp_offset[k - 1];  // control k-1 -> node k
    const double d1 = g.cp_offset[k];                          // node k -> control k
    cn[k] = (cp[k - 1] * d1 + cp[k] * d0) / (d0 + d1);
  }
  force_coefficients f;
  double fx = 0, fy = 0, m_le = 0;
  for (int j = 0; j < n; ++j) {
    const double a = g.cp_offset[j], b = g.length[j] - a;
    const double c0 = cn[j], c1 = cp[j], c2 = cn[j + 1];
    const double I0 = a * (c0 + c1) / 2 + b * (c1 + c2) / 2;                          // int Cp ds
    const double I1 = a * a * (c0 / 6 + c1 / 3) + a * b * (c1 + c2) / 2 + b * b * (c1 / 6 + c2 / 3);  // int Cp s ds
    const vec2 nrm = g.normal(j), t = g.tangent(j), o = g.nodes[j];
    fx -= nrm.x * I0;
    fy -= nrm.y * I0;
    // nose-up moment about the LE: int Cp (r x n) ds, and r x n = r . t here.
    m_le += (o.x * t.x + o.y * t.y) * I0 + I1;
  }
  f.cx = fx;
  f.cy = fy;
  f.cl = -fx * std::sin(alpha) + fy * std::cos(alpha);
  f.cd = fx * std::cos(alpha) + fy * std::sin(alpha);
  f.cm_le = m_le;
  f.cm_c4 = m_le + 0.25 * fy;
  return f;
}

}  // namespace shearfoil::solver
