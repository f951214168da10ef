// Rotational-iteration stage: grid, onset vorticity (eq. 4.10), area integral
// of the perturbation vorticity (eq. 3.44), stream function (eq. 4.1) and
// vorticity transport along streamlines (VORFLD, STFNI).
#include "shearfoil/solver/rotational.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <unsupported/Eigen/FFT>

namespace shearfoil::solver {
namespace {

constexpr double two_pi = 2.0 * std::numbers::pi;

// Antiderivatives whose mixed second derivatives d2/dXdY are Y/(X^2+Y^2)
// (Fu), X/(X^2+Y^2) (Fv) and ln sqrt(X^2+Y^2) (Fp); all vanish at the origin.
double Fu(double X, double Y) {
  const double r2 = X * X + Y * Y;
  if (r2 == 0.0) return 0.0;
  return 0.5 * X * std::log(r2) + (Y == 0.0 ? 0.0 : Y * std::atan(X / Y));
}
double Fv(double X, double Y) { return Fu(Y, X); }
double Fp(double X, double Y) {
  const double r2 = X * X + Y * Y;
  if (r2 == 0.0) return 0.0;
  double h = X * Y * (std::log(r2) - 3.0);
  if (X != 0.0) h += X * X * std::atan(Y / X);
  if (Y != 0.0) h += Y * Y * std::atan(X / Y);
  return 0.5 * h;
}

// The height Y with psi_up(Y) = target, psi_up increasing (U_up > 0):
// Newton's method from `guess`, safeguarded by a bracket that is widened from
// the guess until it holds the root (bisection whenever a step leaves it).
double upstream_height(const onset_model& o, double target, double guess) {
  const double f0 = o.upstream_stream(guess) - target;
  if (f0 == 0.0) return guess;
  double step = std::abs(f0) / o.upstream_speed(guess) + 1e-12;
  double lo = guess, hi = guess;
  for (int k = 0; k < 200; ++k, step *= 2.0) {
    const double y = f0 > 0.0 ? guess - step : guess + step;
    if ((o.upstream_stream(y) - target > 0.0) != (f0 > 0.0)) {
      lo = std::min(guess, y);
      hi = std::max(guess, y);
      break;
    }
  }
  double y = guess;
  for (int it = 0; it < 100; ++it) {
    const double f = o.upstream_stream(y) - target;
    if (f == 0.0) return y;
    (f > 0.0 ? hi : lo) = y;
    double next = y - f / o.upstream_speed(y);
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
    if (std::abs(next - y) <= 1e-14 * (1.0 + std::abs(y)) || hi - lo <= 1e-14 * (1.0 + std::abs(y))) return next;
    y = next;
  }
  return y;
}

// Cubic Lagrange interpolation through f[k-1..k+2] at fraction t of [k, k+1],
// falling back to fewer points at the ends.
double cubic_at(const std::vector<double>& f, std::size_t k, double t) {
  const std::size_t n = f.size();
  if (n < 4 || k == 0 || k + 2 >= n) return f[k] + t * (f[std::min(k + 1, n - 1)] - f[k]);
  const double a = f[k - 1], b = f[k], c = f[k + 1], d = f[k + 2];
  return b + 0.5 * t * (c - a + t * (2.0 * a - 5.0 * b + 4.0 * c - d + t * (3.0 * (b - c) + d - a)));
}

}  // namespace

struct grid_convolver::impl {
  int n, m;
  std::vector<std::vector<double>> kernel;   // (2n-1)^2 tables, for direct sums
  mutable std::vector<Eigen::VectorXcd> kernel_hat;  // m*m spectra, row-major, made on first use
  mutable Eigen::FFT<double> fft;
  // Makes the kernel spectra on first use; false, caching nothing, when
  // `cancel` became true meanwhile.
  bool prepare(const std::atomic<bool>* cancel) const;

