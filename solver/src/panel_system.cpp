// Panel-system stage: RHS1/RHS2/LASTRW of program AIRFOIL, written from
// eqs. 2.20, 2.21 and 4.8, with the deviations described in panel_system.hpp.
#include "shearfoil/solver/panel_system.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>

namespace shearfoil::solver {
namespace {
double dot(vec2 a, vec2 b) { return a.x * b.x + a.y * b.y; }
}  // namespace

panel_system::panel_system(const panel_geometry& g, double zero_lift_angle, const std::atomic<bool>* cancel)
    : g_(g), m_(control_point_influence(g)) {
  const auto check_cancel = [cancel] {
    if (cancel && cancel->load(std::memory_order_relaxed)) throw set_up_canceled{};
  };
  check_cancel();
  // Zero-lift line: the onset direction of zero lift, (cos a0, sin a0).
  et_ = {std::cos(zero_lift_angle), std::sin(zero_lift_angle)};
  en_ = {-std::sin(zero_lift_angle), std::cos(zero_lift_angle)};
  const int n = g.size();
  // Near-cusped trailing edge: the two trailing-edge panels nearly coincide
  // with opposite normals, and a doublet mode sigma_1 = -sigma_N becomes
  // invisible to every boundary condition (and to the Kutta condition). The
  // source system is then ill-conditioned and, whenever the onset varies across
  // the trailing edge (shear), that mode is excited and grows without bound as
  // the panels are refined. Its two rows carry the same information, so the
  // last one is replaced by sigma_1 = sigma_N (the symmetric sources a cusp
  // needs); tests/solver/test_cp_smoothness.cpp and the cusped Joukowski
  // cases of test_exact_solutions.cpp converge with it.
  Eigen::MatrixXd S = m_.In;
  const double te_angle = std::abs(std::remainder(g.theta[0] - g.theta[n - 1] - std::numbers::pi, 2.0 * std::numbers::pi));
  cusped_ = te_angle < cusp_angle;
  if (cusped_) {
    S.row(n - 1).setZero();
    S(n - 1, 0) = 1.0;
    S(n - 1, n - 1) = -1.0;
  }
  source_lu_.compute(S);
  check_cancel();
  // Kutta functional: the signed surface speeds of the two trailing-edge
  // panels, each extrapolated linearly in arc length from the midpoints of the
  // last two panels on its side to the trailing edge, summed (eq. 4.8 imposes
  // the sum at the midpoints themselves). The extrapolation removes the O(l)
  // difference the two sides' speed gradients make between the midpoints of
  // the last panels, which at a cusp with loading is first order in 1/N (the
  // lift that shear adds, symmetric Joukowski, alpha 10, 100 panels: +1.32 %
  // at the midpoints, +0.67 % extrapolated).
  {
    kutta_w_ = Eigen::VectorXd::Zero(n);
    const double d0 = g.cp_offset[0], d1 = g.length[0] + g.cp_offset[1];
    const double e0 = g.length[n - 1] - g.cp_offset[n - 1], e1 = g.length[n - 1] + g.length[n - 2] - g.cp_offset[n - 2];
    const double cl = d0 / (d1 - d0), cu = e0 / (e1 - e0);
    kutta_w_[0] = 1.0 + cl;
    kutta_w_[1] = -cl;
    kutta_w_[n - 1] = 1.0 + cu;
    kutta_w_[n - 2] = -cu;
  }
  // Source solution of a unit onset along e_n (normal to the zero-lift line)
  // and its trailing-edge speed sum, for the Kutta-compatible split below.
  {
    Eigen::VectorXd r(n);
    for (int i = 0; i < n; ++i) r[i] = -dot(en_, g.normal(i));
    if (cusped_) r[n - 1] = 0.0;
    sigma_normal_ = source_lu_.solve(r);
    Eigen::VectorXd t(n);
    for (int i = 0; i < n; ++i) t[i] = dot(en_, g.tangent(i));
    kutta_normal_ = kutta_w_.dot(t + m_.It * sigma_normal_);
  }
  // Vortex normal influence D^n = -I^t at the collocation points (RCP); the
  // Kutta row is the Kutta functional of D^t = I^n at the midpoints.
  Eigen::MatrixXd D = -collocation_tangential_influence(g);
  // The mirror-symmetric variant (solve_vortices_symmetric): row 1 is the
  // length-weighted mean of the two trailing-edge panels' normal rows.
  te_w0_ = g.length[0] / (g.length[0] + g.length[n - 1]);
  Eigen::MatrixXd Ds = D;
  Ds.row(0) = te_w0_ * D.row(0) + (1.0 - te_w0_) * D.row(n - 1);
  Ds.row(n - 1) = kutta_w_.transpose() * m_.In;
  vortex_sym_lu_.compute(Ds);
  D.row(n - 1) = kutta_w_.transpose() * m_.In;
  vortex_lu_.compute(D);
  check_cancel();
  const double rs = source_lu_.rcond(), rv = vortex_lu_.rcond();
  if (!(rs > 1e-15) || !(rv > 1e-15))
    throw std::runtime_error("panel system is singular (reciprocal condition " + std::to_string(std::min(rs, rv)) + ")");
}

vec2 panel_system::mean_onset(const std::vector<vec2>& v0) const {
  vec2 mean{0.0, 0.0};
  double length = 0.0;
  for (int i = 0; i < g_.size(); ++i) {
    mean.x += v0[i].x * g_.length[i];
    mean.y += v0[i].y * g_.length[i];
    length += g_.length[i];
  }
  return {mean.x / length, mean.y / length};
}

Eigen::VectorXd panel_system::split_sources(const std::vector<vec2>& v0, double& shift) const {
  const int n = g_.size();
  // The onset as its contour mean V (uniform) plus the rest, v0 = V + v'.
  // The source system takes V's component along the zero-lift line (the
  // dissertation's split, eq. 2.20) and ALL of v'. The vortex system takes
  // only V's normal component (solve_vortices). Only a uniform field's normal
  // component lies in the range of the vortex panels' normal velocities at the
  // collocation points; any other part (v' . e_n is not divergence-free, so its
  // flux through the contour is not zero) excites a leading-edge odd-even mode
  // of the vortex strengths (sawtooth of +-0.2 in the surface speed at the
  // nose, Joukowski, 200 panels, alpha 10, K 0.3), which is what made the lift
  // that shear adds converge only like 1/N and with the wrong sign of error.
  // Sources absorb any normal velocity, so v' goes there whole.
  const vec2 mean = mean_onset(v0);
  Eigen::VectorXd rm(n), rv(n);
  for (int i = 0; i < n; ++i) {
    rm[i] = -dot(mean, et_) * dot(et_, g_.normal(i));
    rv[i] = -dot({v0[i].x - mean.x, v0[i].y - mean.y}, g_.normal(i));
  }
  if (cusped_) rm[n - 1] = rv[n - 1] = 0.0;
  const Eigen::VectorXd sigma_varying = source_lu_.solve(rv);
  // Kutta-compatible split. The source-only flow of v' turns around the
  // trailing edge with a velocity singularity (r^-1/2 at a cusp, r^-0.47 at
  // 18 deg), which the vortex system would have to cancel through the Kutta
  // row: two singular fields, each poorly resolved by constant-strength panels
  // near the edge, cancel with an O(1) error that does not shrink with
  // refinement. So a uniform onset shift * e_n is moved from the vortex system
  // to the source system, with shift chosen so that the source flow's two
  // trailing-edge speeds cancel (their sum is zero). e_n is uniform and
  // divergence-free, so both systems stay solvable and their sum is still
  // -V0 . n; for a uniform onset v' = 0, shift = 0, and the split is the
  // dissertation's.
  Eigen::VectorXd along(n);
  for (int i = 0; i < n; ++i) along[i] = dot({v0[i].x - mean.x, v0[i].y - mean.y}, g_.tangent(i));
  const double k = kutta_w_.dot(along + m_.It * sigma_varying);
  shift = std::abs(kutta_normal_) > 0.0 ? -k / kutta_normal_ : 0.0;
  return source_lu_.solve(rm) + sigma_varying + shift * sigma_normal_;
}

Eigen::VectorXd panel_system::solve_sources(const std::vector<vec2>& v0) const {
  double shift = 0.0;
  return split_sources(v0, shift);
}

Eigen::VectorXd panel_system::solve_transpiration_sources(const Eigen::VectorXd& vn) const {
  Eigen::VectorXd r = vn;
  if (cusped_) r[g_.size() - 1] = 0.0;
  return source_lu_.solve(r);
}

Eigen::VectorXd panel_system::solve_vortices(const std::vector<vec2>& v0, const Eigen::VectorXd& sigma,
                                             const std::vector<vec2>& extra) const {
  return vortex_solve(v0, sigma, extra, false);
}

Eigen::VectorXd panel_system::solve_vortices_symmetric(const std::vector<vec2>& v0, const Eigen::VectorXd& sigma,
                                                       const std::vector<vec2>& extra) const {
  return vortex_solve(v0, sigma, extra, true);
}

Eigen::VectorXd panel_system::vortex_solve(const std::vector<vec2>& v0, const Eigen::VectorXd& sigma,
                                           const std::vector<vec2>& extra, bool symmetric) const {
  const int n = g_.size();
  const bool has_extra = !extra.empty();
  Eigen::VectorXd r(n);
  double shift = 0.0;  // the uniform onset moved to the source system (split_sources)
  split_sources(v0, shift);
  const vec2 mean = mean_onset(v0);
  for (int i = 0; i < n - 1; ++i) {
    r[i] = -(dot(mean, en_) - shift) * dot(en_, g_.normal(i));
    if (has_extra) r[i] -= dot(extra[i], g_.normal(i));
  }
  // Kutta (eq. 4.8, extrapolated to the edge): V_s(1) + V_s(N) = 0 with the
  // full onset velocity.
  Eigen::VectorXd vt = m_.It * sigma;
  for (int i = 0; i < n; ++i) {
    vt[i] += dot(v0[i], g_.tangent(i));
    if (has_extra) vt[i] += dot(extra[i], g_.tangent(i));
  }
  if (symmetric) {
    double rn = -(dot(mean, en_) - shift) * dot(en_, g_.normal(n - 1));
    if (has_extra) rn -= dot(extra[n - 1], g_.normal(n - 1));
    r[0] = te_w0_ * r[0] + (1.0 - te_w0_) * rn;
  }
  r[n - 1] = -kutta_w_.dot(vt);
  return symmetric ? vortex_sym_lu_.solve(r) : vortex_lu_.solve(r);
}

Eigen::VectorXd panel_system::surface_speed(const std::vector<vec2>& v0, const Eigen::VectorXd& sigma,
                                            const Eigen::VectorXd& gamma, const std::vector<vec2>& extra) const {
  const int n = g_.size();
  // V_s = V0 . t + I^t sigma + D^t gamma (+ perturbation vorticity), D^t = I^n.
  Eigen::VectorXd vs = m_.It * sigma + m_.In * gamma;
  for (int i = 0; i < n; ++i) {
    vs[i] += dot(v0[i], g_.tangent(i));
    if (!extra.empty()) vs[i] += dot(extra[i], g_.tangent(i));
  }
  return vs;
}

}  // namespace shearfoil::solver
