// Panel-system stage: RHS1/RHS2/LASTRW of program AIRFOIL, written from
// eqs. 2.20, 2.21 and 4.8.
#include "shearfoil/solver/panel_system.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>

namespace shearfoil::solver {
namespace {
double dot(vec2 a, vec2 b) { return a.x * b.x + a.y * b.y; }
}  // namespace

panel_system::panel_system(const panel_geometry& g, double zero_lift_angle)
    : g_(g), m_(control_point_influence(g)) {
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
  // Source solution of a unit onset along e_n (normal to the zero-lift line)
  // and its trailing-edge speed sum, for the Kutta-compatible split below.
  {
    Eigen::VectorXd r(n);
    for (int i = 0; i < n; ++i) r[i] = -dot(en_, g.normal(i));
    if (cusped_) r[n - 1] = 0.0;
    sigma_normal_ = source_lu_.solve(r);
    kutta_normal_ = dot(en_, g.tangent(0)) + dot(en_, g.tangent(n - 1)) + (m_.It.row(0) + m_.It.row(n - 1)).dot(sigma_normal_);
  }
  // Vortex normal influence D^n = -I^t; Kutta row: D^t_1j + D^t_Nj = I^n_1j + I^n_Nj.
  Eigen::MatrixXd D = -m_.It;
  D.row(n - 1) = m_.In.row(0) + m_.In.row(n - 1);
  vortex_lu_.compute(D);
  const double rs = source_lu_.rcond(), rv = vortex_lu_.rcond();
  if (!(rs > 1e-15) || !(rv > 1e-15))
    throw std::runtime_error("panel system is singular (reciprocal condition " + std::to_string(std::min(rs, rv)) + ")");
}

double panel_system::normal_flux_excess(const std::vector<vec2>& v0) const {
  // Mean normal velocity of the component normal to the zero-lift line, over
  // the contour. Zero for a uniform onset; non-zero when the onset varies and
  // the zero-lift line is not along it, because that component alone is not
  // divergence-free. Vortex panels carry no net flux, so the vortex system
  // cannot absorb it (its solution then diverges as panels are refined); it is
  // moved to the source system, which can. The sum of the two right-hand sides
  // is still -V0 . n, so the boundary condition is unchanged.
  double flux = 0.0, length = 0.0;
  for (int i = 0; i < g_.size(); ++i) {
    flux += dot(v0[i], en_) * dot(en_, g_.normal(i)) * g_.length[i];
    length += g_.length[i];
  }
  return flux / length;
}

Eigen::VectorXd panel_system::split_sources(const std::vector<vec2>& v0, double& shift) const {
  const int n = g_.size();
  Eigen::VectorXd r(n);
  const double excess = normal_flux_excess(v0);
  for (int i = 0; i < n; ++i) r[i] = -dot(v0[i], et_) * dot(et_, g_.normal(i)) - excess;
  if (cusped_) r[n - 1] = 0.0;
  Eigen::VectorXd sigma = source_lu_.solve(r);
  // Kutta-compatible split. The part of the onset along the zero-lift line
  // makes no lift and its flow around the body (sources only, no circulation)
  // leaves the trailing edge smoothly -- but only when that part is uniform.
  // When it varies (shear, jets), the source-only flow turns around the
  // trailing edge with a velocity singularity (r^-1/2 at a cusp, r^-0.47 at
  // 18 deg), and the vortex system must cancel it through the Kutta row. Two
  // singular fields, each poorly resolved by constant-strength panels near the
  // edge, cancel with an O(1) error that does not shrink with refinement
  // (the Joukowski linear-shear lift increment converged 6-10 % off). So the
  // non-uniform part's trailing-edge mismatch is removed from the source system
  // by moving a uniform onset shift * e_n from the vortex system to it, with
  // shift chosen so that the source flow's two trailing-edge speeds cancel
  // (their sum is zero). e_n is uniform and divergence-free, so both systems
  // stay solvable and their sum is still -V0 . n; for a uniform onset shift = 0
  // and the dissertation's split is unchanged. The mean onset is taken out first
  // so that a uniform onset keeps exactly the dissertation's split (its own
  // small discrete Kutta residual is a discretisation error of order 1/N).
  vec2 mean{0.0, 0.0};
  double length = 0.0;
  for (int i = 0; i < n; ++i) {
    mean.x += v0[i].x * g_.length[i];
    mean.y += v0[i].y * g_.length[i];
    length += g_.length[i];
  }
  mean = {mean.x / length, mean.y / length};
  Eigen::VectorXd rm(n);
  for (int i = 0; i < n; ++i) rm[i] = -dot(mean, et_) * dot(et_, g_.normal(i));
  if (cusped_) rm[n - 1] = 0.0;
  const Eigen::VectorXd sigma_varying = sigma - source_lu_.solve(rm);
  const auto along = [&](int i) { return dot(v0[i], et_) - dot(mean, et_); };
  const int a = 0, b = n - 1;
  const double k = along(a) * dot(et_, g_.tangent(a)) + along(b) * dot(et_, g_.tangent(b)) +
                   (m_.It.row(a) + m_.It.row(b)).dot(sigma_varying);
  shift = std::abs(kutta_normal_) > 0.0 ? -k / kutta_normal_ : 0.0;
  sigma += shift * sigma_normal_;
  return sigma;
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
  const int n = g_.size();
  const bool has_extra = !extra.empty();
  Eigen::VectorXd r(n);
  const double excess = normal_flux_excess(v0);
  double shift = 0.0;  // the uniform onset moved to the source system (split_sources)
  split_sources(v0, shift);
  for (int i = 0; i < n - 1; ++i) {
    r[i] = -(dot(v0[i], en_) - shift) * dot(en_, g_.normal(i)) + excess;
    if (has_extra) r[i] -= dot(extra[i], g_.normal(i));
  }
  // Kutta (eq. 4.8): V_s(1) + V_s(N) = 0 with the full onset velocity.
  const int a = 0, b = n - 1;
  double k = dot(v0[a], g_.tangent(a)) + dot(v0[b], g_.tangent(b)) + (m_.It.row(a) + m_.It.row(b)).dot(sigma);
  if (has_extra) k += dot(extra[a], g_.tangent(a)) + dot(extra[b], g_.tangent(b));
  r[n - 1] = -k;
  return vortex_lu_.solve(r);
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