  // In-place 2-D transform of an m x m row-major complex array (stops early
  // when `cancel` becomes true).
  void transform(std::vector<std::complex<double>>& a, bool inverse, const std::atomic<bool>* cancel = nullptr) const {
    std::vector<std::complex<double>> line(m), out(m);
    for (int pass = 0; pass < 2; ++pass)
      for (int r = 0; r < m; ++r) {
        if (cancel && r % 16 == 0 && cancel->load(std::memory_order_relaxed)) return;
        for (int c = 0; c < m; ++c) line[c] = pass == 0 ? a[r * m + c] : a[c * m + r];
        if (inverse) fft.inv(out, line);
        else fft.fwd(out, line);
        for (int c = 0; c < m; ++c) (pass == 0 ? a[r * m + c] : a[c * m + r]) = out[c];
      }
  }
};

grid_convolver::grid_convolver(int n, const std::vector<std::vector<double>>& kernels) : p_(std::make_unique<impl>()) {
  p_->n = n;
  // Any size >= 2n - 1 avoids wrap-around; the smallest 2^a 3^b 5^c keeps
  // kissfft on its fast radices (2n - 1 = 321 has the factor 107).
  int m = 2 * n - 1;
  for (;; ++m) {
    int r = m;
    for (int f : {2, 3, 5})
      while (r % f == 0) r /= f;
    if (r == 1) break;
  }
  p_->m = m;
  p_->kernel = kernels;
}

bool grid_convolver::impl::prepare(const std::atomic<bool>* cancel) const {
  if (!kernel_hat.empty()) return true;
  std::vector<Eigen::VectorXcd> spectra;
  for (const auto& k : kernel) {
    // Offset d in [-(n-1), n-1] goes to index d mod m (circular embedding).
    std::vector<std::complex<double>> a(static_cast<std::size_t>(m) * m);
    for (int dj = -(n - 1); dj <= n - 1; ++dj)
      for (int di = -(n - 1); di <= n - 1; ++di)
        a[((dj + m) % m) * m + (di + m) % m] = k[(dj + n - 1) * (2 * n - 1) + (di + n - 1)];
    transform(a, false, cancel);
    if (cancel && cancel->load(std::memory_order_relaxed)) return false;
    spectra.emplace_back(Eigen::Map<Eigen::VectorXcd>(a.data(), static_cast<Eigen::Index>(a.size())));
  }
  kernel_hat = std::move(spectra);
  return true;
}

grid_convolver::~grid_convolver() = default;

void grid_convolver::apply(const std::vector<double>& f, int k, std::vector<double>& out,
                           const std::atomic<bool>* cancel) const {
  const int n = p_->n, m = p_->m;
  // Sparse or small fields are cheaper summed directly: nnz * n^2
  // multiply-adds against the FFT pair, which with kissfft costs about
  // 40 m^2 log2 m of the same (measured with callgrind).
  std::size_t nnz = 0;
  for (double x : f) nnz += x != 0.0;
  if (static_cast<double>(nnz) * n * n < 40.0 * m * m * std::log2(double(m))) {
    out.assign(static_cast<std::size_t>(n) * n, 0.0);
    const std::vector<double>& K = p_->kernel[k];
    const int mk = 2 * n - 1;  // the kernel table's row length
    for (int sj = 0; sj < n; ++sj) {
      if (cancel && cancel->load(std::memory_order_relaxed)) return;
      for (int si = 0; si < n; ++si) {
        const double z = f[static_cast<std::size_t>(sj) * n + si];
        if (z == 0.0) continue;
        for (int tj = 0; tj < n; ++tj) {
          const double* kr = &K[(tj - sj + n - 1) * mk + (n - 1 - si)];
          double* o = &out[static_cast<std::size_t>(tj) * n];
          for (int ti = 0; ti < n; ++ti) o[ti] += z * kr[ti];
        }
      }
    }
    return;
  }
  if (!p_->prepare(cancel)) return;
  std::vector<std::complex<double>> a(static_cast<std::size_t>(m) * m);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) a[j * m + i] = f[static_cast<std::size_t>(j) * n + i];
  p_->transform(a, false, cancel);
  const Eigen::VectorXcd& kh = p_->kernel_hat[k];
  for (std::size_t q = 0; q < a.size(); ++q) a[q] *= kh[static_cast<Eigen::Index>(q)];
  p_->transform(a, true, cancel);
  out.resize(static_cast<std::size_t>(n) * n);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) out[static_cast<std::size_t>(j) * n + i] = a[j * m + i].real();
}

