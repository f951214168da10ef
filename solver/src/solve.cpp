// solve(): composes the stages for one case (program AIRFOIL's MAIN loop).
//
//   geometry -> onset -> influence + panel system (factorised once) -> sources
//   -> [vortices -> grid velocities -> stream function -> vorticity transport]*
//   -> surface speed -> U(y_inf) on the stagnation streamline -> Cp -> forces.
#include "shearfoil/solver/solve.hpp"

#include "anderson_mixer.hpp"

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
#include "shearfoil/solver/far_field.hpp"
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

// The vorticity iteration zeta' = T(zeta') is mixed by anderson_mixer
// (anderson_mixer.hpp): the seed's plain iteration (depth 0, beta 1)
// oscillates for strong jets, Anderson mixing converges in 6-12.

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
// the coupling of panels and cells (far_field.hpp), and with field output the
// panels' velocities at the nodes.
struct grid_parts {
  domain d;
  onset_field placeholder{uniform_flow{1.0}, std::nullopt, 0.0, 1.0};
  std::optional<vorticity_grid> grid;  // bound to placeholder; solves rebind it
  std::optional<grid_coupling> coupling;
  std::optional<field_influence> gi;
};

struct prepared_airfoil::impl {
  airfoil_nodes shape;
  panel_geometry g;
  std::optional<panel_system> sys;  // refers to g: impl never moves (held by unique_ptr)
  std::unique_ptr<grid_parts> grid;       // from prepare_grid()
  std::unique_ptr<grid_parts> companion;  // the extrapolation's coarser grid on the same square
};

namespace {
bool same_domain(const domain& a, const domain& b) {
  return a.size == b.size && a.grid == b.grid && a.center.x == b.center.x && a.center.y == b.center.y;
}
constexpr std::size_t max_precomputed_field = 2'000'000;  // grid nodes x panels (~32 MB), field output only

bool stop_requested(const std::atomic<bool>* cancel) { return cancel && cancel->load(std::memory_order_relaxed); }
}  // namespace

namespace {
std::unique_ptr<grid_parts> make_grid_parts(const panel_geometry& g, const domain& d, bool with_field,
                                            const std::atomic<bool>* cancel) {
  auto gp = std::make_unique<grid_parts>();
  gp->d = d;
  gp->grid.emplace(d, g, gp->placeholder, cancel);
  if (stop_requested(cancel)) return nullptr;
  gp->coupling.emplace(*gp->grid, g, cancel);
  if (stop_requested(cancel)) return nullptr;
  const std::size_t g2 = gp->grid->nodes().size(), n = static_cast<std::size_t>(g.size());
  if (with_field && g2 * n <= max_precomputed_field) gp->gi = point_influence(g, gp->grid->nodes());
  return gp;
}
// The extrapolation's companion grid: (G - 1)/2 + 1 nodes on the same square.
domain companion_domain(const domain& d) {
  domain c = d;
  c.grid = (d.grid - 1) / 2 + 1;
  return c;
}
constexpr int min_extrapolated_grid = 9;
}  // namespace

void prepare_grid(prepared_airfoil& pa, const domain& d, bool with_field, const std::atomic<bool>* cancel) {
  if (!pa.ready() || d.grid < 5 || !(d.size > 0.0)) return;
  const panel_geometry& g = pa.p_->g;
  std::unique_ptr<grid_parts> gp = make_grid_parts(g, d, with_field, cancel);
  if (!gp) return;
  std::unique_ptr<grid_parts> cp;
  if (d.grid >= min_extrapolated_grid) {
    cp = make_grid_parts(g, companion_domain(d), false, cancel);
    if (!cp) return;
  }
  pa.p_->grid = std::move(gp);
  pa.p_->companion = std::move(cp);
}

prepared_airfoil::prepared_airfoil() : p_(std::make_unique<impl>()) {}
prepared_airfoil::~prepared_airfoil() = default;
prepared_airfoil::prepared_airfoil(prepared_airfoil&&) noexcept = default;
prepared_airfoil& prepared_airfoil::operator=(prepared_airfoil&&) noexcept = default;

