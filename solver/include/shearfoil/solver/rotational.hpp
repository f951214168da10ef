// Rotational-iteration stage (chapter IV): the G x G grid over the S x S
// square, the onset vorticity on it by fourth-order differences (eq. 4.10), the
// velocity of the perturbation vorticity zeta' = zeta - zeta0 (the area
// integral of eq. 3.44 and its x, y and tangential forms), the stream function
// (eq. 4.1) and the transport of vorticity along streamlines from the inflow
// boundary (VORFLD).
//
// Discretisation choices (ours, not the seed's IMSL quadratures):
//  - zeta' is piecewise constant on the h x h cell around each node; a cell's
//    velocity is its exact closed form within three cells of the target and a
//    point vortex of strength zeta' h^2 beyond (relative error < 1e-3 there).
//    Grid-to-grid sums use a translation-invariant table of the exact cell
//    kernel, applied as a linear convolution by FFT (zero-padded to 2G - 1,
//    Eigen's kissfft): O(G^2 log G) per field instead of O(G^4).
//  - psi is evaluated in closed form (onset, panels, cells), not by the seed's
//    line integrals (eq. 4.1) of interpolated velocities: grid lines that pass
//    next to the stagnation point make those integrals wrong by O(1) there,
//    which puts the wrong upstream vorticity on exactly the nodes that matter.
//  - The inflow table (psi, zeta0) along the inflow boundary is refined four
//    times between nodes by cubic interpolation before the lookup.
//  - Nodes inside the airfoil (or within 1e-6 chord of it) carry zeta' = 0.
#pragma once

#include <Eigen/Dense>
#include <atomic>
#include <complex>
#include <memory>
#include <vector>

#include "shearfoil/solver/geometry.hpp"
#include "shearfoil/solver/onset.hpp"

namespace shearfoil::solver {

// Linear 2-D convolution of n x n fields with fixed (2n-1) x (2n-1) kernels
// by FFT: out(t) = sum_s f(s) K(t - s).
class grid_convolver {
 public:
  grid_convolver(int n, const std::vector<std::vector<double>>& kernels);  // each (2n-1)^2, index (dj+n-1)(2n-1)+(di+n-1)
  ~grid_convolver();
  grid_convolver(const grid_convolver&) = delete;
  grid_convolver& operator=(const grid_convolver&) = delete;
  // Convolves f (n*n, row-major j*n+i) with kernel k. When `cancel` becomes
  // true it stops early, leaving `out` unusable (the caller checks the flag).
  void apply(const std::vector<double>& f, int k, std::vector<double>& out,
             const std::atomic<bool>* cancel = nullptr) const;

 private:
  struct impl;
  std::unique_ptr<impl> p_;
};

class vorticity_grid {
 public:
  // The onset must outlive the grid. When `cancel` becomes true during the
  // construction (blocked nodes: grid nodes x panels), it stops early and the
  // grid is unusable: the caller checks the flag and drops it.
  vorticity_grid(const domain& d, const panel_geometry& g, const onset_model& onset,
                 const std::atomic<bool>* cancel = nullptr);
  // The same grid (nodes, blocked nodes, kernel tables: shared, not copied)
  // with another onset: for many onsets over one airfoil and square.
  vorticity_grid(const vorticity_grid& same_grid, const onset_model& onset);

  int n() const { return n_; }
  double h() const { return h_; }
  vec2 node(int i, int j) const { return {x0_ + i * h_, y0_ + j * h_}; }
  int index(int i, int j) const { return j * n_ + i; }
  const std::vector<vec2>& nodes() const { return nodes_; }
  const std::vector<unsigned char>& blocked() const { return blocked_; }
  const std::vector<double>& onset_u() const { return u0_; }
  const std::vector<double>& onset_v() const { return v0_; }
  const std::vector<double>& onset_vorticity() const { return zeta0_; }

  // Velocity at p of the cell around node k with unit vorticity.
  vec2 unit_cell_velocity(std::size_t k, vec2 p) const;
  // Velocity at arbitrary points induced by the cell vorticity zeta_prime.
  vec2 vorticity_velocity(const std::vector<double>& zeta_prime, vec2 p) const;
  // Same at every grid node (table convolution).
  void vorticity_velocity_at_nodes(const std::vector<double>& zeta_prime, std::vector<double>& u,
                                   std::vector<double>& v) const;