namespace {
// Velocity and stream function at p of the rectangle [x1, x2] x [y1, y2] of
// unit vorticity (the cell formulas below with unequal sides).
vec2 rect_velocity(vec2 p, double x1, double x2, double y1, double y2) {
  const double xa = p.x - x2, xb = p.x - x1, ya = p.y - y2, yb = p.y - y1;
  const double iu = Fu(xb, yb) - Fu(xa, yb) - Fu(xb, ya) + Fu(xa, ya);
  const double iv = Fv(xb, yb) - Fv(xa, yb) - Fv(xb, ya) + Fv(xa, ya);
  return {-iu / two_pi, iv / two_pi};
}
double rect_stream(vec2 p, double x1, double x2, double y1, double y2) {
  const double xa = p.x - x2, xb = p.x - x1, ya = p.y - y2, yb = p.y - y1;
  return -(Fp(xb, yb) - Fp(xa, yb) - Fp(xb, ya) + Fp(xa, ya)) / two_pi;
}
}  // namespace

vec2 cell_velocity_exact(vec2 p, vec2 c, double h) {
  // u = -(1/2pi) int int (y - y')/r^2, v = (1/2pi) int int (x - x')/r^2 over the cell.
  const double xa = p.x - (c.x + 0.5 * h), xb = p.x - (c.x - 0.5 * h);
  const double ya = p.y - (c.y + 0.5 * h), yb = p.y - (c.y - 0.5 * h);
  const double iu = Fu(xb, yb) - Fu(xa, yb) - Fu(xb, ya) + Fu(xa, ya);
  const double iv = Fv(xb, yb) - Fv(xa, yb) - Fv(xb, ya) + Fv(xa, ya);
  return {-iu / two_pi, iv / two_pi};
}

double cell_stream_exact(vec2 p, vec2 c, double h) {
  // psi = -(1/2pi) int int ln r over the cell.
  const double xa = p.x - (c.x + 0.5 * h), xb = p.x - (c.x - 0.5 * h);
  const double ya = p.y - (c.y + 0.5 * h), yb = p.y - (c.y - 0.5 * h);
  return -(Fp(xb, yb) - Fp(xa, yb) - Fp(xb, ya) + Fp(xa, ya)) / two_pi;
}

double fourth_order_derivative(const double* f, int stride, int count, int i, double h) {
  auto at = [&](int k) { return f[static_cast<std::ptrdiff_t>(k) * stride]; };
  if (i >= 2 && i + 2 < count) return (at(i - 2) - 8.0 * at(i - 1) + 8.0 * at(i + 1) - at(i + 2)) / (12.0 * h);
  if (i < 2)
    return (-25.0 * at(i) + 48.0 * at(i + 1) - 36.0 * at(i + 2) + 16.0 * at(i + 3) - 3.0 * at(i + 4)) / (12.0 * h);
  return (25.0 * at(i) - 48.0 * at(i - 1) + 36.0 * at(i - 2) - 16.0 * at(i - 3) + 3.0 * at(i - 4)) / (12.0 * h);
}

