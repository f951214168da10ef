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

#include "anderson_mixer.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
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
  // A direct turbulent step with step-size control on H: just after
  // transition the layer relaxes from the laminar H (about 3) to the
  // turbulent one (about 1.5) over a few tens of momentum thicknesses, a
  // stiff transient that one trapezoidal step across a whole station
  // interval gets wrong by an amount that depends on where x_tr falls
  // between stations (the 160-panel outlier in docs/validation.md). A step
  // whose H changes by more than turbulent_dh_max is split in halves (edge
  // speed linear in s), up to 2^8 parts.
  constexpr double turbulent_dh_max = 0.05;
  std::function<bool(const station&, station&, int)> turbulent_direct = [&](const station& a, station& b,
                                                                             int depth) -> bool {
    station d = b;
    if (!step(regime::turbulent, a, d, re, false)) return false;
    if (depth >= 8 || std::abs(d.h - a.h) <= turbulent_dh_max) {
      b = d;
      return true;
    }
    station mid;
    mid.s = 0.5 * (a.s + b.s);
    mid.ue = 0.5 * (a.ue + b.ue);
    mid.theta = a.theta;
    mid.h = 0.5 * (a.h + d.h);
    station end = b;
    if (!turbulent_direct(a, mid, depth + 1)) {
      b = d;
      return true;
    }
    end.theta = mid.theta;
    end.h = d.h;
    if (!turbulent_direct(mid, end, depth + 1)) {
      b = d;
      return true;
    }
    b = end;
    return true;
  };
  auto turbulent_step = [&](const station& a, station& b) -> bool {
    station d = b;
    d.theta = a.theta;
    d.h = std::min(a.h, turbulent_h_sep);
    if (turbulent_direct(a, d, 0) && d.h <= turbulent_h_sep) {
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
// mass defect leaving at the trailing edge, where the wake takes it over.
// Panels within te_gap (chords) of the trailing edge get none (the coupling
// without a wake, whose direct iteration oscillates at the two close
// trailing-edge panels otherwise); 0 with the wake.
Eigen::VectorXd transpiration(const panel_geometry& g, const viscous_solution& v, double te_gap) {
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
    if (te_gap > 0.0 && 0.5 * (g.nodes[j].x + g.nodes[j + 1].x) > 1.0 - te_gap) q[j] = 0.0;
  }
  return q;
}

// Velocity at p of a uniform source sheet of unit strength (outflow per unit
// length) on the segment a-b: (1/2pi) int grad ln r ds.
vec2 segment_source_velocity(vec2 a, vec2 b, vec2 p) {
  const double dx = b.x - a.x, dy = b.y - a.y, l = std::hypot(dx, dy);
  const double c = dx / l, s = dy / l;
  const double xl = c * (p.x - a.x) + s * (p.y - a.y), zl = -s * (p.x - a.x) + c * (p.y - a.y);
  const double r0 = xl * xl + zl * zl, r1 = (xl - l) * (xl - l) + zl * zl;
  const double u = 0.5 * std::log(r0 / r1), w = std::atan2(zl * l, r0 - xl * l);
  constexpr double inv2pi = 0.5 / 3.14159265358979323846;
  return {inv2pi * (u * c - w * s), inv2pi * (u * s + w * c)};
}

// The wake: a straight line of source panels from the trailing edge along the
// onset direction there, one chord long, its first panel as long as the mean of
// the two trailing-edge panels and the others growing geometrically. Its
// stations are the panel mid-points (station 0 is the trailing edge). The
// influence matrices are of unit sources: body panels (unknowns sigma/2pi,
// gamma/2pi as panel_velocity takes them) on the wake stations, and wake
// panels on the body control points and on the wake stations themselves.
struct wake_model {
  std::vector<vec2> nodes, mid;
  std::vector<double> s_mid, s_node;  // arc length from the trailing edge
  vec2 dir{1.0, 0.0};
  Eigen::MatrixXd body_su, body_sv;      // (wake station, body panel)
  Eigen::MatrixXd on_body_u, on_body_v;  // (body control point, wake panel)
  Eigen::MatrixXd self_t;                // tangential, (wake station, wake panel)
  std::vector<vec2> onset;               // onset velocity at the wake stations
};

constexpr double wake_length = 1.0;  // chords

wake_model make_wake(const panel_geometry& g, const std::vector<vec2>& v0,
                     const std::function<vec2(vec2)>& onset_velocity) {
  wake_model w;
  const int n = g.size();
  const vec2 te = g.nodes[0];
  vec2 d = onset_velocity ? onset_velocity(te) : vec2{0.5 * (v0[0].x + v0[n - 1].x), 0.5 * (v0[0].y + v0[n - 1].y)};
  const double dl = std::hypot(d.x, d.y);
  w.dir = dl > 0.0 ? vec2{d.x / dl, d.y / dl} : vec2{1.0, 0.0};
  const double l0 = 0.5 * (g.length[0] + g.length[n - 1]);
  const int m = std::clamp(n / 5, 24, 60);
  // Growth ratio r with l0 (r^m - 1)/(r - 1) = wake_length.
  double lo = 1.0 + 1e-9, hi = 2.0;
  for (int it = 0; it < 100; ++it) {
    const double r = 0.5 * (lo + hi);
    ((l0 * (std::pow(r, m) - 1.0) / (r - 1.0) > wake_length) ? hi : lo) = r;
  }
  const double r = 0.5 * (lo + hi);
  w.nodes.push_back(te);
  w.s_node.push_back(0.0);
  double sl = 0.0, len = l0;
  for (int k = 0; k < m; ++k) {
    w.mid.push_back({te.x + (sl + 0.5 * len) * w.dir.x, te.y + (sl + 0.5 * len) * w.dir.y});
    w.s_mid.push_back(sl + 0.5 * len);
    sl += len;
    w.nodes.push_back({te.x + sl * w.dir.x, te.y + sl * w.dir.y});
    w.s_node.push_back(sl);
    len *= r;
  }
  const field_influence f = point_influence(g, w.mid);
  w.body_su = f.Su;
  w.body_sv = f.Sv;
  w.on_body_u.resize(n, m);
  w.on_body_v.resize(n, m);
  for (int k = 0; k < m; ++k)
    for (int i = 0; i < n; ++i) {
      const vec2 v = segment_source_velocity(w.nodes[k], w.nodes[k + 1], g.control[i]);
      w.on_body_u(i, k) = v.x;
      w.on_body_v(i, k) = v.y;
    }
  w.self_t.resize(m, m);
  for (int k = 0; k < m; ++k)
    for (int i = 0; i < m; ++i) {
      // On its own panel's mid-point the sheet's tangential velocity is zero.
      const vec2 v = i == k ? vec2{0.0, 0.0} : segment_source_velocity(w.nodes[k], w.nodes[k + 1], w.mid[i]);
      w.self_t(i, k) = v.x * w.dir.x + v.y * w.dir.y;
    }
  for (const vec2& p : w.mid) w.onset.push_back(onset_velocity ? onset_velocity(p) : vec2{d.x, d.y});
  return w;
}

// The wake's boundary layer on its edge speed (stations: the trailing edge,
// then the wake mid-points), in Squire & Young's (1938) wake model: no skin
// friction, so the momentum equation is d ln(theta) = -(H + 2) d ln(Ue), and H
// relaxes from its trailing-edge value toward 1 with the edge speed,
// (H - 1)/(H_te - 1) = ln(Ue)/ln(Ue_te) (Ue/U_ref, 1 far downstream); the same
// assumptions give their drag formula, so cd from the wake's last station
// is the far-wake momentum thickness 2 theta_inf. Where the trailing-edge
// speed is not below U_ref the relation is undefined and H relaxes over
// 0.3 chord. Returns the mass defect Ue delta* at the stations.
struct wake_layer {
  std::vector<double> ue, theta, h, m;
  double cd = 0.0;
};

wake_layer march_wake(const std::vector<double>& ue_st, double theta_te, double m_te) {
  wake_layer out;
  const std::size_t k_n = ue_st.size();
  out.ue = ue_st;
  out.theta.assign(k_n, theta_te);
  out.h.assign(k_n, 1.0);
  out.m.assign(k_n, m_te);
  const double ue_te = std::max(ue_st[0], 1e-3);
  const double h_te = std::clamp(m_te / (ue_te * theta_te), 1.0, 4.0);
  out.h[0] = h_te;
  const bool sy = ue_te < 0.999;
  for (std::size_t k = 1; k < k_n; ++k) {
    const double u = std::max(ue_st[k], 1e-3);
    double h;
    if (sy)
      h = 1.0 + (h_te - 1.0) * std::clamp(std::log(u) / std::log(ue_te), 0.0, 1.0);
    else
      h = 1.0 + (out.h[k - 1] - 1.0) * 0.9;
    const double hm = 0.5 * (h + out.h[k - 1]);
    out.theta[k] = out.theta[k - 1] * std::pow(std::max(out.ue[k - 1], 1e-3) / u, hm + 2.0);
    out.h[k] = h;
    out.m[k] = u * h * out.theta[k];
  }
  out.cd = 2.0 * out.theta.back() * std::pow(std::max(out.ue.back(), 1e-3), 0.5 * (out.h.back() + 5.0));
  return out;
}


}  // namespace