prepared_airfoil prepare(const solve_case& c, solve_status& status, std::string& message,
                         const std::atomic<bool>* cancel) {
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
    pa.p_->sys.emplace(pa.p_->g, pa.p_->shape.zero_lift_angle, cancel);
  } catch (const set_up_canceled&) {
    status = solve_status::canceled;
    message = "canceled";
    return pa;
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
  const prepared_airfoil pa = prepare(c, st, msg, control.cancel);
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
    // The grid: an extrapolated result states the size of its correction
    // (which bounds the grid error left; measured 5-20 times smaller); any
    // other the change to half the grid resolution with half the panels. The
    // square (headwinds only: drafts are defined on the square): half the
    // square at the same spacing, compared on the case's own grid.
    std::vector<solve_case> companions;
    const double cl_own = r.cl_unextrapolated.value_or(r.cl);
    if (r.cl_unextrapolated) {
      r.cl_uncertainty = std::abs(r.cl - *r.cl_unextrapolated);
    } else {
      solve_case coarse = c;
      coarse.grid_domain.grid = (c.grid_domain.grid - 1) / 2 + 1;
      coarse.panels.lower = std::max(2, c.panels.lower / 2);
      coarse.panels.upper = std::max(2, c.panels.upper / 2);
      companions.push_back(coarse);
    }
    if (!c.vertical_draft) {
      solve_case half = c;
      half.grid_domain.grid = (c.grid_domain.grid - 1) / 2 + 1;
      half.grid_domain.size = 0.5 * c.grid_domain.size;
      half.extrapolate_grid = false;
      companions.push_back(half);
    }
    for (solve_case& cc : companions) {
      cc.estimate_uncertainty = false;
      cc.want_field = false;
      if (!validate(cc).empty()) continue;
      const solve_result rc = solve(cc, {nullptr, control.cancel});
      if (rc.status != solve_status::ok) continue;
      const double base = cc.extrapolate_grid ? r.cl : cl_own;
      r.cl_uncertainty = std::max(r.cl_uncertainty.value_or(0.0), std::abs(base - rc.cl));
    }
  }
  return r;
}