namespace {
std::vector<vec2> grid_nodes(const domain& d) {
  const int n = d.grid;
  const double h = d.size / (n - 1), x0 = d.center.x - 0.5 * d.size, y0 = d.center.y - 0.5 * d.size;
  std::vector<vec2> out(static_cast<std::size_t>(n) * n);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) out[static_cast<std::size_t>(j) * n + i] = {x0 + i * h, y0 + j * h};
  return out;
}
// The contour's bounding box widened by `margin`: points outside it are
// farther than `margin` from the contour and outside it.
struct box {
  double x0 = HUGE_VAL, x1 = -HUGE_VAL, y0 = HUGE_VAL, y1 = -HUGE_VAL;
  bool contains(vec2 p) const { return p.x >= x0 && p.x <= x1 && p.y >= y0 && p.y <= y1; }
};
box contour_box(const panel_geometry& g, double margin) {
  box b;
  for (const vec2& q : g.nodes) {
    b.x0 = std::min(b.x0, q.x - margin);
    b.x1 = std::max(b.x1, q.x + margin);
    b.y0 = std::min(b.y0, q.y - margin);
    b.y1 = std::max(b.y1, q.y + margin);
  }
  return b;
}
std::vector<unsigned char> blocked_nodes(const std::vector<vec2>& nodes, const panel_geometry& g,
                                         const std::atomic<bool>* cancel) {
  std::vector<unsigned char> out(nodes.size(), 0);
  const box b = contour_box(g, 1e-3);
  for (std::size_t k = 0; k < nodes.size(); ++k) {
    if (cancel && k % 256 == 0 && cancel->load(std::memory_order_relaxed)) break;
    if (!b.contains(nodes[k])) continue;
    out[k] = inside_contour(g.nodes, nodes[k]) || distance_to_contour(g.nodes, nodes[k]) < 1e-6;
  }
  return out;
}
// Fraction of each node's h x h cell outside the contour: 8 x 8 midpoint
// samples for cells within a cell's half-diagonal of the contour, 0 or 1
// elsewhere.
std::vector<double> outside_fractions(const std::vector<vec2>& nodes, const std::vector<unsigned char>& blocked,
                                      const panel_geometry& g, double h, const std::atomic<bool>* cancel) {
  std::vector<double> out(nodes.size());
  constexpr int q = 8;
  const box b = contour_box(g, h);
  for (std::size_t k = 0; k < nodes.size(); ++k) {
    // A distance to every panel per node (321^2 x 300 panels: tenths of a second).
    if (cancel && k % 256 == 0 && cancel->load(std::memory_order_relaxed)) break;
    out[k] = blocked[k] ? 0.0 : 1.0;
    if (!b.contains(nodes[k]) || distance_to_contour(g.nodes, nodes[k]) > 0.75 * h) continue;
    int outside = 0;
    for (int a = 0; a < q; ++a)
      for (int b = 0; b < q; ++b)
        outside += !inside_contour(g.nodes, {nodes[k].x + ((a + 0.5) / q - 0.5) * h, nodes[k].y + ((b + 0.5) / q - 0.5) * h});
    out[k] = double(outside) / (q * q);
  }
  return out;
}
}  // namespace

vorticity_grid::vorticity_grid(const domain& d, const panel_geometry& g, const onset_model& onset,
                               const std::atomic<bool>* cancel)
    : n_(d.grid), h_(d.size / (d.grid - 1)), x0_(d.center.x - 0.5 * d.size), y0_(d.center.y - 0.5 * d.size), d_(d),
      node_store_(std::make_shared<const std::vector<vec2>>(grid_nodes(d))),
      blocked_store_(std::make_shared<const std::vector<unsigned char>>(blocked_nodes(*node_store_, g, cancel))),
      nodes_(*node_store_), blocked_(*blocked_store_),
      outside_store_(std::make_shared<const std::vector<double>>(outside_fractions(*node_store_, *blocked_store_, g, h_, cancel))),
      outside_(*outside_store_), onset_(&onset) {
  if (cancel && cancel->load(std::memory_order_relaxed)) return;  // the caller drops this grid
  const int n = n_;
  // Kernel tables for node-to-node offsets (di, dj) in [-(n-1), n-1].
  const int m = 2 * n - 1;
  std::vector<std::vector<double>> k(3, std::vector<double>(static_cast<std::size_t>(m) * m));
  for (int dj = -(n - 1); dj <= n - 1; ++dj) {
    if (cancel && cancel->load(std::memory_order_relaxed)) break;  // the caller drops this grid
    for (int di = -(n - 1); di <= n - 1; ++di) {
      const vec2 v = cell_velocity_exact({di * h_, dj * h_}, {0.0, 0.0}, h_);
      const int q = (dj + n - 1) * m + (di + n - 1);
      k[0][q] = v.x;
      k[1][q] = v.y;
      k[2][q] = cell_stream_exact({di * h_, dj * h_}, {0.0, 0.0}, h_);
    }
  }
  // Canceled: the caller drops this grid; skip the convolver and the onset
  // tables (tens of milliseconds at 321^2).
  if (cancel && cancel->load(std::memory_order_relaxed)) return;
  conv_ = std::make_shared<grid_convolver>(n, k);
  set_onset(cancel);
}

vorticity_grid::vorticity_grid(const vorticity_grid& o, const onset_model& onset)
    : n_(o.n_), h_(o.h_), x0_(o.x0_), y0_(o.y0_), d_(o.d_), node_store_(o.node_store_), blocked_store_(o.blocked_store_),
      nodes_(*node_store_), blocked_(*blocked_store_), outside_store_(o.outside_store_), outside_(*outside_store_),
      onset_(&onset), conv_(o.conv_) {
  set_onset();
}

