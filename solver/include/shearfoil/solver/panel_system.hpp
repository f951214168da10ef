// Panel-system stage: the onset flow split along and normal to the zero-lift
// line (chapter II.C, eqs. 2.20-2.21). The component along the zero-lift line
// (which makes no lift) fixes the source strengths; the normal component, plus
// the normal velocity of any perturbation vorticity (eq. 3.44), fixes the vortex
// strengths, with the last row replaced by the Kutta condition of equal surface
// speed on the two trailing-edge panels (eq. 4.8). Both matrices are LU
// factorised (partial pivoting) once and reused by every iteration.
//
// Deviations from the dissertation, measured against the exact conformal
// solutions (tests/solver/test_exact_solutions.cpp, docs/validation.md):
//  - Points. The source system's normal condition, the onset samples and the
//    surface speed (Cp) are at the panel midpoints; only the vortex system's
//    normal condition stays at the collocation points RCP from the
//    leading-edge end (at the midpoint the vortex self term vanishes and an
//    odd-even mode is free). The seed evaluates everything at RCP, where the
//    constant-strength panels' end singularities leave an O(l) error in the
//    tangential speed: uniform-flow Cl of the symmetric Joukowski at 10 deg,
//    100 panels, +0.47 % there, -0.02 % at the midpoints.
//  - Split, for non-uniform onsets only: the vortex system takes only the
//    normal component of the contour-mean onset (a uniform field, whose normal
//    component the vortex panels can produce); the rest of the onset goes to
//    the source system, with a uniform onset along the normal to the zero-lift
//    line moved with it so that the source-only flow leaves the trailing edge
//    with equal speeds (split_sources()). Uniform onsets are split exactly as
//    the dissertation does.
//  - Kutta: the two trailing-edge speeds are extrapolated to the edge from
//    the last two panels on each side before they are equated.
//
// Unknowns are the seed's sigma/2pi and gamma/2pi.
#pragma once

#include <Eigen/Dense>
#include <atomic>
#include <vector>

#include "shearfoil/solver/geometry.hpp"
#include "shearfoil/solver/influence.hpp"

namespace shearfoil::solver {

// Thrown by a set-up step that saw its cancel flag raised.
struct set_up_canceled {};

class panel_system {
 public:
  // zero_lift_angle: angle of attack of zero lift (radians, negative for
  // positive camber). Throws std::runtime_error when a matrix is singular,
  // and set_up_canceled when `cancel` is raised (read between the influence
  // matrices and each of the two LU factorisations).
  panel_system(const panel_geometry& g, double zero_lift_angle, const std::atomic<bool>* cancel = nullptr);

  // Source strengths for onset velocities v0 at the control points (eq. 2.20),
  // with the Kutta-compatible split of split_sources().
  Eigen::VectorXd solve_sources(const std::vector<vec2>& v0) const;
  // Source strengths whose normal velocity at the control points is vn (a
  // transpiration velocity, outward positive; the viscous displacement
  // effect): the source matrix with right-hand side vn. Added to
  // solve_sources(v0) it makes V . n = vn on the surface.
  Eigen::VectorXd solve_transpiration_sources(const Eigen::VectorXd& vn) const;
  // The same, and the uniform onset speed `shift` (along e_n, normal to the
  // zero-lift line) moved from the vortex to the source system so that the
  // source-only flow of a non-uniform onset leaves the trailing edge with equal
  // speeds on both sides. Zero for a uniform onset. solve_vortices() applies the
  // same shift, so the two right-hand sides still sum to -V0 . n.
  Eigen::VectorXd split_sources(const std::vector<vec2>& v0, double& shift) const;
  // Vortex strengths (eq. 2.21 with Kutta row 4.8); `extra` is the velocity of
  // the perturbation vorticity at the control points (empty for none).
  Eigen::VectorXd solve_vortices(const std::vector<vec2>& v0, const Eigen::VectorXd& sigma,
                                 const std::vector<vec2>& extra) const;
  // The same with the two trailing-edge panels' normal rows replaced by their
  // length-weighted mean (and the Kutta row), instead of dropping the last
  // panel's: the system is then mirror-equivariant. solve_vortices answers a
  // change of the Kutta row that does not scale with the onset (the viscous
  // coupling's transpiration and wake) with a trailing-edge sawtooth that is
  // not (gamma_1 = +0.159, gamma_N = -0.336 per unit Kutta residual, NACA
  // 0012, 160 panels), which made the coupled 0012's Cl differ by 4.4e-3
  // between +-2 deg. Used by the viscous coupling (solve_viscous); for the
  // inviscid 0012 and 2412 at 160 panels both give the same Cl to 1e-6.
  Eigen::VectorXd solve_vortices_symmetric(const std::vector<vec2>& v0, const Eigen::VectorXd& sigma,
                                           const std::vector<vec2>& extra) const;
  // Tangential surface velocity at the control points (eq. 3.45).
  Eigen::VectorXd surface_speed(const std::vector<vec2>& v0, const Eigen::VectorXd& sigma,
                                const Eigen::VectorXd& gamma, const std::vector<vec2>& extra) const;

  // Length-weighted mean of the onset over the contour (the uniform part
  // of the split).
  vec2 mean_onset(const std::vector<vec2>& v0) const;

  const influence_matrices& matrices() const { return m_; }
  const panel_geometry& geometry() const { return g_; }
  vec2 zero_lift_direction() const { return et_; }
  // True when the trailing-edge angle is below cusp_angle and the source
  // system's last row is replaced by sigma_1 = sigma_N.
  bool cusped_trailing_edge() const { return cusped_; }
  static constexpr double cusp_angle = 0.05;  // radians (2.9 deg)

 private:
  const panel_geometry& g_;
  influence_matrices m_;
  Eigen::VectorXd vortex_solve(const std::vector<vec2>& v0, const Eigen::VectorXd& sigma,
                               const std::vector<vec2>& extra, bool symmetric) const;
  Eigen::PartialPivLU<Eigen::MatrixXd> source_lu_, vortex_lu_, vortex_sym_lu_;
  double te_w0_ = 0.5;  // weight of the first trailing-edge panel's normal row (symmetric variant)
  vec2 et_, en_;  // unit vectors along and normal to the zero-lift line
  Eigen::VectorXd sigma_normal_;  // sources of a unit onset along en_
  Eigen::VectorXd kutta_w_;       // weights of the Kutta functional on the surface speeds
  double kutta_normal_ = 0.0;     // their trailing-edge speed sum (Kutta row)
  bool cusped_ = false;
};

}  // namespace shearfoil::solver
