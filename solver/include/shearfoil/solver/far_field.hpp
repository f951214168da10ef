// Coupling between the panels and the vorticity grid by near/far splitting.
//
// A rotational iteration needs, every pass, the panels' stream function at
// every grid node and the grid cells' velocity at every control point. Summed
// directly both cost (grid nodes x panels) kernel evaluations (10 M at S 40,
// G 161, N 400, with logarithms and arctangents), which is what made refined
// solves take tens of seconds. Both are smooth far from the airfoil, where a
// truncated Laurent (multipole) or Taylor (local) expansion about the interior
// point c reproduces them:
//  - panels -> nodes: for |p - c| >= 2 rho (rho: the farthest panel node from
//    c), psi_vortex = Re[a_0 log w - sum_k a_k / (k w^k)] and psi_source =
//    q angle(w) - Im sum_k b_k / (k w^k), w = p - c, with moments a_k =
//    sum_j gamma_j int_j (s - c)^k ds (b_k the same with sigma) computed
//    exactly per flat panel; nearer nodes use the exact panel integrals.
//  - cells -> control points: cells farther than 3h from every control point
//    are point vortices in the solver's discretisation already; beyond
//    max(2 rho_c, rho_c + 3h) (rho_c: the farthest control point) their sum is
//    the local expansion u - i v = (i / 2 pi) sum_p L_p (z - c)^p, L_p =
//    sum_k zeta_k h^2 / (z_k - c)^(p+1); nearer cells use the exact cell
//    formulas (vorticity_grid::unit_cell_velocity).
// The truncation order makes both expansions agree with the direct sums to
// about 1e-13 relative (ratio of radii 1/2, order 44): the results are those
// of the direct sums, at O((nodes + panels) x order) per pass.
#pragma once

#include <Eigen/Dense>
#include <atomic>
#include <complex>
#include <vector>

#include "shearfoil/solver/geometry.hpp"
#include "shearfoil/solver/rotational.hpp"

namespace shearfoil::solver {

class grid_coupling {
 public:
  // Builds the near tables and expansion data for grid `grid` (its nodes,
  // outside fractions and spacing) and panels `g`. When `cancel` becomes true
  // it stops early; the caller checks the flag and drops the object.
  grid_coupling(const vorticity_grid& grid, const panel_geometry& g, const std::atomic<bool>* cancel = nullptr);

  // Stream function at every grid node of the panel sources sigma (with the
  // net-source term) and of the panel vortices gamma: out[k] += ...
  void add_source_stream(const Eigen::VectorXd& sigma, std::vector<double>& out) const;
  void add_vortex_stream(const Eigen::VectorXd& gamma, std::vector<double>& out) const;
  // Velocity at every control point of the cell vorticity zeta_prime (per node).
  void cell_velocity(const std::vector<double>& zeta_prime, std::vector<vec2>& out) const;

  int order() const { return order_; }
  std::size_t near_nodes() const { return near_nodes_.size(); }
  std::size_t near_cells() const { return near_cells_.size(); }

 private:
  using cplx = std::complex<double>;
  int order_ = 44;
  vec2 c_{0.0, 0.0};
  std::size_t count_ = 0;                 // grid nodes
  Eigen::MatrixXcd moments_;             // panels x (order + 1): int_j (s - c)^k ds
  std::vector<double> length_;           // panel lengths
  std::vector<int> near_nodes_, far_nodes_;
  Eigen::MatrixXd near_ps_, near_pv_;    // near nodes x panels: exact stream functions
  std::vector<cplx> far_w_;              // far nodes: 1 / (p - c)
  std::vector<double> far_log_, far_angle_;  // ln |p - c|, downstream-cut angle of p - c
  std::vector<int> near_cells_, far_cells_;
  Eigen::MatrixXd near_cu_, near_cv_;    // control points x near cells
  std::vector<cplx> far_t_;              // far cells: 1 / (z_k - c)
  Eigen::MatrixXcd cp_powers_;           // control points x (order + 1): (z_i - c)^p
  double h2_ = 0.0;
  void far_stream(const Eigen::VectorXd& s, bool source, std::vector<double>& out) const;
};

}  // namespace shearfoil::solver