void vorticity_grid::set_onset(const std::atomic<bool>* cancel) {
  const domain& d = d_;
  const int n = n_;
  const onset_model& onset = *onset_;
  for (const boundary_node& b : inflow_boundary(onset, d, d.grid)) inflow_.push_back(index(b.i, b.j));
  u0_.resize(nodes_.size());
  v0_.resize(nodes_.size());
  zeta0_.resize(nodes_.size());
  psi0_.resize(nodes_.size());
  for (std::size_t k = 0; k < nodes_.size(); ++k) {
    if (cancel && k % 1024 == 0 && cancel->load(std::memory_order_relaxed)) return;  // the caller drops this grid
    const vec2 v = onset.velocity(nodes_[k]);
    u0_[k] = v.x;
    v0_[k] = v.y;
    psi0_[k] = onset.stream_function(nodes_[k]);
  }
  // Onset vorticity zeta0 = dv/dx - du/dy by fourth-order differences.
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const double dvdx = fourth_order_derivative(&v0_[index(0, j)], 1, n, i, h_);
      const double dudy = fourth_order_derivative(&u0_[index(i, 0)], n, n, j, h_);
      zeta0_[index(i, j)] = dvdx - dudy;
    }
}

// Continuation strips: row j's strip starts half a cell beyond the edge
// node (i_e, j) and runs `reach` chords along the wind, upstream from the left
// edge and downstream from the right one; it is h wide across the wind.
// Velocity and stream function at p of such a strip with unit vorticity, in
// the wind frame (e_s = (c, s)), rotated back to airfoil axes.
vec2 vorticity_grid::strip_velocity(int side, int j, vec2 p) const {
  const vec2 e = nodes_[index(side == 0 ? 0 : n_ - 1, j)];
  const double dx = p.x - e.x, dy = p.y - e.y;
  const double ps = dx * ca_ + dy * sa_, pn = -dx * sa_ + dy * ca_;
  const double s1 = side == 0 ? -0.5 * h_ - reach_ : 0.5 * h_, s2 = s1 + reach_;
  const vec2 w = rect_velocity({ps, pn}, s1, s2, -0.5 * h_, 0.5 * h_);
  return {w.x * ca_ - w.y * sa_, w.x * sa_ + w.y * ca_};
}
double vorticity_grid::strip_stream(int side, int j, vec2 p) const {
  const vec2 e = nodes_[index(side == 0 ? 0 : n_ - 1, j)];
  const double dx = p.x - e.x, dy = p.y - e.y;
  const double ps = dx * ca_ + dy * sa_, pn = -dx * sa_ + dy * ca_;
  const double s1 = side == 0 ? -0.5 * h_ - reach_ : 0.5 * h_, s2 = s1 + reach_;
  return rect_stream({ps, pn}, s1, s2, -0.5 * h_, 0.5 * h_);
}

void vorticity_grid::set_continuation(double reach) {
  reach_ = reach;
  // The wind direction from the onset's wind frame: n(0, 1) = cos a, n(1, 0) = -sin a.
  ca_ = onset_->wind_height({0.0, 1.0});
  sa_ = -onset_->wind_height({1.0, 0.0});
  const int n = n_, m = 2 * n - 1;
  if (reach_ <= 0.0) return;
  for (int side = 0; side < 2; ++side) {
    // The edge column's displacement profile w_j = omega_up'(n_j).
    std::vector<double>& w = edge_shape_[side];
    w.assign(n, 0.0);
    for (int j = 0; j < n; ++j) {
      const double nj = onset_->wind_height(nodes_[index(side == 0 ? 0 : n - 1, j)]), e = 1e-4 * h_;
      w[j] = (onset_->upstream_vorticity(nj + e) - onset_->upstream_vorticity(nj - e)) / (2.0 * e);
    }
    // Stream function at the nodes of the strips with vorticity w_j (unit
    // displacement). Translation invariance along the edge: node (i, j) and
    // the strip of row jj are node (i, j - jj) and the strip of row 0.
    std::vector<double> k0(static_cast<std::size_t>(n) * m);
    for (int i = 0; i < n; ++i)
      for (int dj = -(n - 1); dj <= n - 1; ++dj)
        k0[static_cast<std::size_t>(i) * m + (dj + n - 1)] = strip_stream(side, 0, {x0_ + i * h_, y0_ + dj * h_});
    std::vector<double>& P = edge_psi_[side];
    P.assign(nodes_.size(), 0.0);
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const double* kr = &k0[static_cast<std::size_t>(i) * m];
        double acc = 0.0;
        for (int jj = 0; jj < n; ++jj) acc += w[jj] * kr[j - jj + n - 1];
        P[index(i, j)] = acc;
      }
  }
}

