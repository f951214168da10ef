// solve(): composes the stages for one case (program AIRFOIL's MAIN loop).
//
//   geometry -> onset -> influence + panel system (factorised once) -> sources
//   -> [vortices -> grid velocities -> stream function -> vorticity transport]*
//   -> surface speed -> U(y_inf) on the stagnation streamline -> Cp -> forces.
#include "shearfoil/solver/solve.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include "shearfoil/solver/boundary_layer.hpp"
#include "shearfoil/solver/forces.hpp"
#include "shearfoil/solver/geometry.hpp"
#include "shearfoil/solver/influence.hpp"
#include "shearfoil/solver/onset.hpp"
#include "shearfoil/solver/panel_system.hpp"
#include "shearfoil/solver/rotational.hpp"

namespace shearfoil::solver {

const char* to_string(solve_status s) {
  switch (s) {
    case solve_status::ok: return "ok";
    case solve_status::not_converged: return "not_converged";
    case solve_status::canceled: return "canceled";
    case solve_status::bad_input: return "bad_input";
    case solve_status::bad_geometry: return "bad_geometry";
    case solve_status::singular: return "singular";
  }
  return "unknown";
}

const char* to_string(datum_kind k) {
  switch (k) {
    case datum_kind::stagnation_height: return "stagnation_height";
    case datum_kind::inflow_edge: return "inflow_edge";
    case datum_kind::height: return "height";
  }
  return "unknown";
}

namespace {

constexpr double pi = std::numbers::pi;
// Length of the held datum's continuation beyond the square, in domain sizes
// (vorticity_grid::set_continuation; 1 and 10 give the same Cl to 2e-4).
constexpr double continuation_reach = 4.0;

bool finite_all(std::initializer_list<double> xs) {
  return std::all_of(xs.begin(), xs.end(), [](double x) { return std::isfinite(x); });
}

template <class... T>
std::string cat(const T&... parts) {
  std::ostringstream os;
  (os << ... << parts);
  return os.str();
}

// Anderson mixing for the fixed-point iteration zeta' = T(zeta'): the
// transport map T is applied to the current iterate, and the next iterate
// combines the last few residuals f = T(x) - x by least squares (Anderson
// 1965; Walker & Ni 2011). With depth 0 this is plain relaxation
// x <- x + beta f, which is what the seed does with beta = 1; the seed's plain
// iteration oscillates for strong jets, Anderson mixing converges in 6-12.
class anderson_mixer {
 public:
  anderson_mixer(int depth, double beta) : depth_(depth), beta_(beta) {}
  // Returns the next iterate from x and T(x).
  Eigen::VectorXd next(const Eigen::VectorXd& x, const Eigen::VectorXd& tx) {
    const Eigen::VectorXd f = tx - x;
    if (has_prev_ && depth_ > 0) {
      dx_.push_back(x - x_prev_);
      df_.push_back(f - f_prev_);
      if (static_cast<int>(dx_.size()) > depth_) {
        dx_.erase(dx_.begin());
        df_.erase(df_.begin());
      }
    }
    x_prev_ = x;
    f_prev_ = f;
    has_prev_ = true;
    Eigen::VectorXd out = x + beta_ * f;
    const int m = static_cast<int>(df_.size());
    if (m == 0) return out;
    Eigen::MatrixXd DF(f.size(), m), DX(f.size(), m);
    for (int j = 0; j < m; ++j) {
      DF.col(j) = df_[j];
      DX.col(j) = dx_[j];
    }
    const Eigen::VectorXd theta = DF.colPivHouseholderQr().solve(f);
    if (!theta.allFinite()) return out;
    out -= (DX + beta_ * DF) * theta;
    return out;
  }