std::vector<solve_result> solve_polar(const solve_case& c, const std::vector<double>& alphas_deg,
                                      const solve_control& control) {
  std::vector<solve_result> out;
  solve_status st;
  std::string msg;
  prepared_airfoil pa = prepare(c, st, msg, control.cancel);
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

namespace {

solve_result canceled_result() {
  solve_result r;
  r.status = solve_status::canceled;
  r.message = "canceled";
  r.converged = false;
  return r;
}

// One solve's working state, filled by the named steps of solve() below.
struct solve_state {
  const solve_case& c;
  const onset_model& onset;
  const panel_geometry& g;
  const panel_system& sys;
  const std::atomic<bool>* cancel;
  int n = 0;
  bool rotational = false;
  bool held = false;  // a stated datum holds the iteration (parallel headwinds)
  std::vector<vec2> v0;  // onset at the control points
  Eigen::VectorXd sigma, gamma;
  // The grid and its coupling to the panels: the prepared ones or our own.
  const grid_parts* parts = nullptr;
  std::optional<vorticity_grid> grid;
  std::optional<grid_coupling> own_coupling;
  const grid_coupling* coupling = nullptr;
  std::size_t g2 = 0;
  std::vector<double> psi_fixed;  // onset + sources at the nodes: the same every iteration
  std::vector<double> psi, zeta_prime, zeta_used;
  std::vector<vec2> extra;        // rotational velocity at the control points
  std::vector<vec2> cont_unit[2];  // continuation velocity at the control points per unit displacement
  double datum_height = 0.0;

  solve_state(const solve_case& cc, const onset_model& o, const panel_geometry& gg, const panel_system& s,
              const std::atomic<bool>* cn)
      : c(cc), onset(o), g(gg), sys(s), cancel(cn), n(gg.size()) {}
  bool stopped() const { return stop_requested(cancel); }
};

// Onset at the control points and the source strengths (eq. 3.38).
void solve_sources(solve_state& s) {
  s.v0.resize(s.n);
  for (int i = 0; i < s.n; ++i) s.v0[i] = s.onset.velocity(s.g.control[i]);
  s.sigma = s.sys.solve_sources(s.v0);
}

// Rotational iterations label every node by its stream function, which must
// then be single-valued: a net source q = sum sigma_j l_j (the collocated
// onset flux does not close exactly; q = O(1/N)) gives psi a jump of 2 pi q
// along its branch cut, which runs downstream through the wake and the jet,
// and every node across it gets another layer's vorticity. That spurious
// vorticity grows with the square (Cl fell 1.6 % per doubling of S for the
// 0.5-chord jet) and made Cl converge at first order in N. A uniform density
// -q / L closes the flux; it changes the normal velocity at the control
// points by O(q / L), the order of the collocation error itself. Only for a
// held datum whose onset vorticity varies (a constant one is carried
// unchanged, and such a solve stays the irrotational one); the inflow-edge
// transport stays the dissertation's (for its drafts this changes Cl by
// 0.2-0.4 %, far less than that first-order transport's own grid error).
void close_source_flux(solve_state& s) {
  const std::vector<double>& z0 = s.grid->onset_vorticity();
  double lo = HUGE_VAL, hi = -HUGE_VAL;
  for (std::size_t k = 0; k < s.g2; ++k)
    if (!s.grid->blocked()[k]) {
      lo = std::min(lo, z0[k]);
      hi = std::max(hi, z0[k]);
    }
  if (!(hi - lo > 1e-9 * s.onset.speed_scale())) return;
  double q = 0.0, length = 0.0;
  for (int j = 0; j < s.n; ++j) {
    q += s.sigma[j] * s.g.length[j];
    length += s.g.length[j];
  }
  s.sigma.array() -= q / length;
}

// The grid over the square (prepared or built), its coupling to the panels
// and the fixed part of the stream function at its nodes. False when canceled.
bool bind_grid(solve_state& s) {
  if (s.parts) {
    s.grid.emplace(*s.parts->grid, s.onset);
    s.coupling = &*s.parts->coupling;
  } else {
    s.grid.emplace(s.c.grid_domain, s.g, s.onset, s.cancel);
    if (s.stopped()) return false;
    s.own_coupling.emplace(*s.grid, s.g, s.cancel);
    if (s.stopped()) return false;
    s.coupling = &*s.own_coupling;
  }
  s.g2 = s.grid->nodes().size();
  if (s.held) close_source_flux(s);
  s.psi_fixed = s.grid->onset_psi();
  s.coupling->add_source_stream(s.sigma, s.psi_fixed);
  s.zeta_prime.assign(s.g2, 0.0);
  s.zeta_used.assign(s.g2, 0.0);
  return true;
}

// Stream function at every node: onset, sources, vortices, cell vorticity and
// (held datum) the continuation beyond the square.
void node_stream(solve_state& s) {
  s.grid->vorticity_stream_at_nodes(s.zeta_used, s.psi, s.cancel);
  if (s.stopped()) return;
  for (std::size_t k = 0; k < s.g2; ++k) s.psi[k] += s.psi_fixed[k];
  s.coupling->add_vortex_stream(s.gamma, s.psi);
  if (s.held) s.grid->add_continuation_stream_at_nodes(s.zeta_used, s.psi);
}

// Velocity of the perturbation vorticity at the control points (the area
// integral of eq. 3.44), with the held datum's continuation.
void rotational_velocity(solve_state& s) {
  s.coupling->cell_velocity(s.zeta_used, s.extra);
  if (!s.held) return;
  for (int side = 0; side < 2; ++side) {
    const double d = s.grid->edge_displacement(s.zeta_used, side);
    for (int i = 0; i < s.n; ++i) {
      s.extra[i].x += d * s.cont_unit[side][i].x;
      s.extra[i].y += d * s.cont_unit[side][i].y;
    }
  }
}

// The vorticity that the current flow carries: omega_up(Y(psi)) held by the
// datum, or the inflow edge's transport (VORFLD).
std::vector<double> carried_vorticity(solve_state& s) {
  if (!s.held) return s.grid->transport(s.psi);
  // psi_body from the dividing streamline at the stagnation point; the shift
  // maps it to psi_up(y_s).
  const stagnation_point sp = find_stagnation(s.g, s.sys.surface_speed(s.v0, s.sigma, s.gamma, s.extra));
  if (s.c.datum.kind == datum_kind::stagnation_height) s.datum_height = s.onset.wind_height(sp.at);
  const double psi_probe = s.onset.stream_function(sp.probe) + panel_stream_function(s.g, s.sigma, s.gamma, sp.probe) +
                           s.grid->vorticity_stream(s.zeta_used, sp.probe) +
                           s.grid->continuation_stream(s.zeta_used, sp.probe);
  const double shift = s.onset.upstream_stream(s.datum_height) - psi_probe;
  return s.grid->held_vorticity(s.psi, shift, s.datum_height);
}

// The fixed-point iteration on the perturbation vorticity with Anderson
// mixing; fills r.iterations, residual_history, converged and status. False
// when canceled.
bool iterate(solve_state& s, solve_result& r, const solve_control& control) {
  const solve_case& c = s.c;
  if (s.held) {
    s.grid->set_continuation(continuation_reach * c.grid_domain.size);
    for (int side = 0; side < 2; ++side)
      for (int i = 0; i < s.n; ++i) s.cont_unit[side].push_back(s.grid->continuation_unit_velocity(side, s.g.control[i]));
  }
  Eigen::VectorXd gamma_prev;
  const double scale = s.onset.speed_scale();
  anderson_mixer mixer(4, c.iterate.relaxation);
  r.converged = !s.rotational;
  r.status = solve_status::ok;
  for (int k = 1; k <= c.iterate.max; ++k) {
    if (s.stopped()) return false;
    s.zeta_used = s.zeta_prime;
    s.extra.clear();
    if (s.rotational && k > 1) rotational_velocity(s);
    s.gamma = s.sys.solve_vortices(s.v0, s.sigma, s.extra);
    r.iterations = k;
    if (!s.rotational) break;
    node_stream(s);
    if (s.stopped()) return false;
    const std::vector<double> zeta_next = carried_vorticity(s);
    {
      const Eigen::Map<const Eigen::VectorXd> x(s.zeta_prime.data(), static_cast<Eigen::Index>(s.g2));
      const Eigen::Map<const Eigen::VectorXd> tx(zeta_next.data(), static_cast<Eigen::Index>(s.g2));
      const Eigen::VectorXd nx = mixer.next(x, tx);
      const std::vector<double>& outside = s.grid->outside_fraction();
      for (std::size_t q = 0; q < s.g2; ++q) s.zeta_prime[q] = outside[q] == 0.0 ? 0.0 : nx[static_cast<Eigen::Index>(q)];
    }
    if (k > 1) {
      const double res = (s.gamma - gamma_prev).cwiseAbs().maxCoeff() / scale;
      r.residual_history.push_back(res);
      if (control.progress) control.progress(k, res);
      if (!std::isfinite(res)) {
        r.status = solve_status::singular;
        r.message = "iteration diverged (non-finite vortex strengths)";
        r.converged = false;
        return true;
      }
      if (res <= c.iterate.tolerance) {
        r.converged = true;
        break;
      }
    } else if (control.progress) {
      control.progress(k, 0.0);
    }
    gamma_prev = s.gamma;
  }
  if (s.rotational && !r.converged) {
    r.status = solve_status::not_converged;
    r.message = cat("not converged after ", r.iterations, " iterations");
  }
  return true;
}

// U(y_inf) and the Cp reference: the onset's stagnation streamline at the
// inflow boundary, or the held layer.
void upstream_reference(const solve_state& s, const Eigen::VectorXd& vs, solve_result& r) {
  const onset_model& onset = s.onset;
  const double alpha = s.c.alpha_deg * pi / 180.0;
  upstream_point up =
      find_upstream(s.g, vs, onset, s.c.grid_domain, [&](vec2 p) { return onset.stream_function(p); });
  if (s.held) {
    // The layer held by the datum arrives at the stagnation point; y_upstream
    // is where that layer crosses the left edge (airfoil axes).
    up.speed = onset.upstream_speed(s.datum_height);
    up.y = (s.datum_height + up.x * std::sin(alpha)) / std::cos(alpha);
  }
  r.datum_height = s.held ? s.datum_height : onset.wind_height({up.x, up.y});
  r.u_upstream = up.speed;
  r.y_upstream = up.y;
  r.x_upstream = up.x;
  r.reference_is_stagnation = s.c.cp_reference.stagnation_streamline;
  r.reference_speed = s.c.cp_reference.stagnation_streamline ? up.speed : s.c.cp_reference.speed;
}

// Cp from the surface speed, the forces and the per-panel arrays.
void surface_results(const solve_state& s, const airfoil_nodes& shape, const Eigen::VectorXd& vs, solve_result& r) {
  const panel_geometry& g = s.g;
  const int n = s.n;
  const double head2 = r.u_upstream * r.u_upstream, ref2 = r.reference_speed * r.reference_speed;
  Eigen::VectorXd cp(n);
  for (int i = 0; i < n; ++i) cp[i] = (head2 - vs[i] * vs[i]) / ref2;
  const force_coefficients f = integrate_forces(g, cp, s.c.alpha_deg * pi / 180.0);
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
    r.sigma.push_back(s.sigma[i]);
    r.gamma.push_back(s.gamma[i]);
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
}

// Velocity, vorticity and stream function at the grid nodes. False when canceled.
bool field_output(solve_state& s, solve_result& r) {
  const vorticity_grid& grid = *s.grid;
  const std::size_t g2 = s.g2;
  std::optional<field_influence> gi_own;
  const field_influence* gi = s.parts && s.parts->gi ? &*s.parts->gi : nullptr;
  if (!gi && g2 * static_cast<std::size_t>(s.n) <= max_precomputed_field) {
    gi_own = point_influence(s.g, grid.nodes());
    gi = &*gi_own;
  }
  std::vector<double> u, v;
  grid.vorticity_velocity_at_nodes(s.zeta_used, u, v);
  for (std::size_t k = 0; k < g2; ++k) {
    if (grid.blocked()[k]) {
      u[k] = v[k] = 0.0;
      continue;
    }
    if (!gi && k % 64 == 0 && s.stopped()) return false;
    double su, sv;
    if (gi) {
      su = gi->Su.row(k).dot(s.sigma) + gi->Sv.row(k).dot(s.gamma);
      sv = gi->Sv.row(k).dot(s.sigma) - gi->Su.row(k).dot(s.gamma);
    } else {
      const vec2 pv = panel_velocity(s.g, s.sigma, s.gamma, grid.nodes()[k]);
      su = pv.x;
      sv = pv.y;
    }
    u[k] += grid.onset_u()[k] + su;
    v[k] += grid.onset_v()[k] + sv;
  }
  if (!s.rotational) node_stream(s);
  if (s.stopped()) return false;
  grid_field fld;
  fld.n = grid.n();
  for (std::size_t k = 0; k < g2; ++k) {
    fld.x.push_back(grid.nodes()[k].x);
    fld.y.push_back(grid.nodes()[k].y);
    fld.u.push_back(u[k]);
    fld.v.push_back(v[k]);
    fld.onset_vorticity.push_back(grid.onset_vorticity()[k]);
    fld.vorticity.push_back(grid.onset_vorticity()[k] + (s.rotational ? s.zeta_prime[k] : 0.0));
    fld.stream_function.push_back(s.psi[k]);
    fld.inside.push_back(grid.blocked()[k]);
  }
  r.field = std::move(fld);
  return true;
}


// One solve on the case's own grid (parts: the prepared grid for it, or null).
solve_result solve_on_grid(const airfoil_nodes& shape, const panel_geometry& g, const panel_system& sys,
                           const solve_case& c, const onset_model& onset, const solve_control& control,
                           const grid_parts* parts) {
  solve_result r;
  // Every long loop below reads the cancel flag; a canceled solve returns
  // at the next check and its partial arrays are never used.
  solve_state s(c, onset, g, sys, control.cancel);
  s.rotational = !onset.constant_vorticity();
  solve_sources(s);
  s.parts = parts;
  // Which datum the iteration holds: a stated one for parallel headwinds,
  // the inflow edge (VORFLD transport) otherwise.
  s.held = s.rotational && onset.parallel_headwind() && c.datum.kind != datum_kind::inflow_edge;
  if ((s.rotational || c.want_field) && !bind_grid(s)) return canceled_result();

  r.datum_used = s.held || !s.rotational ? c.datum.kind : datum_kind::inflow_edge;
  s.datum_height = c.datum.height;
  if (!iterate(s, r, control)) return canceled_result();
  if (r.status == solve_status::singular) return r;

  if (!s.extra.empty() && static_cast<int>(s.extra.size()) != s.n) s.extra.clear();
  Eigen::VectorXd vs = s.sys.surface_speed(s.v0, s.sigma, s.gamma, s.extra);
  upstream_reference(s, vs, r);
  // Boundary layers (and with displacement coupling the coupled surface speed).
  if (c.viscous)
    r.viscous = solve_viscous(s.sys, s.v0, s.extra, r.reference_speed, c.alpha_deg * pi / 180.0, *c.viscous, vs,
                              [&onset](vec2 p) { return onset.velocity(p); });
  surface_results(s, shape, vs, r);
  if (c.want_field && s.grid && !field_output(s, r)) return canceled_result();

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

// Richardson extrapolation h -> 0 of the surface solution from the solve r
// (spacing h) and its companion rc (spacing h_c = ratio h) on the same
// panels: second order, f_0 = f_h + (f_h - f_hc) / (ratio^2 - 1) for Cp and
// the surface speed, then the forces from the extrapolated Cp.
void extrapolate_surface(const panel_geometry& g, double alpha, double ratio, const solve_result& rc,
                         solve_result& r) {
  const double w = 1.0 / (ratio * ratio - 1.0);
  const int n = g.size();
  Eigen::VectorXd cp(n);
  for (int i = 0; i < n; ++i) {
    cp[i] = r.cp[i] + w * (r.cp[i] - rc.cp[i]);
    r.vs[i] += w * (r.vs[i] - rc.vs[i]);
    r.cp[i] = cp[i];
  }
  r.lower.cp.clear();
  r.upper.cp.clear();
  for (int i = g.lower - 1; i >= 0; --i) r.lower.cp.push_back(cp[i]);
  for (int i = g.lower; i < n; ++i) r.upper.cp.push_back(cp[i]);
  r.cl_unextrapolated = r.cl;
  const force_coefficients f = integrate_forces(g, cp, alpha);
  r.cl = f.cl;
  r.cd = f.cd;
  r.cm_le = f.cm_le;
  r.cm_c4 = f.cm_c4;
}

}  // namespace

solve_result solve(const prepared_airfoil& pa, const solve_case& c, const onset_model& onset,
                   const solve_control& control) {
  if (!pa.ready()) {
    solve_result r;
    r.status = solve_status::bad_input;
    r.message = "prepared airfoil is not usable";
    r.converged = false;
    return r;
  }
  const prepared_airfoil::impl& p = *pa.p_;
  const grid_parts* parts = p.grid && same_domain(p.grid->d, c.grid_domain) ? p.grid.get() : nullptr;
  solve_result r = solve_on_grid(p.shape, p.g, *p.sys, c, onset, control, parts);
  const bool held = !onset.constant_vorticity() && r.datum_used != datum_kind::inflow_edge;
  if (!(c.extrapolate_grid && held && !c.viscous && r.status == solve_status::ok &&
        c.grid_domain.grid >= min_extrapolated_grid))
    return r;
  solve_case cc = c;
  cc.grid_domain = companion_domain(c.grid_domain);
  cc.want_field = false;
  const grid_parts* cparts =
      p.companion && same_domain(p.companion->d, cc.grid_domain) ? p.companion.get() : nullptr;
  const solve_result rc = solve_on_grid(p.shape, p.g, *p.sys, cc, onset, {nullptr, control.cancel}, cparts);
  if (rc.status == solve_status::canceled) return canceled_result();
  if (rc.status != solve_status::ok) return r;  // the solve on the case's grid alone
  extrapolate_surface(p.g, c.alpha_deg * pi / 180.0,
                      double(c.grid_domain.grid - 1) / double(cc.grid_domain.grid - 1), rc, r);
  if (!std::isfinite(r.cl)) {
    r = solve_result{};
    r.status = solve_status::singular;
    r.message = "non-finite result (numerically singular case)";
    r.converged = false;
  }
  return r;
}

}  // namespace shearfoil::solver