double vorticity_grid::edge_displacement(const std::vector<double>& zp, int side) const {
  // Least-squares fit of the edge column by delta w_j: a uniformly displaced
  // jet, with no net vorticity and no first moment across the wind (the far
  // field of a jet, up to the slow logarithmic change of delta).
  if (reach_ <= 0.0) return 0.0;
  const std::vector<double>& w = edge_shape_[side];
  double a = 0.0, b = 0.0;
  for (int j = 0; j < n_; ++j) {
    a += w[j] * zp[index(side == 0 ? 0 : n_ - 1, j)];
    b += w[j] * w[j];
  }
  return b > 0.0 ? a / b : 0.0;
}

vec2 vorticity_grid::continuation_unit_velocity(int side, vec2 p) const {
  vec2 out{0.0, 0.0};
  if (reach_ <= 0.0) return out;
  for (int j = 0; j < n_; ++j) {
    const double z = edge_shape_[side][j];
    if (z == 0.0) continue;
    const vec2 v = strip_velocity(side, j, p);
    out.x += z * v.x;
    out.y += z * v.y;
  }
  return out;
}

vec2 vorticity_grid::continuation_velocity(const std::vector<double>& zp, vec2 p) const {
  vec2 out{0.0, 0.0};
  if (reach_ <= 0.0) return out;
  for (int side = 0; side < 2; ++side) {
    const double d = edge_displacement(zp, side);
    const vec2 v = continuation_unit_velocity(side, p);
    out.x += d * v.x;
    out.y += d * v.y;
  }
  return out;
}

double vorticity_grid::continuation_stream(const std::vector<double>& zp, vec2 p) const {
  double out = 0.0;
  if (reach_ <= 0.0) return out;
  for (int side = 0; side < 2; ++side) {
    const double d = edge_displacement(zp, side);
    if (d == 0.0) continue;
    for (int j = 0; j < n_; ++j)
      if (edge_shape_[side][j] != 0.0) out += d * edge_shape_[side][j] * strip_stream(side, j, p);
  }
  return out;
}

void vorticity_grid::add_continuation_stream_at_nodes(const std::vector<double>& zp, std::vector<double>& psi) const {
  if (reach_ <= 0.0) return;
  for (int side = 0; side < 2; ++side) {
    const double d = edge_displacement(zp, side);
    if (d == 0.0) continue;
    for (std::size_t k = 0; k < psi.size(); ++k) psi[k] += d * edge_psi_[side][k];
  }
}

vec2 vorticity_grid::unit_cell_velocity(std::size_t k, vec2 p) const {
  const vec2 c = nodes_[k];
  const double dx = p.x - c.x, dy = p.y - c.y, r2 = dx * dx + dy * dy;
  if (r2 > 9.0 * h_ * h_) {
    const double s = h_ * h_ / (two_pi * r2);
    return {-s * dy, s * dx};
  }
  return cell_velocity_exact(p, c, h_);
}

vec2 vorticity_grid::vorticity_velocity(const std::vector<double>& zp, vec2 p) const {
  double u = 0.0, v = 0.0;
  for (std::size_t k = 0; k < zp.size(); ++k) {
    if (zp[k] == 0.0) continue;
    const vec2 w = unit_cell_velocity(k, p);
    u += zp[k] * w.x;
    v += zp[k] * w.y;
  }
  return {u, v};
}

void vorticity_grid::vorticity_velocity_at_nodes(const std::vector<double>& zp, std::vector<double>& u,
                                                 std::vector<double>& v) const {
  conv_->apply(zp, 0, u);
  conv_->apply(zp, 1, v);
}