 private:
  int depth_;
  double beta_;
  bool has_prev_ = false;
  Eigen::VectorXd x_prev_, f_prev_;
  std::vector<Eigen::VectorXd> dx_, df_;
};

struct stagnation_point {
  vec2 at;     // on the contour
  vec2 probe;  // 1e-7 chord outside it along the normal
};

// The front stagnation point: V_s changes sign from negative (lower surface,
// flow toward the TE is along -t) to positive; the crossing nearest the LE,
// linear in arc length along control i -> node i+1 -> control i+1. Without a
// crossing, the leading-edge node.
stagnation_point find_stagnation(const panel_geometry& g, const Eigen::VectorXd& vs) {
  const int n = g.size();
  int best = -1;
  for (int i = 0; i + 1 < n; ++i)
    if (vs[i] < 0.0 && vs[i + 1] >= 0.0 && (best < 0 || g.control[i].x < g.control[best].x)) best = i;
  vec2 s = g.nodes[g.lower];
  vec2 nrm{-1.0, 0.0};
  if (best >= 0) {
    const double d0 = g.length[best] - g.cp_offset[best], d1 = g.cp_offset[best + 1];
    const double at = vs[best] / (vs[best] - vs[best + 1]) * (d0 + d1);
    const vec2 nd = g.nodes[best + 1];
    const int pj = at <= d0 ? best : best + 1;
    const vec2 c = g.control[pj];
    const double u = at <= d0 ? at / d0 : (at - d0) / d1;
    s = at <= d0 ? vec2{c.x + (nd.x - c.x) * u, c.y + (nd.y - c.y) * u}
                 : vec2{nd.x + (c.x - nd.x) * u, nd.y + (c.y - nd.y) * u};
    nrm = g.normal(pj);
  }
  return {s, {s.x + 1e-7 * nrm.x, s.y + 1e-7 * nrm.y}};
}

struct upstream_point {
  double x = 0, y = 0, speed = 0;
};

// The seed's U(y_inf) (STREAM, INTY, PRESUR): the onset speed where the
// stagnation streamline enters the square, the streamline being traced back
// from the stagnation point through the onset flow (its stream function psi0)
// to the inflow boundary: the left edge, and the top (downdraft) or bottom
// (updraft) edge. For a headwind that depends on height only this is the onset
// speed at the stagnation point's height; for drafts it is evaluated at the
// inflow boundary, as the dissertation states (U(y_inf) = |V0(-5, y)|).
//
// Why not the exact streamline of the perturbed flow: with circulation the
// dividing streamline drifts logarithmically upstream (its height at the inflow
// boundary depends on the domain size), so it defines no far-upstream speed;
// the seed's linear-shear value U(y_inf) = U0 = 5.26 shows it did not use it.
template <class Psi>
upstream_point find_upstream(const panel_geometry& g, const Eigen::VectorXd& vs, const onset_model& onset,
                             const domain& d, Psi psi) {
  const stagnation_point sp = find_stagnation(g, vs);
  const vec2 s = sp.at, probe = sp.probe;
  const double target = psi(probe);
  const double xl = d.center.x - 0.5 * d.size;
  const double yb = d.center.y - 0.5 * d.size, yt = d.center.y + 0.5 * d.size;
  // The inflow path (psi increasing along it), as legs between boundary
  // points 1/64 of a side apart.
  struct leg { vec2 a, b; };
  std::vector<leg> legs;
  {
    constexpr int per_side = 65;
    const double h = d.size / (per_side - 1);
    const std::vector<boundary_node> path = inflow_boundary(onset, d, per_side);
    for (std::size_t k = 0; k + 1 < path.size(); ++k)
      legs.push_back({{xl + path[k].i * h, yb + path[k].j * h}, {xl + path[k + 1].i * h, yb + path[k + 1].j * h}});
    if (legs.empty()) legs.push_back({{xl, yb}, {xl, yt}});
  }
  upstream_point up;
  up.x = xl;
  up.y = std::clamp(s.y, yb, yt);
  {
    const vec2 v = onset.velocity({xl, up.y});
    up.speed = std::hypot(v.x, v.y);
  }
  if (!std::isfinite(target)) return up;
  for (const leg& L : legs) {
    auto at = [&](double t) { return vec2{L.a.x + t * (L.b.x - L.a.x), L.a.y + t * (L.b.y - L.a.y)}; };
    // Bracket on a coarse table, then bisect (psi increases along the path
    // where the flow enters the square).
    constexpr int m = 2;
    double t0 = 0.0, f0 = psi(at(0.0)) - target;
    for (int k = 1; k <= m; ++k) {
      const double t1 = double(k) / m, f1 = psi(at(t1)) - target;
      if ((f0 <= 0.0 && f1 >= 0.0) || (f0 >= 0.0 && f1 <= 0.0)) {
        double lo = t0, hi = t1, flo = f0;
        for (int it = 0; it < 60; ++it) {
          const double mid = 0.5 * (lo + hi), fm = psi(at(mid)) - target;
          if ((fm <= 0.0) == (flo <= 0.0)) { lo = mid; flo = fm; } else hi = mid;
        }
        const vec2 p = at(0.5 * (lo + hi));
        const vec2 v = onset.velocity(p);
        up.x = p.x;
        up.y = p.y;
        up.speed = std::hypot(v.x, v.y);
        return up;
      }
      t0 = t1;
      f0 = f1;
    }
  }
  return up;
}

}  // namespace

std::string validate(const solve_case& c) {
  const auto& p = c.panels;
  if (p.lower < 2 || p.upper < 2) return "panels: need at least 2 panels on each surface";
  if (p.lower + p.upper > 2000) return "panels: at most 2000 panels";
  // RCP = 1 puts the control point on the node shared with the next panel,
  // where the self term ln(x/(l - x)) of Appendix B and the neighbour's
  // tangential influence are logarithmically infinite: no system to solve.
  if (!(p.control_point > 0.5 && p.control_point < 1.0)) return "control_point: must satisfy 0.5 < RCP < 1";
  if (!std::isfinite(c.alpha_deg) || std::abs(c.alpha_deg) > 90.0) return "alpha_deg: must be finite, |alpha| <= 90";
  std::string e = std::visit(
      [](const auto& h) -> std::string {
        using T = std::decay_t<decltype(h)>;
        if (!(std::isfinite(h.speed) && h.speed > 0.0)) return "onset.speed: must be > 0";
        if constexpr (std::is_same_v<T, linear_shear>) {
          if (!std::isfinite(h.shear)) return "onset.shear: must be finite";
        } else if constexpr (std::is_same_v<T, gaussian_jet>) {
          if (!(std::isfinite(h.amplitude) && h.amplitude > -1.0)) return "onset.amplitude: must be > -1";
          if (!(std::isfinite(h.width) && h.width > 0.0)) return "onset.width: must be > 0";
        }
        return {};
      },
      c.onset);
  if (!e.empty()) return e;
  if (c.vertical_draft) {
    const draft& d = *c.vertical_draft;
    if (!(std::isfinite(d.speed) && d.speed >= 0.0)) return "draft.speed: must be >= 0";
    if (!finite_all({d.shear, d.amplitude, d.width})) return "draft: values must be finite";
    if (d.shape == draft_shape::gaussian && !(d.width > 0.0)) return "draft.width: must be > 0";
  }
  const domain& d = c.grid_domain;
  if (!(std::isfinite(d.size) && d.size > 0.0)) return "domain.size: must be > 0";
  if (d.grid < 5 || d.grid > 321) return "domain.grid: must be between 5 and 321";
  if (!finite_all({d.center.x, d.center.y})) return "domain.center: must be finite";
  const double half = 0.5 * d.size;
  if (d.center.x - half > -0.25 || d.center.x + half < 1.25 || std::abs(d.center.y) > half - 0.25)
    return "domain: the square must contain the airfoil with a quarter-chord margin";
  if (c.iterate.max < 1 || c.iterate.max > 10000) return "iteration.max: must be between 1 and 10000";
  if (!(std::isfinite(c.iterate.tolerance) && c.iterate.tolerance > 0.0)) return "iteration.tolerance: must be > 0";
  if (!(c.iterate.relaxation > 0.0 && c.iterate.relaxation <= 1.0)) return "iteration.relaxation: must satisfy 0 < w <= 1";
  if (!c.cp_reference.stagnation_streamline && !(std::isfinite(c.cp_reference.speed) && c.cp_reference.speed > 0.0))
    return "reference.speed: must be > 0";
  if (c.viscous) {
    const viscous_options& v = *c.viscous;
    if (!(std::isfinite(v.reynolds) && v.reynolds > 0.0)) return "viscous.reynolds: must be > 0";
    if (!(v.ncrit >= 1.0 && v.ncrit <= 15.0)) return "viscous.ncrit: must be between 1 and 15";
    if (v.xtr_upper && !(*v.xtr_upper >= 0.0 && *v.xtr_upper <= 1.0)) return "viscous.xtr_upper: must be between 0 and 1";
    if (v.xtr_lower && !(*v.xtr_lower >= 0.0 && *v.xtr_lower <= 1.0)) return "viscous.xtr_lower: must be between 0 and 1";
  }
  if (c.datum.kind == datum_kind::height) {
    if (!std::isfinite(c.datum.height) || std::abs(c.datum.height) > 100.0)
      return "datum.height: must be finite, |height| <= 100 chords";
    if (c.vertical_draft) return "datum.height: a stated height needs a headwind without a draft";
  }
  return {};
}

// The parts of a rotational solve that depend only on the airfoil and the
// square (prepare_grid): the grid with its kernel tables and blocked nodes,
// the panels' stream functions (and velocities) at the nodes, and the cells'
// velocities at the control points.
struct grid_parts {
  domain d;
  onset_field placeholder{uniform_flow{1.0}, std::nullopt, 0.0, 1.0};
  std::optional<vorticity_grid> grid;  // bound to placeholder; solves rebind it
  std::optional<stream_influence> si;
  std::optional<field_influence> gi;
  Eigen::MatrixXd cell_u, cell_v;
};

struct prepared_airfoil::impl {
  airfoil_nodes shape;
  panel_geometry g;
  std::optional<panel_system> sys;  // refers to g: impl never moves (held by unique_ptr)
  std::unique_ptr<grid_parts> grid;  // from prepare_grid()
};

namespace {
bool same_domain(const domain& a, const domain& b) {
  return a.size == b.size && a.grid == b.grid && a.center.x == b.center.x && a.center.y == b.center.y;
}
constexpr std::size_t max_precomputed_stream = 2'000'000;  // grid nodes x panels (~32 MB)
constexpr std::size_t max_precomputed_cells = 4'000'000;   // panels x grid nodes (~64 MB)

bool stop_requested(const std::atomic<bool>* cancel) { return cancel && cancel->load(std::memory_order_relaxed); }

void fill_cell_matrices(const vorticity_grid& grid, const panel_geometry& g, Eigen::MatrixXd& cu,
                        Eigen::MatrixXd& cv, const std::atomic<bool>* cancel = nullptr) {
  const int n = g.size();
  const std::size_t g2 = grid.nodes().size();
  cu.resize(n, static_cast<Eigen::Index>(g2));
  cv.resize(n, static_cast<Eigen::Index>(g2));
  for (std::size_t k = 0; k < g2; ++k) {
    if (k % 64 == 0 && stop_requested(cancel)) return;
    for (int i = 0; i < n; ++i) {
      const vec2 w = grid.outside_fraction()[k] == 0.0 ? vec2{0.0, 0.0} : grid.unit_cell_velocity(k, g.control[i]);
      cu(i, static_cast<Eigen::Index>(k)) = w.x;
      cv(i, static_cast<Eigen::Index>(k)) = w.y;
    }
  }
}
}  // namespace

void prepare_grid(prepared_airfoil& pa, const domain& d, bool with_field, const std::atomic<bool>* cancel) {
  if (!pa.ready() || d.grid < 5 || !(d.size > 0.0)) return;
  auto gp = std::make_unique<grid_parts>();
  gp->d = d;
  const panel_geometry& g = pa.p_->g;
  gp->grid.emplace(d, g, gp->placeholder, cancel);
  if (stop_requested(cancel)) return;
  const std::size_t g2 = gp->grid->nodes().size(), n = static_cast<std::size_t>(g.size());
  if (g2 * n <= max_precomputed_stream) {
    gp->si = point_stream_influence(g, gp->grid->nodes());
    if (with_field) gp->gi = point_influence(g, gp->grid->nodes());
  }
  if (g2 * n <= max_precomputed_cells) fill_cell_matrices(*gp->grid, g, gp->cell_u, gp->cell_v, cancel);
  if (stop_requested(cancel)) return;
  pa.p_->grid = std::move(gp);
}

prepared_airfoil::prepared_airfoil() : p_(std::make_unique<impl>()) {}
prepared_airfoil::~prepared_airfoil() = default;
prepared_airfoil::prepared_airfoil(prepared_airfoil&&) noexcept = default;
prepared_airfoil& prepared_airfoil::operator=(prepared_airfoil&&) noexcept = default;

prepared_airfoil prepare(const solve_case& c, solve_status& status, std::string& message) {
  prepared_airfoil pa;
  status = solve_status::ok;
  if (std::string e = validate(c); !e.empty()) {
    status = solve_status::bad_input;
    message = e;
    return pa;
  }
  try {
    pa.p_->shape = make_airfoil(c.shape, c.panels.lower, c.panels.upper);
    pa.p_->g = make_panels(pa.p_->shape, c.panels.control_point);
  } catch (const std::invalid_argument& ex) {
    status = solve_status::bad_geometry;
    message = ex.what();
    return pa;
  }
  try {
    pa.p_->sys.emplace(pa.p_->g, pa.p_->shape.zero_lift_angle);
  } catch (const std::runtime_error& ex) {
    status = solve_status::singular;
    message = ex.what();
    return pa;
  }
  pa.ready_ = true;
  return pa;
}

solve_result solve(const solve_case& c, const solve_control& control) {
  solve_status st;
  std::string msg;
  const prepared_airfoil pa = prepare(c, st, msg);
  if (st != solve_status::ok) {
    solve_result r;
    r.status = st;
    r.message = msg;
    r.converged = false;
    return r;
  }
  solve_result r = solve(pa, c, control);
  if (r.status == solve_status::ok && c.estimate_uncertainty &&
      !onset_field(c.onset, c.vertical_draft, 0.0, c.grid_domain.size).constant_vorticity()) {
    // Two companions: half the grid resolution and half the panels on the
    // same square; half the square at the same spacing (drafts are defined
    // on the square, so only the first applies to them).
    solve_case fine_grid = c, half_square = c;
    for (solve_case* cc : {&fine_grid, &half_square}) {
      cc->estimate_uncertainty = false;
      cc->want_field = false;
      cc->grid_domain.grid = (c.grid_domain.grid - 1) / 2 + 1;
    }
    fine_grid.panels.lower = std::max(2, c.panels.lower / 2);
    fine_grid.panels.upper = std::max(2, c.panels.upper / 2);
    half_square.grid_domain.size = 0.5 * c.grid_domain.size;
    std::vector<const solve_case*> companions{&fine_grid};
    if (!c.vertical_draft) companions.push_back(&half_square);
    for (const solve_case* cc : companions) {
      if (!validate(*cc).empty()) continue;
      const solve_result rc = solve(*cc, {nullptr, control.cancel});
      if (rc.status != solve_status::ok) continue;
      r.cl_uncertainty = std::max(r.cl_uncertainty.value_or(0.0), std::abs(r.cl - rc.cl));
    }
  }
  return r;
}

std::vector<solve_result> solve_polar(const solve_case& c, const std::vector<double>& alphas_deg,
                                      const solve_control& control) {
  std::vector<solve_result> out;
  solve_status st;
  std::string msg;
  prepared_airfoil pa = prepare(c, st, msg);
  // Rotational onsets (and field output) reuse one prepared grid across angles.
  const bool needs_grid =
      c.want_field || !onset_field(c.onset, c.vertical_draft, 0.0, c.grid_domain.size).constant_vorticity();
  if (st == solve_status::ok && needs_grid) prepare_grid(pa, c.grid_domain, c.want_field, control.cancel);
  for (double a : alphas_deg) {
    if (control.cancel && control.cancel->load(std::memory_order_relaxed)) {
      solve_result r;
      r.status = solve_status::canceled;
      r.message = "canceled";
      r.converged = false;
      out.push_back(std::move(r));
      continue;
    }
    solve_case ca = c;
    ca.alpha_deg = a;
    if (st != solve_status::ok) {
      solve_result r;
      r.status = st;
      r.message = msg;
      r.converged = false;
      out.push_back(std::move(r));
      continue;
    }
    if (std::string e = validate(ca); !e.empty()) {
      solve_result r;
      r.status = solve_status::bad_input;
      r.message = e;
      r.converged = false;
      out.push_back(std::move(r));
      continue;
    }
    out.push_back(solve(pa, ca, {nullptr, control.cancel}));
    if (control.progress) control.progress(static_cast<int>(out.size()), 0.0);
  }
  return out;
}

solve_result solve(const prepared_airfoil& pa, const solve_case& c, const solve_control& control) {
  const onset_field onset(c.onset, c.vertical_draft, c.alpha_deg * pi / 180.0, c.grid_domain.size);
  return solve(pa, c, onset, control);
}

solve_result solve(const prepared_airfoil& pa, const solve_case& c, const onset_model& onset,
                   const solve_control& control) {
  solve_result r;
  if (!pa.ready()) {
    r.status = solve_status::bad_input;
    r.message = "prepared airfoil is not usable";
    r.converged = false;
    return r;
  }
  const airfoil_nodes& shape = pa.p_->shape;
  const panel_geometry& g = pa.p_->g;
  const panel_system* sys = &*pa.p_->sys;
  const int n = g.size();
  const double alpha = c.alpha_deg * pi / 180.0;

  // Every long loop below reads the cancel flag; a canceled solve returns
  // at the next check and its partial arrays are never used.
  const auto stopped = [&] { return stop_requested(control.cancel); };
  const auto canceled = [&r] {
    r = solve_result{};
    r.status = solve_status::canceled;
    r.message = "canceled";
    r.converged = false;
    return r;
  };
  std::vector<vec2> v0(n);
  for (int i = 0; i < n; ++i) v0[i] = onset.velocity(g.control[i]);
  const Eigen::VectorXd sigma = sys->solve_sources(v0);

  const bool rotational = !onset.constant_vorticity();
  const grid_parts* parts =
      pa.p_->grid && same_domain(pa.p_->grid->d, c.grid_domain) ? pa.p_->grid.get() : nullptr;
  std::optional<vorticity_grid> grid;
  if (rotational || c.want_field) {
    if (parts)
      grid.emplace(*parts->grid, onset);
    else
      grid.emplace(c.grid_domain, g, onset, control.cancel);
    if (stopped()) return canceled();
  }

  // Panel influence at the grid nodes: precomputed (or prepared) when it fits.
  const std::size_t g2 = grid ? grid->nodes().size() : 0;
  const bool precompute = grid && g2 * n <= max_precomputed_stream;
  std::optional<field_influence> gi_own;
  std::optional<stream_influence> si_own;
  const field_influence* gi = nullptr;
  const stream_influence* si = nullptr;
  const vec2 interior = interior_point(g);
  std::vector<double> psi_fixed(g2, 0.0);  // onset + sources: the same every iteration
  if (grid) {
    if (precompute) {
      if (parts && parts->si) {
        si = &*parts->si;
      } else {
        si_own = point_stream_influence(g, grid->nodes());
        si = &*si_own;
      }
      if (c.want_field) {
        if (parts && parts->gi) {
          gi = &*parts->gi;
        } else {
          gi_own = point_influence(g, grid->nodes());
          gi = &*gi_own;
        }
      }
    }
    for (std::size_t k = 0; k < g2; ++k) {
      if (k % 64 == 0 && stopped()) return canceled();
      const vec2 p = grid->nodes()[k];
      double ps = net_source_stream(g, sigma, p, interior);
      if (si) {
        ps += si->Ps.row(k).dot(sigma);
      } else {
        for (int j = 0; j < n; ++j) ps += sigma[j] * unit_stream(g, j, p, interior).source;
      }
      psi_fixed[k] = grid->onset_psi()[k] + ps;
    }
  }
  auto grid_stream = [&](const Eigen::VectorXd& gamma, const std::vector<double>& zp, std::vector<double>& out) {
    grid->vorticity_stream_at_nodes(zp, out, control.cancel);
    Eigen::VectorXd pv;
    if (si) pv = si->Pv * gamma;
    for (std::size_t k = 0; k < g2; ++k) {
      double v = 0.0;
      if (si) {
        v = pv[static_cast<Eigen::Index>(k)];
      } else {
        if (k % 64 == 0 && stopped()) return;  // the caller sees the flag
        for (int j = 0; j < n; ++j) v += gamma[j] * unit_stream(g, j, grid->nodes()[k], interior).vortex;
      }
      out[k] += psi_fixed[k] + v;
    }
  };
  // Velocity of unit cell vorticity at the control points (the area integral
  // of eq. 3.44 and its tangential form), precomputed when it fits.
  Eigen::MatrixXd cell_u_own, cell_v_own;
  const Eigen::MatrixXd* cell_u = &cell_u_own;
  const Eigen::MatrixXd* cell_v = &cell_v_own;
  if (rotational && g2 * n <= max_precomputed_cells) {
    if (parts && parts->cell_u.size() > 0) {
      cell_u = &parts->cell_u;
      cell_v = &parts->cell_v;
    } else {
      fill_cell_matrices(*grid, g, cell_u_own, cell_v_own, control.cancel);
      if (stopped()) return canceled();
    }
  }

  std::vector<double> u, v, psi, zeta_prime(g2, 0.0), zeta_used(g2, 0.0), zeta_next(g2, 0.0);
  auto grid_velocity = [&](const Eigen::VectorXd& gamma, const std::vector<double>& zp) {
    grid->vorticity_velocity_at_nodes(zp, u, v);
    for (std::size_t k = 0; k < g2; ++k) {
      double su, sv;
      if (grid->blocked()[k]) {
        u[k] = v[k] = 0.0;
        continue;
      }
      if (!gi && k % 64 == 0 && stopped()) return;  // the caller sees the flag
      if (gi) {
        su = gi->Su.row(k).dot(sigma) + gi->Sv.row(k).dot(gamma);
        sv = gi->Sv.row(k).dot(sigma) - gi->Su.row(k).dot(gamma);
      } else {
        const vec2 pv = panel_velocity(g, sigma, gamma, grid->nodes()[k]);
        su = pv.x;
        sv = pv.y;
      }
      u[k] += grid->onset_u()[k] + su;
      v[k] += grid->onset_v()[k] + sv;
    }
  };

  // Which datum the iteration holds: a stated one for parallel headwinds,
  // the inflow edge (VORFLD transport) otherwise.
  const bool held = rotational && onset.parallel_headwind() && c.datum.kind != datum_kind::inflow_edge;
  r.datum_used = held || !rotational ? c.datum.kind : datum_kind::inflow_edge;
  double datum_height = c.datum.height;
  // Total stream function at a point off the grid (onset, panels, cells).
  std::vector<vec2> cont_unit[2];  // continuation velocity at the control points per unit displacement
  if (held) {
    grid->set_continuation(continuation_reach * c.grid_domain.size);
    for (int side = 0; side < 2; ++side)
      for (int i = 0; i < n; ++i) cont_unit[side].push_back(grid->continuation_unit_velocity(side, g.control[i]));
  }
  auto point_stream = [&](const Eigen::VectorXd& gamma, const std::vector<double>& zp, vec2 p) {
    return onset.stream_function(p) + panel_stream_function(g, sigma, gamma, p) + grid->vorticity_stream(zp, p) +
           grid->continuation_stream(zp, p);
  };

  Eigen::VectorXd gamma, gamma_prev;
  std::vector<vec2> extra;
  const double scale = onset.speed_scale();
  anderson_mixer mixer(4, c.iterate.relaxation);
  r.converged = !rotational;
  r.status = solve_status::ok;
  for (int k = 1; k <= c.iterate.max; ++k) {
    if (control.cancel && control.cancel->load(std::memory_order_relaxed)) {
      r.status = solve_status::canceled;
      r.message = "canceled";
      r.converged = false;
      return r;
    }
    zeta_used = zeta_prime;
    extra.clear();
    if (rotational && k > 1) {
      extra.resize(n);
      if (cell_u->size() > 0) {
        const Eigen::Map<const Eigen::VectorXd> z(zeta_used.data(), static_cast<Eigen::Index>(g2));
        const Eigen::VectorXd eu = *cell_u * z, ev = *cell_v * z;
        for (int i = 0; i < n; ++i) extra[i] = {eu[i], ev[i]};
      } else {
        for (int i = 0; i < n; ++i) {
          if (i % 8 == 0 && stopped()) return canceled();
          extra[i] = grid->vorticity_velocity(zeta_used, g.control[i]);
        }
      }
      if (held)
        for (int side = 0; side < 2; ++side) {
          const double d = grid->edge_displacement(zeta_used, side);
          for (int i = 0; i < n; ++i) {
            extra[i].x += d * cont_unit[side][i].x;
            extra[i].y += d * cont_unit[side][i].y;
          }
        }
    }
    gamma = sys->solve_vortices(v0, sigma, extra);
    r.iterations = k;
    if (!rotational) break;
    grid_stream(gamma, zeta_used, psi);
    if (stopped()) return canceled();
    if (held) grid->add_continuation_stream_at_nodes(zeta_used, psi);
    if (held) {
      // psi_body from the dividing streamline at the stagnation point; the
      // shift maps it to psi_up(y_s).
      const stagnation_point sp = find_stagnation(g, sys->surface_speed(v0, sigma, gamma, extra));
      if (c.datum.kind == datum_kind::stagnation_height) datum_height = onset.wind_height(sp.at);
      const double shift = onset.upstream_stream(datum_height) - point_stream(gamma, zeta_used, sp.probe);
      zeta_next = grid->held_vorticity(psi, shift, datum_height);
    } else {
      zeta_next = grid->transport(psi);
    }
    {
      const Eigen::Map<const Eigen::VectorXd> x(zeta_prime.data(), static_cast<Eigen::Index>(g2));
      const Eigen::Map<const Eigen::VectorXd> tx(zeta_next.data(), static_cast<Eigen::Index>(g2));
      const Eigen::VectorXd nx = mixer.next(x, tx);
      for (std::size_t q = 0; q < g2; ++q) zeta_prime[q] = grid->outside_fraction()[q] == 0.0 ? 0.0 : nx[static_cast<Eigen::Index>(q)];
    }
    if (k > 1) {
      const double res = (gamma - gamma_prev).cwiseAbs().maxCoeff() / scale;
      r.residual_history.push_back(res);
      if (control.progress) control.progress(k, res);
      if (!std::isfinite(res)) {
        r.status = solve_status::singular;
        r.message = "iteration diverged (non-finite vortex strengths)";
        r.converged = false;
        return r;
      }
      if (res <= c.iterate.tolerance) {
        r.converged = true;
        break;
      }
    } else if (control.progress) {
      control.progress(k, 0.0);
    }
    gamma_prev = gamma;
  }
  if (rotational && !r.converged) {
    r.status = solve_status::not_converged;
    r.message = cat("not converged after ", r.iterations, " iterations");
  }

  if (!extra.empty() && static_cast<int>(extra.size()) != n) extra.clear();
  Eigen::VectorXd vs = sys->surface_speed(v0, sigma, gamma, extra);

  // U(y_inf): far-upstream speed on the stagnation streamline.
  upstream_point up =
      find_upstream(g, vs, onset, c.grid_domain, [&](vec2 p) { return onset.stream_function(p); });
  if (held) {
    // The layer held by the datum arrives at the stagnation point; y_upstream
    // is where that layer crosses the left edge (airfoil axes).
    up.speed = onset.upstream_speed(datum_height);
    up.y = (datum_height + up.x * std::sin(alpha)) / std::cos(alpha);
  }
  r.datum_height = held ? datum_height : onset.wind_height({up.x, up.y});
  r.u_upstream = up.speed;
  r.y_upstream = up.y;
  r.x_upstream = up.x;
  r.reference_is_stagnation = c.cp_reference.stagnation_streamline;
  r.reference_speed = c.cp_reference.stagnation_streamline ? up.speed : c.cp_reference.speed;

  // Boundary layers (and with displacement coupling the coupled surface speed).
  if (c.viscous)
    r.viscous = solve_viscous(*sys, v0, extra, r.reference_speed, alpha, *c.viscous, vs,
                              [&onset](vec2 p) { return onset.velocity(p); });

  const double head2 = up.speed * up.speed, ref2 = r.reference_speed * r.reference_speed;
  Eigen::VectorXd cp(n);
  for (int i = 0; i < n; ++i) cp[i] = (head2 - vs[i] * vs[i]) / ref2;
  const force_coefficients f = integrate_forces(g, cp, alpha);
  r.cl = f.cl;
  r.cd = f.cd;
  r.cm_le = f.cm_le;
  r.cm_c4 = f.cm_c4;
  r.zero_lift_angle_deg = shape.zero_lift_angle * 180.0 / pi;

  r.nodes = g.nodes;
  r.lower_panels = g.lower;
  r.upper_panels = g.upper;
  for (int i = 0; i < n; ++i) {
    r.x.push_back(g.control[i].x);
    r.y.push_back(g.control[i].y);
    r.sigma.push_back(sigma[i]);
    r.gamma.push_back(gamma[i]);
    r.vs.push_back(vs[i]);
    r.cp.push_back(cp[i]);
  }
  for (int i = g.lower - 1; i >= 0; --i) {
    r.lower.x.push_back(g.control[i].x);
    r.lower.y.push_back(g.control[i].y);
    r.lower.cp.push_back(cp[i]);
  }
  for (int i = g.lower; i < n; ++i) {
    r.upper.x.push_back(g.control[i].x);
    r.upper.y.push_back(g.control[i].y);
    r.upper.cp.push_back(cp[i]);
  }

  if (c.want_field && grid) {
    grid_velocity(gamma, zeta_used);
    if (!rotational) grid_stream(gamma, zeta_used, psi);
    if (stopped()) return canceled();
    grid_field fld;
    fld.n = grid->n();
    for (std::size_t k = 0; k < g2; ++k) {
      fld.x.push_back(grid->nodes()[k].x);
      fld.y.push_back(grid->nodes()[k].y);
      fld.u.push_back(u[k]);
      fld.v.push_back(v[k]);
      fld.onset_vorticity.push_back(grid->onset_vorticity()[k]);
      fld.vorticity.push_back(grid->onset_vorticity()[k] + (rotational ? zeta_prime[k] : 0.0));
      fld.stream_function.push_back(psi[k]);
      fld.inside.push_back(grid->blocked()[k]);
    }
    r.field = std::move(fld);
  }

  // Never hand out a NaN: a non-finite coefficient is a numerical failure.
  bool finite = finite_all({r.cl, r.cd, r.cm_le, r.cm_c4, r.u_upstream, r.y_upstream, r.reference_speed});
  for (double x : r.cp) finite = finite && std::isfinite(x);
  if (!finite) {
    r = solve_result{};
    r.status = solve_status::singular;
    r.message = "non-finite result (numerically singular case)";
    r.converged = false;
  }
  return r;
}

}  // namespace shearfoil::solver