  // Stream function of the cell vorticity at p, and at every node.
  double vorticity_stream(const std::vector<double>& zeta_prime, vec2 p) const;
  void vorticity_stream_at_nodes(const std::vector<double>& zeta_prime, std::vector<double>& psi,
                                 const std::atomic<bool>* cancel = nullptr) const;
  const std::vector<double>& onset_psi() const { return psi0_; }

  // New perturbation vorticity: each outside node takes the onset vorticity
  // found on the inflow boundary (inflow_boundary(), onset.hpp) at its own psi
  // (VORFLD).
  std::vector<double> transport(const std::vector<double>& psi) const;

  // New perturbation vorticity of a parallel headwind held by a stated datum
  // (upstream_datum, case.hpp): each outside node carries the upstream
  // vorticity of its streamline, omega_up(Y) - omega_up(n_k) with psi_up(Y) =
  // psi_k + shift (shift = psi_up(y_s) - psi_body), Y found by Newton's method
  // from n_k; no inflow boundary is involved. Cells cut by the contour carry
  // it times their outside fraction (inside nodes: Y = y_s), which makes the
  // body's edge second-order accurate instead of first.
  std::vector<double> held_vorticity(const std::vector<double>& psi, double shift, double y_s) const;
  // Fraction of node k's cell outside the airfoil (0 inside, 1 away from it).
  const std::vector<double>& outside_fraction() const { return outside_; }

  // Continuation beyond the square for a held datum: far from the airfoil a
  // jet is displaced by a slowly varying amount (about Gamma / (2 pi U) per
  // e-fold of distance), so its perturbation vorticity does not end at the
  // square. The displacement part of each side edge's column (least-squares
  // fit delta omega_up'(n), which has no net vorticity and no first moment) is
  // continued along the wind as strips, `reach` chords upstream of the left
  // edge and downstream of the right one. Measured: it halves the error that
  // the square's size leaves (against the independent Euler solution);
  // ignoring the logarithmic growth of delta beyond the edge is the rest.
  // reach <= 0: none.
  void set_continuation(double reach);
  // Least-squares displacement delta of the left (side 0) or right (1) edge
  // column, chords, and the velocity at p of that side's strips for unit delta.
  double edge_displacement(const std::vector<double>& zeta_prime, int side) const;
  vec2 continuation_unit_velocity(int side, vec2 p) const;
  vec2 continuation_velocity(const std::vector<double>& zeta_prime, vec2 p) const;
  double continuation_stream(const std::vector<double>& zeta_prime, vec2 p) const;
  void add_continuation_stream_at_nodes(const std::vector<double>& zeta_prime, std::vector<double>& psi) const;

 private:
  int n_;
  double h_, x0_, y0_;
  domain d_;
  std::vector<int> inflow_;  // node indices of the inflow boundary, psi increasing
  std::shared_ptr<const std::vector<vec2>> node_store_;
  std::shared_ptr<const std::vector<unsigned char>> blocked_store_;
  const std::vector<vec2>& nodes_;
  const std::vector<unsigned char>& blocked_;
  std::shared_ptr<const std::vector<double>> outside_store_;
  const std::vector<double>& outside_;
  const onset_model* onset_;
  void set_onset(const std::atomic<bool>* cancel = nullptr);  // stops early when cancel is raised
  std::vector<double> u0_, v0_, zeta0_, psi0_;
  std::shared_ptr<grid_convolver> conv_;  // kernels: 0 = u, 1 = v, 2 = psi of a unit cell
  double reach_ = 0.0, ca_ = 1.0, sa_ = 0.0;  // continuation length; wind direction
  std::vector<double> edge_shape_[2];  // per edge: omega_up'(n_j), the displacement profile
  std::vector<double> edge_psi_[2];    // per edge: stream function at the nodes for unit delta
  vec2 strip_velocity(int side, int j, vec2 p) const;
  double strip_stream(int side, int j, vec2 p) const;
};

// Fourth-order first derivative of equally spaced samples f at index i (eq.
// 4.10: central where two neighbours exist on each side, one-sided otherwise).
double fourth_order_derivative(const double* f, int stride, int count, int i, double h);

// Exact velocity and stream function at p of a square h x h cell of unit
// vorticity centred at c.
vec2 cell_velocity_exact(vec2 p, vec2 c, double h);
double cell_stream_exact(vec2 p, vec2 c, double h);

}  // namespace shearfoil::solver