double vorticity_grid::vorticity_stream(const std::vector<double>& zp, vec2 p) const {
  double psi = 0.0;
  const double near2 = 9.0 * h_ * h_, h2 = h_ * h_;
  for (std::size_t k = 0; k < zp.size(); ++k) {
    const double z = zp[k];
    if (z == 0.0) continue;
    const vec2 c = nodes_[k];
    const double dx = p.x - c.x, dy = p.y - c.y, r2 = dx * dx + dy * dy;
    psi += z * (r2 > near2 ? -h2 * 0.5 * std::log(r2) / two_pi : cell_stream_exact(p, c, h_));
  }
  return psi;
}

void vorticity_grid::vorticity_stream_at_nodes(const std::vector<double>& zp, std::vector<double>& psi,
                                               const std::atomic<bool>* cancel) const {
  conv_->apply(zp, 2, psi, cancel);
}

std::vector<double> vorticity_grid::transport(const std::vector<double>& psi) const {
  // The inflow path, ordered so that psi increases along it.
  const std::vector<int>& path = inflow_;
  // Node values along the path, then a table refined 4x by cubic
  // interpolation of the perturbation psi - psi0 and of zeta0 (psi0 exact).
  std::vector<double> pn, dn, zn;
  std::vector<vec2> xn;
  for (int k : path) {
    if (blocked_[k]) break;
    pn.push_back(psi[k]);
    dn.push_back(psi[k] - psi0_[k]);
    zn.push_back(zeta0_[k]);
    xn.push_back(nodes_[k]);
  }
  constexpr int refine = 4;
  std::vector<double> ps, zs;
  bool stop = false;
  for (std::size_t k = 0; !stop && k < pn.size(); ++k) {
    const int steps = (k + 1 == pn.size()) ? 1 : refine;
    for (int q = 0; q < steps; ++q) {
      double p, z;
      if (k + 1 == pn.size()) {
        p = pn[k];
        z = zn[k];
      } else {
        const double t = double(q) / refine;
        const vec2 x{xn[k].x + t * (xn[k + 1].x - xn[k].x), xn[k].y + t * (xn[k + 1].y - xn[k].y)};
        p = onset_->stream_function(x) + cubic_at(dn, k, t);
        z = cubic_at(zn, k, t);
      }
      if (!ps.empty() && !(p > ps.back())) {
        // psi stopped increasing: the rest of the path is not inflow.
        if (ps.size() > 1) { stop = true; break; }
        ps.clear();
        zs.clear();
      }
      ps.push_back(p);
      zs.push_back(z);
    }
  }
  std::vector<double> zp(psi.size(), 0.0);
  if (ps.size() < 2) return zp;
  for (std::size_t k = 0; k < psi.size(); ++k) {
    if (blocked_[k]) continue;
    const double p = psi[k];
    if (p < ps.front() || p > ps.back()) continue;
    std::size_t a = std::upper_bound(ps.begin(), ps.end(), p) - ps.begin();
    a = std::clamp<std::size_t>(a, 1, ps.size() - 1);
    const double t = (p - ps[a - 1]) / (ps[a] - ps[a - 1]);
    const double zeta = zs[a - 1] + t * (zs[a] - zs[a - 1]);
    zp[k] = zeta - zeta0_[k];
  }
  return zp;
}

std::vector<double> vorticity_grid::held_vorticity(const std::vector<double>& psi, double shift, double y_s) const {
  const onset_model& o = *onset_;
  const double band = o.vorticity_band();
  std::vector<double> zp(psi.size(), 0.0);
  for (std::size_t k = 0; k < psi.size(); ++k) {
    if (outside_[k] == 0.0) continue;
    const double n = o.wind_height(nodes_[k]);
    // A node inside the contour whose cell reaches outside: that part lies on
    // the body streamline, layer y_s.
    const double y = blocked_[k] ? y_s : upstream_height(o, psi[k] + shift, n);
    if (std::abs(y) > band && std::abs(n) > band) continue;
    zp[k] = outside_[k] * (o.upstream_vorticity(y) - o.upstream_vorticity(n));
  }
  return zp;
}

}  // namespace shearfoil::solver
