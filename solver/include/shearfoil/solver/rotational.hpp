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

 private:
  int n_;
  double h_, x0_, y0_;
  domain d_;
  std::vector<int> inflow_;  // node indices of the inflow boundary, psi increasing
  std::shared_ptr<const std::vector<vec2>> node_store_;
  std::shared_ptr<const std::vector<unsigned char>> blocked_store_;
  const std::vector<vec2>& nodes_;
  const std::vector<unsigned char>& blocked_;
  const onset_model* onset_;
  void set_onset();
  std::vector<double> u0_, v0_, zeta0_, psi0_;
  std::shared_ptr<grid_convolver> conv_;  // kernels: 0 = u, 1 = v, 2 = psi of a unit cell
};

// Fourth-order first derivative of equally spaced samples f at index i (eq.
// 4.10: central where two neighbours exist on each side, one-sided otherwise).
double fourth_order_derivative(const double* f, int stride, int count, int i, double h);

// Exact velocity and stream function at p of a square h x h cell of unit
// vorticity centred at c.
vec2 cell_velocity_exact(vec2 p, vec2 c, double h);
double cell_stream_exact(vec2 p, vec2 c, double h);

}  // namespace shearfoil::solver
