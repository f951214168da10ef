// Near/far coupling of panels and grid cells (far_field.hpp).
#include "shearfoil/solver/far_field.hpp"

#include <cmath>
#include <numbers>

#include "shearfoil/solver/influence.hpp"

namespace shearfoil::solver {
namespace {

constexpr double pi = std::numbers::pi;

bool stop_requested(const std::atomic<bool>* cancel) { return cancel && cancel->load(std::memory_order_relaxed); }

// Gauss-Legendre nodes and weights on [-1, 1] (Newton on P_n from the
// Chebyshev guesses); n points integrate polynomials of degree 2n - 1 exactly.
void gauss_legendre(int n, std::vector<double>& x, std::vector<double>& w) {
  x.assign(n, 0.0);
  w.assign(n, 0.0);
  for (int i = 0; i < n; ++i) {
    double t = std::cos(pi * (i + 0.75) / (n + 0.5)), dp = 1.0;
    for (int it = 0; it < 100; ++it) {
      double p0 = 1.0, p1 = t;
      for (int k = 2; k <= n; ++k) {
        const double p2 = ((2.0 * k - 1.0) * t * p1 - (k - 1.0) * p0) / k;
        p0 = p1;
        p1 = p2;
      }
      dp = n * (t * p1 - p0) / (t * t - 1.0);
      const double step = p1 / dp;
      t -= step;
      if (std::abs(step) < 1e-16) break;
    }
    x[i] = t;
    w[i] = 2.0 / ((1.0 - t * t) * dp * dp);
  }
}

double wrap(double a) {  // to (-pi, pi]
  a = std::remainder(a, 2.0 * pi);
  return a <= -pi ? a + 2.0 * pi : a;
}

// Source stream functions at p (outside the contour) of every panel with unit
// density: int_j [arg(p - s) - arg(p - c)] ds on the branch that is
// continuous along the contour, walked node by node both ways from the
// leading-edge node (where arg(p - LE) - arg(p - c) is principal: the segment
// from c to the leading edge lies inside the body). influence.cpp's
// unit_stream() picks each panel's branch from its mid-panel angle instead,
// which is wrong by 2 pi l_j for the points that a segment from c to panel j
// passes through outside the body: a thin shadow below the lower surface
// near a cambered trailing edge, where it made psi dip by 0.07 (U0 = 1).
void walked_source_stream(const panel_geometry& g, vec2 p, vec2 c, std::vector<double>& out) {
  const int n = g.size();
  out.assign(n, 0.0);
  const double ref = std::atan2(p.y - c.y, p.x - c.x);
  auto node_angle = [&](int k) { return std::atan2(p.y - g.nodes[k].y, p.x - g.nodes[k].x); };
  // Continuous angle (relative to ref) at every node.
  std::vector<double> A(n + 1);
  const int le = g.lower;
  A[le] = wrap(node_angle(le) - ref);
  for (int k = le + 1; k <= n; ++k) A[k] = A[k - 1] + wrap(node_angle(k) - node_angle(k - 1));
  for (int k = le - 1; k >= 0; --k) A[k] = A[k + 1] + wrap(node_angle(k) - node_angle(k + 1));
  for (int j = 0; j < n; ++j) {
    const double cs = g.cos_t[j], sn = g.sin_t[j], l = g.length[j];
    const vec2 o = g.nodes[j];
    const double x = cs * (p.x - o.x) + sn * (p.y - o.y), z = -sn * (p.x - o.x) + cs * (p.y - o.y);
    const double w0 = x, w1 = x - l, r0 = w0 * w0 + z * z, r1 = w1 * w1 + z * z;
    const double ln0 = r0 > 0.0 ? std::log(r0) : 0.0, ln1 = r1 > 0.0 ? std::log(r1) : 0.0;
    const double a0 = std::atan2(z, w0), a1 = std::atan2(z, w1);
    // int_0^l atan2(z, x - s) ds in local angles, then shifted so that the
    // angle at the start node is A[j].
    const double G = (w0 * a0 + 0.5 * z * ln0) - (w1 * a1 + 0.5 * z * ln1);
    out[j] = G + l * (A[j] - a0);
  }
}

}  // namespace

grid_coupling::grid_coupling(const vorticity_grid& grid, const panel_geometry& g, const std::atomic<bool>* cancel) {
  const int n = g.size(), P = order_;
  const std::vector<vec2>& nodes = grid.nodes();
  count_ = nodes.size();
  c_ = interior_point(g);
  const cplx c(c_.x, c_.y);
  h2_ = grid.h() * grid.h();

  // Panel moments int_j (s - c)^k ds, k = 0..P, by Gauss-Legendre (exact for
  // these polynomials, and free of the cancellation of the closed form on
  // short panels).
  std::vector<double> gx, gw;
  gauss_legendre(P / 2 + 2, gx, gw);
  moments_.resize(n, P + 1);
  length_.resize(n);
  double rho = 0.0;
  for (const vec2& q : g.nodes) rho = std::max(rho, std::abs(cplx(q.x, q.y) - c));
  for (int j = 0; j < n; ++j) {
    const cplx a(g.nodes[j].x, g.nodes[j].y), b(g.nodes[j + 1].x, g.nodes[j + 1].y);
    const cplx mid = 0.5 * (a + b) - c, half = 0.5 * (b - a);
    const double l = g.length[j];
    length_[j] = l;
    for (int k = 0; k <= P; ++k) moments_(j, k) = 0.0;
    for (std::size_t q = 0; q < gx.size(); ++q) {
      const cplx s = mid + gx[q] * half;
      cplx pw = 0.5 * l * gw[q];
      for (int k = 0; k <= P; ++k, pw *= s) moments_(j, k) += pw;
    }
  }

  // Nodes: far ones by the multipole, the others by the exact integrals.
  const double far2 = 4.0 * rho * rho;
  far_angle_.resize(count_);
  for (std::size_t k = 0; k < count_; ++k) {
    const cplx w = cplx(nodes[k].x, nodes[k].y) - c;
    far_angle_[k] = std::atan2(-w.imag(), -w.real()) + pi;  // net_source_stream's branch
    if (std::norm(w) >= far2) {
      far_nodes_.push_back(static_cast<int>(k));
      far_w_.push_back(1.0 / w);
      far_log_.push_back(0.5 * std::log(std::norm(w)));
    } else {
      near_nodes_.push_back(static_cast<int>(k));
    }
  }
  near_ps_.resize(static_cast<Eigen::Index>(near_nodes_.size()), n);
  near_pv_.resize(static_cast<Eigen::Index>(near_nodes_.size()), n);
  std::vector<double> walked;
  for (std::size_t r = 0; r < near_nodes_.size(); ++r) {
    if (r % 16 == 0 && stop_requested(cancel)) return;
    const vec2 p = nodes[near_nodes_[r]];
    const bool outside = !grid.blocked()[static_cast<std::size_t>(near_nodes_[r])];
    if (outside) walked_source_stream(g, p, c_, walked);
    for (int j = 0; j < n; ++j) {
      const panel_stream s = unit_stream(g, j, p, c_);
      near_ps_(static_cast<Eigen::Index>(r), j) = outside ? walked[j] : s.source;
      near_pv_(static_cast<Eigen::Index>(r), j) = s.vortex;
    }
  }

  // Cells: those farther than 3h from every control point are point vortices
  // (unit_cell_velocity); beyond max(2 rho_c, rho_c + 3h) the local expansion.
  double rho_c = 0.0;
  for (const vec2& p : g.control) rho_c = std::max(rho_c, std::abs(cplx(p.x, p.y) - c));
  const double rc = std::max(2.0 * rho_c, rho_c + 3.0 * grid.h() * (1.0 + 1e-9));
  for (std::size_t k = 0; k < count_; ++k) {
    if (grid.outside_fraction()[k] == 0.0) continue;
    const cplx z = cplx(nodes[k].x, nodes[k].y) - c;
    if (std::abs(z) >= rc) {
      far_cells_.push_back(static_cast<int>(k));
      far_t_.push_back(1.0 / z);
    } else {
      near_cells_.push_back(static_cast<int>(k));
    }
  }
  near_cu_.resize(n, static_cast<Eigen::Index>(near_cells_.size()));
  near_cv_.resize(n, static_cast<Eigen::Index>(near_cells_.size()));
  for (std::size_t q = 0; q < near_cells_.size(); ++q) {
    if (q % 16 == 0 && stop_requested(cancel)) return;
    for (int i = 0; i < n; ++i) {
      const vec2 w = grid.unit_cell_velocity(static_cast<std::size_t>(near_cells_[q]), g.control[i]);
      near_cu_(i, static_cast<Eigen::Index>(q)) = w.x;
      near_cv_(i, static_cast<Eigen::Index>(q)) = w.y;
    }
  }
  cp_powers_.resize(n, P + 1);
  for (int i = 0; i < n; ++i) {
    const cplx z = cplx(g.control[i].x, g.control[i].y) - c;
    cplx pw = 1.0;
    for (int p = 0; p <= P; ++p, pw *= z) cp_powers_(i, p) = pw;
  }
}

void grid_coupling::far_stream(const Eigen::VectorXd& s, bool source, std::vector<double>& out) const {
  const int P = order_;
  // a_k / k for k = 1..P, a = moments^T s.
  std::vector<cplx> a(P + 1);
  for (int k = 0; k <= P; ++k) {
    cplx acc = 0.0;
    for (Eigen::Index j = 0; j < s.size(); ++j) acc += s[j] * moments_(j, k);
    a[k] = k == 0 ? acc : acc / double(k);
  }
  const double a0 = a[0].real();
  for (std::size_t r = 0; r < far_nodes_.size(); ++r) {
    const cplx u = far_w_[r];
    cplx sum = a[P];
    for (int k = P - 1; k >= 1; --k) sum = sum * u + a[k];
    sum *= u;
    // Vortex: Re[a_0 log w - sum]; source: -Im sum (the net-source angle is
    // added for every node by the caller).
    out[static_cast<std::size_t>(far_nodes_[r])] += source ? -sum.imag() : a0 * far_log_[r] - sum.real();
  }
}

void grid_coupling::add_source_stream(const Eigen::VectorXd& sigma, std::vector<double>& out) const {
  double q = 0.0;
  for (Eigen::Index j = 0; j < sigma.size(); ++j) q += sigma[j] * length_[static_cast<std::size_t>(j)];
  for (std::size_t k = 0; k < count_; ++k) out[k] += q * far_angle_[k];
  const Eigen::VectorXd ps = near_ps_ * sigma;
  for (std::size_t r = 0; r < near_nodes_.size(); ++r) out[static_cast<std::size_t>(near_nodes_[r])] += ps[static_cast<Eigen::Index>(r)];
  far_stream(sigma, true, out);
}

void grid_coupling::add_vortex_stream(const Eigen::VectorXd& gamma, std::vector<double>& out) const {
  const Eigen::VectorXd pv = near_pv_ * gamma;
  for (std::size_t r = 0; r < near_nodes_.size(); ++r) out[static_cast<std::size_t>(near_nodes_[r])] += pv[static_cast<Eigen::Index>(r)];
  far_stream(gamma, false, out);
}

void grid_coupling::cell_velocity(const std::vector<double>& zp, std::vector<vec2>& out) const {
  const int P = order_, n = static_cast<int>(cp_powers_.rows());
  Eigen::VectorXd zn(static_cast<Eigen::Index>(near_cells_.size()));
  for (std::size_t q = 0; q < near_cells_.size(); ++q) zn[static_cast<Eigen::Index>(q)] = zp[static_cast<std::size_t>(near_cells_[q])];
  const Eigen::VectorXd eu = near_cu_ * zn, ev = near_cv_ * zn;
  Eigen::VectorXcd L = Eigen::VectorXcd::Zero(P + 1);
  for (std::size_t q = 0; q < far_cells_.size(); ++q) {
    const double z = zp[static_cast<std::size_t>(far_cells_[q])];
    if (z == 0.0) continue;
    const cplx t = far_t_[q];
    cplx pw = z * h2_ * t;
    for (int p = 0; p <= P; ++p, pw *= t) L[p] += pw;
  }
  const Eigen::VectorXcd w = cp_powers_ * L;  // 2 pi (u - i v) / i
  out.resize(n);
  for (int i = 0; i < n; ++i) {
    const cplx uv = cplx(0.0, 1.0 / (2.0 * pi)) * w[i];
    out[i] = {eu[i] + uv.real(), ev[i] - uv.imag()};
  }
}

}  // namespace shearfoil::solver
