// Boundary-layer stage: the integral boundary-layer march on each side of the
// airfoil (laminar two-equation method, e^N transition, Head's turbulent
// entrainment method) and the Squire-Young drag. The model and its references
// are stated in boundary_layer.hpp.
//
// Discretisation: the integral equations are written in logarithmic form,
//   momentum      d ln(theta) + (H + 2) d ln(Ue) = Cf/(2 theta) ds
//   laminar shape d ln(H*)    - (H - 1) d ln(Ue) = (2CD/H* - Cf/2)/theta ds
//   entrainment   d ln(Ue theta H1)              = F(H1)/(theta H1) ds
// and each step between stations is the trapezoidal rule, solved by Newton's
// method on the two unknowns (ln theta and H; or ln theta and ln Ue in the
// laminar inverse mode). A step that does not converge is split in halves
// (edge speed linear in s) up to 10 times before the march gives up.
#include "shearfoil/solver/boundary_layer.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <sstream>

namespace shearfoil::solver {

namespace {

constexpr double laminar_h_max = 3.8;    // direct laminar march limit (XFOIL's HLMAX)
constexpr double turbulent_h_sep = 2.4;  // Head's separation criterion
constexpr double turbulent_h_start = 1.4;

std::string fixed(double v) {
  std::ostringstream os;
  os.setf(std::ios::fixed);
  os.precision(v != 0.0 && std::abs(v) < 0.01 ? 5 : 3);
  os << v;
  return os.str();
}

// Head's shape factor H1 = (delta - delta*)/theta as a function of H
// (Cebeci & Bradshaw's fit) and the entrainment function F(H1).
// The two branches differ by 0.02 at H = 1.6; they are blended linearly over
// 1.55 < H < 1.65 so that Newton's method sees a continuous function.
double head_h1(double h) {
  // x^p as exp(p ln x): the same value to rounding, and several times
  // cheaper than std::pow (the march spends most of its time here).
  const auto low = [](double x) { return 3.3 + 0.8234 * std::exp(-1.287 * std::log(x - 1.1)); };
  const auto high = [](double x) { return 3.3 + 1.5501 * std::exp(-3.064 * std::log(x - 0.6778)); };
  if (h <= 1.55) return low(h);
  if (h >= 1.65) return high(h);
  const double w = (h - 1.55) / 0.1;
  return (1.0 - w) * low(h) + w * high(h);
}
double head_entrainment(double h1) { return 0.0306 * std::exp(-0.6169 * std::log(h1 - 3.0)); }
// Ludwieg-Tillmann skin friction on the local edge speed.
double ludwieg_tillmann_cf(double h, double rt) {
  constexpr double ln10 = 2.302585092994046;
  return 0.246 * std::exp(-0.678 * ln10 * h - 0.268 * std::log(std::max(rt, 1.0)));
}

enum class regime { laminar, turbulent };

struct station {
  double s = 0, ue = 0, theta = 0, h = 0, n = 0;
};

// Terms of the right-hand sides at one station: Cf/(2 theta) and the shape (or
// entrainment) source, both per unit arc length.
struct rates {
  double mom = 0, shape = 0;
};

rates local_rates(regime r, double theta, double h, double ue, double re) {
  const double rt = re * ue * theta;
  rates out;
  if (r == regime::laminar) {
    const double f = laminar_cf_ret(h), g = laminar_dissipation_ret(h);
    out.mom = 0.5 * f / (rt * theta);
    out.shape = (g - 0.5 * f) / (rt * theta);
  } else {
    const double h1 = head_h1(h);
    out.mom = 0.5 * ludwieg_tillmann_cf(h, rt) / theta;
    out.shape = head_entrainment(h1) / (theta * h1);
  }
  return out;
}

// What a step's residuals need of its start station, which stays fixed
// through the step's Newton iterations: its rates and its shape function
// (laminar H*, turbulent Ue theta H1).
struct step_start {
  rates r;
  double shape = 0.0;
};
step_start start_terms(regime r, const station& a, double re) {
  return {local_rates(r, a.theta, a.h, a.ue, re),
          r == regime::laminar ? laminar_hstar(a.h) : a.ue * a.theta * head_h1(a.h)};
}

// The two residuals of a step from a to b (b.theta, b.h, b.ue are the trial).
std::array<double, 2> residuals(regime r, const station& a, const step_start& sa, const station& b, double re) {
  const double ds = b.s - a.s, hm = 0.5 * (a.h + b.h), dlu = std::log(b.ue / a.ue);
  const rates& ra = sa.r;
  const rates rb = local_rates(r, b.theta, b.h, b.ue, re);
  std::array<double, 2> res{};
  res[0] = std::log(b.theta / a.theta) + (hm + 2.0) * dlu - 0.5 * ds * (ra.mom + rb.mom);
  if (r == regime::laminar)
    res[1] = std::log(laminar_hstar(b.h) / sa.shape) - (hm - 1.0) * dlu - 0.5 * ds * (ra.shape + rb.shape);
  else
    res[1] = std::log(b.ue * b.theta * head_h1(b.h) / sa.shape) - 0.5 * ds * (ra.shape + rb.shape);
  return res;
}

// One Newton solve of a step. inverse: H is given (b.h) and Ue is found.
bool newton_step(regime r, const station& a, station& b, double re, bool inverse) {
  const double h_lo = r == regime::laminar ? 1.02 : 1.12, h_hi = r == regime::laminar ? 20.0 : 8.0;
  std::array<double, 2> y{std::log(b.theta), inverse ? std::log(b.ue) : b.h};
  const step_start sa = start_terms(r, a, re);
  auto apply = [&](const std::array<double, 2>& v, station& t) {
    t.theta = std::exp(v[0]);
    if (inverse)
      t.ue = std::exp(v[1]);
    else
      t.h = v[1];
  };
  for (int it = 0; it < 40; ++it) {
    station t = b;
    apply(y, t);
    const std::array<double, 2> f = residuals(r, a, sa, t, re);
    if (!std::isfinite(f[0]) || !std::isfinite(f[1])) return false;
    if (std::abs(f[0]) < 1e-11 && std::abs(f[1]) < 1e-11) {
      b = t;
      return true;
    }
    double jac[2][2];
    for (int k = 0; k < 2; ++k) {
      std::array<double, 2> yk = y;
      const double e = 1e-7 * std::max(1.0, std::abs(y[k]));
      yk[k] += e;
      station tk = b;
      apply(yk, tk);
      const std::array<double, 2> fk = residuals(r, a, sa, tk, re);
      jac[0][k] = (fk[0] - f[0]) / e;
      jac[1][k] = (fk[1] - f[1]) / e;
    }
    const double det = jac[0][0] * jac[1][1] - jac[0][1] * jac[1][0];
    if (!std::isfinite(det) || std::abs(det) < 1e-300) return false;
    double d0 = -(f[0] * jac[1][1] - f[1] * jac[0][1]) / det;
    double d1 = -(jac[0][0] * f[1] - jac[1][0] * f[0]) / det;
    // Limit the update: a factor 1.6 in theta, 0.5 in H (or 1.3 in Ue).
    const double lim1 = inverse ? 0.25 : 0.5;
    const double scale = std::min({1.0, 0.5 / std::max(std::abs(d0), 1e-300), lim1 / std::max(std::abs(d1), 1e-300)});
    y[0] += scale * d0;
    y[1] += scale * d1;
    if (!inverse) y[1] = std::clamp(y[1], h_lo, h_hi);
  }
  return false;
}

bool step_once(regime r, const station& a, station& b, double re, bool inverse, int depth);

// A step from a to (s, ue). Near the stagnation point, where the integrands
// vary like 1/s, a direct step is split into geometric sub-steps of ratio at
// most 1.2 in s (edge speed linear in s), so that the trapezoidal rule stays
// accurate; a sub-step whose Newton solve fails is split in halves.
bool step(regime r, const station& a, station& b, double re, bool inverse) {
  constexpr double max_ratio = 1.2;
  const double ratio = b.s / a.s;
  if (inverse || !(ratio > max_ratio)) return step_once(r, a, b, re, inverse, 0);
  const int parts = static_cast<int>(std::ceil(std::log(ratio) / std::log(max_ratio)));
  station from = a;
  for (int p = 1; p <= parts; ++p) {
    station to = b;
    if (p < parts) {
      to.s = a.s * std::pow(ratio, double(p) / parts);
      to.ue = a.ue + (b.ue - a.ue) * (to.s - a.s) / (b.s - a.s);
    }
    to.theta = from.theta;
    to.h = from.h;
    if (!step_once(r, from, to, re, false, 0)) return false;
    from = to;
  }
  b = from;
  return true;
}

// One step, split in halves when Newton fails.
bool step_once(regime r, const station& a, station& b, double re, bool inverse, int depth) {
  station trial = b;
  if (trial.theta <= 0) trial.theta = a.theta;
  if (!inverse && trial.h <= 0) trial.h = a.h;
  if (newton_step(r, a, trial, re, inverse)) {
    b = trial;
    return true;
  }
  if (depth >= 10) return false;
  station mid;
  mid.s = 0.5 * (a.s + b.s);
  mid.ue = 0.5 * (a.ue + b.ue);
  mid.theta = a.theta;
  mid.h = inverse ? 0.5 * (a.h + b.h) : a.h;
  if (!step_once(r, a, mid, re, inverse, depth + 1)) return false;
  station end = b;
  end.theta = mid.theta;
  if (!inverse) end.h = mid.h;
  if (!step_once(r, mid, end, re, inverse, depth + 1)) return false;
  b = end;
  return true;
}

// Falkner-Skan similarity start (Ue = k s^m, 0 <= m <= 1): theta = c
// sqrt(nu s / Ue) and H constant, which the two integral equations allow when
//   c^2 = f/((1 - m) + 2 (H + 2) m) = (f/2 - g)/((H - 1) m),
// f = Cf Re_theta, g = (2CD/H*) Re_theta (m = 0: g = f/2, the flat plate; m = 1:
// the stagnation point). Returns H and c^2.
std::pair<double, double> similarity_start(double m) {
  m = std::clamp(m, 0.0, 1.0);
  auto fn = [m](double h) {
    const double f = laminar_cf_ret(h), g = laminar_dissipation_ret(h);
    return (0.5 * f - g) * ((1.0 - m) + 2.0 * (h + 2.0) * m) - f * (h - 1.0) * m;
  };
  double lo = 2.0, hi = 3.2;
  for (int it = 0; it < 100; ++it) {
    const double mid = 0.5 * (lo + hi);
    if ((fn(mid) < 0.0) == (fn(lo) < 0.0))
      lo = mid;
    else
      hi = mid;
  }
  const double h = 0.5 * (lo + hi);
  return {h, laminar_cf_ret(h) / ((1.0 - m) + 2.0 * (h + 2.0) * m)};
}

double interp(double s0, double v0, double s1, double v1, double s) {
  return s1 == s0 ? v1 : v0 + (v1 - v0) * (s - s0) / (s1 - s0);
}

}  // namespace

double laminar_hstar(double h) {
  if (h < 4.35) {
    const double t = h - 4.35;
    return 0.0111 * t * t / (h + 1.0) - 0.0278 * t * t * t / (h + 1.0) + 1.528 - 0.0002 * (t * h) * (t * h);
  }
  return 0.015 * (h - 4.35) * (h - 4.35) / h + 1.528;
}

double laminar_cf_ret(double h) {
  if (h < 5.5) {
    const double t = 5.5 - h;
    return 0.0727 * t * t * t / (h + 1.0) - 0.07;
  }
  const double t = 1.0 - 1.0 / (h - 4.5);
  return 0.015 * t * t - 0.07;
}

double laminar_dissipation_ret(double h) {
  if (h < 4.0) {
    const double t = 4.0 - h;  // t^5.5 = t^5 sqrt(t)
    const double t2 = t * t;
    return 0.00205 * t2 * t2 * t * std::sqrt(t) + 0.207;
  }
  const double b = h - 4.0;
  return -0.0016 * b * b / (1.0 + 0.02 * b * b) + 0.207;
}

double amplification_rate(double h, double theta, double rt) {
  h = std::max(h, 1.05);
  const double hmi = 1.0 / (h - 1.0);
  const double log_crit = 2.492 * std::pow(hmi, 0.43) + 0.7 * (std::tanh(14.0 * hmi - 9.24) + 1.0);
  constexpr double ramp = 0.08;
  if (!(rt > 0.0)) return 0.0;
  const double gr = std::log10(rt);
  if (gr < log_crit - ramp) return 0.0;
  const double rn = (gr - (log_crit - ramp)) / (2.0 * ramp);
  const double rfac = rn >= 1.0 ? 1.0 : 3.0 * rn * rn - 2.0 * rn * rn * rn;
  const double arg = 3.87 * hmi - 2.52;
  const double dadr = 0.028 * (h - 1.0) - 0.0345 * std::exp(-arg * arg);
  const double af = -0.05 + 2.7 * hmi - 5.5 * hmi * hmi + 3.0 * hmi * hmi * hmi;
  return std::max(0.0, af * dadr / theta * rfac);
}

boundary_layer_side march_boundary_layer(const boundary_layer_input& in, double re, double ncrit) {
  boundary_layer_side out;
  const std::size_t m = in.s.size();
  auto fail = [&](std::string why) {
    out.ok = false;
    out.message = std::move(why);
    return out;
  };
  if (m < 2 || in.ue.size() != m || in.x.size() != m) return fail("boundary layer: fewer than two stations");
  if (!(re > 0.0) || !std::isfinite(re)) return fail("boundary layer: Reynolds number must be > 0");
  for (std::size_t k = 0; k < m; ++k) {
    if (!(in.ue[k] > 0.0) || !std::isfinite(in.ue[k]))
      return fail("boundary layer: edge speed reverses at x/c = " + fixed(in.x[k]));
    if (!(in.s[k] > (k ? in.s[k - 1] : 0.0))) return fail("boundary layer: arc length must increase");
  }
  const auto cos_at = [&](std::size_t k) { return in.drag_cos.empty() ? 1.0 : in.drag_cos[k]; };

  auto record = [&](const station& st, double x, double ue_inv, regime r, bool separated) {
    out.s.push_back(st.s);
    out.x.push_back(x);
    out.ue.push_back(st.ue);
    out.ue_inviscid.push_back(ue_inv);
    out.theta.push_back(st.theta);
    out.h.push_back(st.h);
    out.dstar.push_back(st.h * st.theta);
    const double rt = re * st.ue * st.theta;
    const double cf_local = r == regime::laminar ? laminar_cf_ret(st.h) / rt : ludwieg_tillmann_cf(st.h, rt);
    out.cf.push_back(cf_local * st.ue * st.ue);
    out.n.push_back(st.n);
    out.state.push_back(r == regime::laminar ? (separated ? layer_state::laminar_separated : layer_state::laminar)
                                             : (separated ? layer_state::turbulent_separated : layer_state::turbulent));
  };

  // First station: the similarity solution for the local exponent m of
  // Ue ~ s^m between the first two stations (m = 1 at a stagnation point).
  const double m0 = std::log(in.ue[1] / in.ue[0]) / std::log(in.s[1] / in.s[0]);
  const auto [h0, c0] = similarity_start(std::isfinite(m0) ? m0 : 1.0);
  station cur;
  cur.s = in.s[0];
  cur.ue = in.ue[0];
  cur.h = h0;
  cur.theta = std::sqrt(c0 * in.s[0] / (re * in.ue[0]));
  cur.n = 0.0;
  regime r = regime::laminar;
  bool lam_sep = false, turb_sep = false;
  if (in.trip_s && *in.trip_s <= in.s[0]) {
    r = regime::turbulent;
    cur.h = turbulent_h_start;
    out.transition_s = in.s[0];
    out.transition_x = in.x[0];
    out.transition_forced = true;
  }
  record(cur, in.x[0], in.ue[0], r, false);

  auto amp = [&](const station& st) { return amplification_rate(st.h, st.theta, re * st.ue * st.theta); };

  // A laminar step (direct, or inverse once separated) from a to b.
  auto laminar_step = [&](const station& a, station& b) -> bool {
    if (!lam_sep) {
      station d = b;
      d.theta = a.theta;
      d.h = a.h;
      if (step(regime::laminar, a, d, re, false) && d.h <= laminar_h_max) {
        b = d;
        return true;
      }
      lam_sep = true;  // the caller records where
    }
    station v = b;
    v.theta = a.theta;
    v.h = std::max(a.h + 0.03 * (b.s - a.s) / a.theta, laminar_h_max);
    v.ue = a.ue;
    if (!step(regime::laminar, a, v, re, true)) return false;
    b = v;
    return true;
  };

  // A turbulent step from a to b: direct while H stays below the separation
  // value; beyond it (where Head's H1(H) flattens and the direct march turns
  // singular) inverse with H prescribed, as XFOIL's initial march does:
  // max(H_a - 0.15 ds/theta_a, 2.4), so a layer that starts with the high H
  // of a transitional bubble reattaches over a few momentum thicknesses and
  // an attached layer that separates is held at H = 2.4; the edge speed the
  // inverse step implies is used.
  bool turb_inverse = false;
  bool reattaching = false;  // from transition until the first direct step
  auto turbulent_step = [&](const station& a, station& b) -> bool {
    station d = b;
    d.theta = a.theta;
    d.h = std::min(a.h, turbulent_h_sep);
    if (step(regime::turbulent, a, d, re, false) && d.h <= turbulent_h_sep) {
      b = d;
      turb_inverse = false;
      reattaching = false;
      return true;
    }
    turb_inverse = true;
    station v = b;
    v.theta = a.theta;
    v.h = std::max(a.h - 0.15 * (b.s - a.s) / a.theta, turbulent_h_sep);
    v.ue = a.ue;
    if (!step(regime::turbulent, a, v, re, true)) return false;
    b = v;
    return true;
  };

  for (std::size_t k = 1; k < m; ++k) {
    station nxt;
    nxt.s = in.s[k];
    nxt.ue = in.ue[k];
    if (r == regime::laminar) {
      const bool was_sep = lam_sep;
      station lam = nxt;
      if (!laminar_step(cur, lam)) return fail("boundary layer: laminar march failed at x/c = " + fixed(in.x[k]));
      if (lam_sep && !was_sep) out.laminar_separation_x = interp(in.s[k - 1], in.x[k - 1], in.s[k], in.x[k], lam.s);
      lam.n = cur.n + 0.5 * (amp(cur) + amp(lam)) * (lam.s - cur.s);
      // Transition inside this step: natural (N reaches ncrit) or forced.
      double st = -1.0;
      bool forced = false;
      if (lam.n >= ncrit) st = interp(cur.n, cur.s, lam.n, lam.s, ncrit);
      if (in.trip_s && *in.trip_s <= lam.s && (st < 0.0 || *in.trip_s < st)) {
        st = std::max(*in.trip_s, cur.s);
        forced = true;
      }
      if (st < 0.0) {
        record(lam, in.x[k], in.ue[k], regime::laminar, lam_sep);
        cur = lam;
        continue;
      }
      // Laminar to st, turbulent from st to this station.
      station t = cur;
      if (st > cur.s) {
        t.s = st;
        t.ue = interp(cur.s, cur.ue, lam.s, lam.ue, st);
        if (!laminar_step(cur, t)) return fail("boundary layer: laminar march failed at x/c = " + fixed(in.x[k]));
        t.n = forced ? cur.n + 0.5 * (amp(cur) + amp(t)) * (t.s - cur.s) : ncrit;
      }
      out.transition_s = st;
      out.transition_x = interp(in.s[k - 1], in.x[k - 1], in.s[k], in.x[k], st);
      out.transition_forced = forced;
      r = regime::turbulent;
      // The turbulent layer starts with the laminar theta and displacement
      // thickness (H continuous; at least 1.4), so the mass defect carries
      // no jump into the displacement coupling.
      t.h = std::max(t.h, turbulent_h_start);
      reattaching = t.h > turbulent_h_sep;
      // After a laminar separation (inverse mode, the bubble's plateau) the
      // turbulent layer starts on the inviscid edge speed (reattachment).
      if (lam_sep) t.ue = interp(in.s[k - 1], in.ue[k - 1], in.s[k], in.ue[k], st);
      if (nxt.s > t.s) {
        if (!turbulent_step(t, nxt))
          return fail("boundary layer: turbulent march failed at x/c = " + fixed(in.x[k]));
      } else {
        nxt = t;
        nxt.s = in.s[k];
      }
      nxt.n = t.n;
      cur = nxt;
    } else {
      if (!turbulent_step(cur, nxt))
        return fail("boundary layer: turbulent march failed at x/c = " + fixed(in.x[k]));
      nxt.n = cur.n;
      if (!turb_sep && turb_inverse && !reattaching) {
        turb_sep = true;
        out.separation_x = in.x[k - 1] + (in.x[k] - in.x[k - 1]) *
                                             std::clamp((turbulent_h_sep - cur.h) / std::max(1e-12, nxt.h - cur.h), 0.0, 1.0);
      }
      cur = nxt;
    }
    record(cur, in.x[k], in.ue[k], r, r == regime::turbulent ? turb_inverse : lam_sep);
  }
  if (r == regime::laminar && lam_sep && !out.separation_x) out.separation_x = out.laminar_separation_x;

  // Drag: Squire-Young at the last station, friction by the trapezoidal rule.
  const double ue_te = out.ue.back(), th = out.theta.back(), h_te = out.h.back();
  out.cd = 2.0 * th * std::pow(ue_te, 0.5 * (h_te + 5.0));
  for (std::size_t k = 1; k < out.s.size(); ++k)
    out.cd_friction += 0.5 * (out.cf[k - 1] * cos_at(k - 1) + out.cf[k] * cos_at(k)) * (out.s[k] - out.s[k - 1]);
  // The first station's stretch from the stagnation point (Cf ~ s^0 there,
  // cf * ue^2 ~ s^(3/2)... small): the trapezoid from s = 0 with Cf = 0.
  out.cd_friction += 0.5 * out.cf.front() * cos_at(0) * out.s.front();
  bool finite = std::isfinite(out.cd) && std::isfinite(out.cd_friction);
  for (double v : out.theta) finite = finite && std::isfinite(v);
  if (!finite) return fail("boundary layer: non-finite result");
  return out;
}

viscous_solution analyze_boundary_layers(const panel_geometry& g, const Eigen::VectorXd& vs, double u_ref,
                                         double alpha, const viscous_options& o) {
  viscous_solution out;
  const int n = g.size();
  int best = -1;
  for (int i = 0; i + 1 < n; ++i)
    if (vs[i] < 0.0 && vs[i + 1] >= 0.0 && (best < 0 || g.control[i].x < g.control[best].x)) best = i;
  if (best < 0 || !(u_ref > 0.0)) {
    out.ok = false;
    out.message = "boundary layer: no stagnation point on the contour";
    return out;
  }
  std::vector<double> sn(n + 1, 0.0), sc(n);
  for (int j = 0; j < n; ++j) {
    sn[j + 1] = sn[j] + g.length[j];
    sc[j] = sn[j] + g.cp_offset[j];
  }
  const double s_st = sc[best] + vs[best] / (vs[best] - vs[best + 1]) * (sc[best + 1] - sc[best]);
  out.stagnation_panel = best;
  out.stagnation_s = s_st;
  const double ca = std::cos(alpha), sa = std::sin(alpha);

  // One side: panels j in order from the stagnation point, sign +1 (upper) or
  // -1 (lower); on_own(j) says whether panel j lies on the side's own surface.
  auto side = [&](bool upper) {
    boundary_layer_input in;
    const double sign = upper ? 1.0 : -1.0;
    std::vector<int> panels;
    if (upper)
      for (int j = best + 1; j < n; ++j) panels.push_back(j);
    else
      for (int j = best; j >= 0; --j) panels.push_back(j);
    for (int j : panels) {
      in.s.push_back(upper ? sc[j] - s_st : s_st - sc[j]);
      in.ue.push_back(sign * vs[j] / u_ref);
      in.x.push_back(g.control[j].x);
      in.drag_cos.push_back(sign * (g.cos_t[j] * ca + g.sin_t[j] * sa));
    }
    // The trailing edge node, with the last control point's speed.
    in.s.push_back(upper ? sn[n] - s_st : s_st);
    in.ue.push_back(in.ue.back());
    in.x.push_back(g.nodes[upper ? n : 0].x);
    in.drag_cos.push_back(in.drag_cos.back());
    // A trip at x/c = xtr on the side's own surface acts only when it lies
    // downstream of the stagnation point (as in XFOIL: a trip at x/c = 0 on
    // the pressure side, whose stagnation point is behind the leading edge,
    // is never reached).
    const std::optional<double> xtr = upper ? o.xtr_upper : o.xtr_lower;
    if (xtr) {
      std::optional<double> s_trip;  // contour arc length of the trip point
      if (upper) {
        for (int k = g.lower; k < n && !s_trip; ++k)
          if (g.nodes[k + 1].x >= *xtr)
            s_trip = sn[k] + g.length[k] * std::clamp((*xtr - g.nodes[k].x) / (g.nodes[k + 1].x - g.nodes[k].x), 0.0, 1.0);
      } else {
        for (int k = g.lower; k > 0 && !s_trip; --k)
          if (g.nodes[k - 1].x >= *xtr)
            s_trip = sn[k] - g.length[k - 1] *
                                 std::clamp((*xtr - g.nodes[k].x) / (g.nodes[k - 1].x - g.nodes[k].x), 0.0, 1.0);
      }
      if (s_trip && upper && *s_trip > s_st) in.trip_s = std::max(*s_trip - s_st, 0.0);
      if (s_trip && !upper && *s_trip < s_st) in.trip_s = std::max(s_st - *s_trip, 0.0);
    }
    return march_boundary_layer(in, o.reynolds, o.ncrit);
  };
  out.upper = side(true);
  out.lower = side(false);
  out.ok = out.upper.ok && out.lower.ok;
  if (!out.ok) {
    out.message = !out.upper.ok ? "upper surface: " + out.upper.message : "lower surface: " + out.lower.message;
    return out;
  }
  out.cd = out.upper.cd + out.lower.cd;
  out.cd_friction = out.upper.cd_friction + out.lower.cd_friction;
  out.cd_pressure = out.cd - out.cd_friction;
  std::string msg;
  for (const auto* sd : {&out.upper, &out.lower}) {
    if (sd->separation_x && *sd->separation_x < trailing_edge_separation_x) {
      out.separated = true;
      if (!msg.empty()) msg += "; ";
      msg += std::string(sd == &out.upper ? "upper" : "lower") + " surface separates at x/c = " +
             fixed(*sd->separation_x) + (sd->transition_x ? "" : " (laminar, no transition)");
    }
  }
  if (out.separated) out.message = msg + ": stalled, the drag is not reliable";
  return out;
}

namespace {

// Transpiration velocity d(Ue delta*)/ds on every panel (units of U_ref), in
// conservative form: the mass defect m = Ue delta* is taken piecewise linear
// in contour arc length through the stations (zero at the stagnation point, the
// trailing-edge values at the two ends) and q_j l_j is its change across panel
// j in the flow direction, so that the panels' total outflow is exactly the
// mass defect leaving at the trailing edge. Panels within transpiration_te_gap
// of the trailing edge get none: there the mass defect passes into the wake,
// which is not modelled, and the two trailing-edge panels' sources, close
// together, make the direct iteration oscillate without converging.
constexpr double transpiration_te_gap = 0.02;  // chords
Eigen::VectorXd transpiration(const panel_geometry& g, const viscous_solution& v) {
  const int n = g.size();
  std::vector<double> sn(n + 1, 0.0);
  for (int j = 0; j < n; ++j) sn[j + 1] = sn[j] + g.length[j];
  // (contour arc length, m) from node 0 to node n through the stagnation point.
  std::vector<std::pair<double, double>> pts;
  const boundary_layer_side& lo = v.lower;
  const boundary_layer_side& up = v.upper;
  for (std::size_t k = lo.s.size(); k-- > 0;) pts.push_back({v.stagnation_s - lo.s[k], lo.ue[k] * lo.dstar[k]});
  pts.push_back({v.stagnation_s, 0.0});
  for (std::size_t k = 0; k < up.s.size(); ++k) pts.push_back({v.stagnation_s + up.s[k], up.ue[k] * up.dstar[k]});
  auto m_at = [&](double s) {
    auto it = std::lower_bound(pts.begin(), pts.end(), s, [](const auto& p, double x) { return p.first < x; });
    if (it == pts.begin()) return it->second;
    if (it == pts.end()) return pts.back().second;
    const auto& b = *it;
    const auto& a = *(it - 1);
    return interp(a.first, a.second, b.first, b.second, s);
  };
  Eigen::VectorXd q(n);
  for (int j = 0; j < n; ++j) {
    const double m0 = m_at(sn[j]), m1 = m_at(sn[j + 1]);
    double flux;
    if (sn[j + 1] <= v.stagnation_s)
      flux = m0 - m1;  // lower side: the flow runs toward node 0
    else if (sn[j] >= v.stagnation_s)
      flux = m1 - m0;
    else
      flux = m0 + m1;  // the panel holding the stagnation point
    q[j] = flux / g.length[j];
    if (0.5 * (g.nodes[j].x + g.nodes[j + 1].x) > 1.0 - transpiration_te_gap) q[j] = 0.0;
  }
  return q;
}

}  // namespace

viscous_solution solve_viscous(const panel_system& sys, const std::vector<vec2>& v0, const std::vector<vec2>& extra,
                               double u_ref, double alpha, const viscous_options& o, Eigen::VectorXd& vs) {
  const panel_geometry& g = sys.geometry();
  viscous_solution first = analyze_boundary_layers(g, vs, u_ref, alpha, o);
  first.coupling = viscous_coupling::none;
  if (o.coupling == viscous_coupling::none || !first.ok) return first;
  const int n = g.size();
  constexpr int max_passes = 80;
  // An interaction still changing the surface speed by more than 1e-3 after
  // 40 passes is oscillating (a transition point hopping between stations),
  // not converging: stop there rather than spend 40 more passes.
  constexpr int check_pass = 40;
  constexpr double hopeless = 1e-3;
  constexpr double tolerance = 1e-5;
  double relax = 0.5, last_change = 1e300;
  Eigen::VectorXd q = Eigen::VectorXd::Zero(n), vs_now = vs;
  viscous_solution cur = first;
  const Eigen::VectorXd sigma0 = sys.solve_sources(v0);
  for (int pass = 1; pass <= max_passes; ++pass) {
    q += relax * (transpiration(g, cur) - q);
    const Eigen::VectorXd sigma = sigma0 + sys.solve_transpiration_sources(q * u_ref);
    const Eigen::VectorXd gamma = sys.solve_vortices(v0, sigma, extra);
    const Eigen::VectorXd vs_next = sys.surface_speed(v0, sigma, gamma, extra);
    const double change = (vs_next - vs_now).cwiseAbs().maxCoeff() / u_ref;
    vs_now = vs_next;
    // Adaptive under-relaxation: a pass that does not reduce the change (a
    // transition point hopping between stations) reduces the step.
    if (change > last_change) relax = std::max(0.05, 0.7 * relax);
    last_change = change;
    viscous_solution next = analyze_boundary_layers(g, vs_now, u_ref, alpha, o);
    if (!next.ok || !std::isfinite(change)) {
      first.coupling_message = "displacement coupling failed at pass " + std::to_string(pass) + ": " +
                               (next.ok ? std::string("non-finite surface speed") : next.message);
      return first;
    }
    cur = std::move(next);
    cur.coupling_iterations = pass;
    if (pass == check_pass && change > hopeless) break;
    if (change < tolerance) {
      cur.coupling = viscous_coupling::displacement;
      vs = vs_now;
      return cur;
    }
  }
  first.coupling_message = "displacement coupling did not converge (surface speed still changing by " +
                           fixed(last_change) + " U_ref after " + std::to_string(cur.coupling_iterations) + " passes)";
  return first;
}

}  // namespace shearfoil::solver