namespace {

// Stage 1 of the interaction: the wake model, transpiration on the whole
// chord, Anderson-mixed. Returns true and fills cur (and vs) when it converged.
bool couple_with_wake(const panel_system& sys, const std::vector<vec2>& v0, const std::vector<vec2>& extra,
                      double u_ref, double alpha, const viscous_options& o, const viscous_solution& first,
                      const std::function<vec2(vec2)>& onset_velocity, Eigen::VectorXd& vs, viscous_solution& cur,
                      std::string& why) {
  const panel_geometry& g = sys.geometry();
  const int n = g.size();
  const wake_model w = make_wake(g, v0, onset_velocity);
  const int m = static_cast<int>(w.mid.size());
  const Eigen::VectorXd sigma0 = sys.solve_sources(v0);
  std::vector<vec2> extra_w(n, vec2{0.0, 0.0});
  cur = first;
  Eigen::VectorXd vs_now = vs;
  auto wake_of = [&](const viscous_solution& v, const Eigen::VectorXd& sigma, const Eigen::VectorXd& gamma,
                     const Eigen::VectorXd& lambda) {
    std::vector<double> ue(m + 1);
    const double ut = v.upper.ue.back(), ul = v.lower.ue.back();
    ue[0] = 0.5 * (ut + ul);
    for (int k = 0; k < m; ++k) {
      const double bu = w.body_su.row(k).dot(sigma) + w.body_sv.row(k).dot(gamma);
      const double bv = w.body_sv.row(k).dot(sigma) - w.body_su.row(k).dot(gamma);
      const double vt = (w.onset[k].x + bu) * w.dir.x + (w.onset[k].y + bv) * w.dir.y +
                        u_ref * w.self_t.row(k).dot(lambda);
      // The inviscid flow stagnates at a finite-angle trailing edge; the
      // viscous one does not: the wake's edge speed is held at least at the
      // trailing-edge value.
      ue[k + 1] = std::max(vt / u_ref, ue[0]);
    }
    const double m_te = ut * v.upper.dstar.back() + ul * v.lower.dstar.back();
    return march_wake(ue, v.upper.theta.back() + v.lower.theta.back(), m_te);
  };
  // Wake source strengths from the wake layer's mass defect at its stations:
  // piecewise linear between them (the last one held), differenced per panel.
  auto wake_sources = [&](const wake_layer& wl) {
    Eigen::VectorXd lam(m);
    auto m_node = [&](int k) {
      if (k == 0) return wl.m[0];
      if (k >= m) return wl.m[m];
      return interp(w.s_mid[k - 1], wl.m[k], w.s_mid[k], wl.m[k + 1], w.s_node[k]);
    };
    for (int k = 0; k < m; ++k) lam[k] = (m_node(k + 1) - m_node(k)) / (w.s_node[k + 1] - w.s_node[k]);
    return lam;
  };
  constexpr int max_passes = 60, check_pass = 30;
  constexpr double hopeless = 1e-2, tolerance = 1e-4;
  Eigen::VectorXd x(n + m);
  {
    const wake_layer wl = wake_of(first, sigma0, sys.solve_vortices_symmetric(v0, sigma0, extra), Eigen::VectorXd::Zero(m));
    x.head(n) = 0.3 * transpiration(g, first, 0.0);
    x.tail(m) = 0.3 * wake_sources(wl);
  }
  anderson_mixer mixer(5, 0.3);
  double change = 1e300;
  for (int pass = 1; pass <= max_passes; ++pass) {
    const Eigen::VectorXd q = x.head(n), lambda = x.tail(m);
    const Eigen::VectorXd sigma = sigma0 + sys.solve_transpiration_sources(q * u_ref);
    const Eigen::VectorXd wu = u_ref * (w.on_body_u * lambda), wv = u_ref * (w.on_body_v * lambda);
    for (int i = 0; i < n; ++i) {
      extra_w[i] = {wu[i], wv[i]};
      if (!extra.empty()) {
        extra_w[i].x += extra[i].x;
        extra_w[i].y += extra[i].y;
      }
    }
    const Eigen::VectorXd gamma = sys.solve_vortices_symmetric(v0, sigma, extra_w);
    const Eigen::VectorXd vs_next = sys.surface_speed(v0, sigma, gamma, extra_w);
    change = (vs_next - vs_now).cwiseAbs().maxCoeff() / u_ref;
    vs_now = vs_next;
    viscous_solution next = analyze_boundary_layers(g, vs_now, u_ref, alpha, o);
    if (!next.ok || !std::isfinite(change)) {
      why = "failed at pass " + std::to_string(pass) + (next.ok ? std::string(": non-finite surface speed") : ": " + next.message);
      return false;
    }
    cur = std::move(next);
    cur.coupling_iterations = pass;
    const wake_layer wl = wake_of(cur, sigma, gamma, lambda);
    if (change < tolerance && pass > 1) {
      cur.wake_cd = wl.cd;
      vs = vs_now;
      return true;
    }
    if (pass == check_pass && change > hopeless) break;
    Eigen::VectorXd tx(n + m);
    tx.head(n) = transpiration(g, cur, 0.0);
    tx.tail(m) = wake_sources(wl);
    x = mixer.next(x, tx);
  }
  why = "did not converge (surface speed still changing by " + fixed(change) + " U_ref after " +
        std::to_string(cur.coupling_iterations) + " passes)";
  return false;
}

// Stage 2: without the wake, no transpiration on the last 2 % of chord,
// under-relaxed direct iteration (one half, reduced by 0.7 whenever a pass
// does not reduce the change).
constexpr double no_wake_te_gap = 0.02;  // chords
bool couple_without_wake(const panel_system& sys, const std::vector<vec2>& v0, const std::vector<vec2>& extra,
                         double u_ref, double alpha, const viscous_options& o, const viscous_solution& first,
                         Eigen::VectorXd& vs, viscous_solution& cur, std::string& why) {
  const panel_geometry& g = sys.geometry();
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
  cur = first;
  const Eigen::VectorXd sigma0 = sys.solve_sources(v0);
  for (int pass = 1; pass <= max_passes; ++pass) {
    q += relax * (transpiration(g, cur, no_wake_te_gap) - q);
    const Eigen::VectorXd sigma = sigma0 + sys.solve_transpiration_sources(q * u_ref);
    const Eigen::VectorXd gamma = sys.solve_vortices_symmetric(v0, sigma, extra);
    const Eigen::VectorXd vs_next = sys.surface_speed(v0, sigma, gamma, extra);
    const double change = (vs_next - vs_now).cwiseAbs().maxCoeff() / u_ref;
    vs_now = vs_next;
    if (change > last_change) relax = std::max(0.05, 0.7 * relax);
    last_change = change;
    viscous_solution next = analyze_boundary_layers(g, vs_now, u_ref, alpha, o);
    if (!next.ok || !std::isfinite(change)) {
      why = "failed at pass " + std::to_string(pass) + (next.ok ? std::string(": non-finite surface speed") : ": " + next.message);
      return false;
    }
    cur = std::move(next);
    cur.coupling_iterations = pass;
    if (pass == check_pass && change > hopeless) break;
    if (change < tolerance) {
      vs = vs_now;
      return true;
    }
  }
  why = "did not converge (surface speed still changing by " + fixed(last_change) + " U_ref after " +
        std::to_string(cur.coupling_iterations) + " passes)";
  return false;
}

}  // namespace

viscous_solution solve_viscous(const panel_system& sys, const std::vector<vec2>& v0, const std::vector<vec2>& extra,
                               double u_ref, double alpha, const viscous_options& o, Eigen::VectorXd& vs,
                               const std::function<vec2(vec2)>& onset_velocity) {
  const panel_geometry& g = sys.geometry();
  viscous_solution first = analyze_boundary_layers(g, vs, u_ref, alpha, o);
  first.coupling = viscous_coupling::none;
  if (o.coupling == viscous_coupling::none || !first.ok) return first;
  viscous_solution cur;
  std::string why_wake, why_plain;
  if (couple_with_wake(sys, v0, extra, u_ref, alpha, o, first, onset_velocity, vs, cur, why_wake)) {
    cur.coupling = viscous_coupling::displacement;
    cur.wake_coupled = true;
    return cur;
  }
  const int wake_passes = cur.coupling_iterations;
  if (couple_without_wake(sys, v0, extra, u_ref, alpha, o, first, vs, cur, why_plain)) {
    cur.coupling = viscous_coupling::displacement;
    cur.coupling_iterations += wake_passes;
    cur.coupling_message = "coupled without the wake (the coupling with the wake " + why_wake + ")";
    return cur;
  }
  first.coupling_iterations = wake_passes + cur.coupling_iterations;
  first.coupling_message = "displacement coupling with the wake " + why_wake + "; without it " + why_plain;
  return first;
}

}  // namespace shearfoil::solver
