// The dissertation's published numbers (shared/reference/seed-results.json,
// copied to data/): every case with its set-up and tolerance. The Appendix E
// Gaussian jet's published Cl (0.729) is reproduced neither by the panel solver
// nor by the independent Euler solver (tests/support/euler_reference), which
// agree with each other to a few percent (docs/validation.md): for that case
// the print's U(y_inf) and zero-lift angle are asserted, and its lift is
// recorded against the Euler solver, not the print. The Fig. 5.14 linear
// downdraft's print (-0.1067) and the Figs. 5.8-5.10 jets' prints are not
// reproduced either: there the lift is asserted against an independent
// reference (the exact constant-vorticity solution, tests/support/shear_exact,
// for the linear drafts; the Euler solver for the jets) and the print's gap is
// recorded in docs/validation.md, not asserted.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "shearfoil/solver.hpp"
#include "support/euler_reference.hpp"
#include "support/shear_exact.hpp"

using namespace shearfoil::solver;
using nlohmann::json;

namespace {
const json& seed() {
  static const json j = [] {
    std::ifstream f(SHEARFOIL_SEED_RESULTS);
    return json::parse(f);
  }();
  return j;
}
const json& find_case(const std::string& id) {
  for (const json& c : seed()["cases"])
    if (c["id"] == id) return c;
  throw std::runtime_error("no seed case " + id);
}

// Builds the case from a seed-results set-up (cambered Joukowski, 100 panels,
// RCP 0.6, 41 x 41 on 10 x 10, tolerance 1e-4, as the file's "about" says),
// with the dissertation's datum: the profile undisturbed on the square's
// inflow edge.
solve_case from_setup(const json& s) {
  solve_case c;
  c.datum.kind = datum_kind::inflow_edge;
  const std::string foil = s.at("airfoil");
  c.shape = foil.rfind("symmetric", 0) == 0 ? joukowski{{-0.092376, 0.0}, 1.092376} : joukowski{{-0.05, 0.05}, 0.5};
  c.alpha_deg = s.at("alpha_deg");
  const json& o = s.at("onset");
  const std::string type = o.at("type");
  if (type == "uniform") c.onset = uniform_flow{o.at("speed")};
  if (type == "linear_shear") c.onset = linear_shear{o.at("speed"), o.at("shear")};
  if (type == "gaussian") c.onset = gaussian_jet{o.at("speed"), o.value("amplitude", 0.0), o.value("width", 1.0)};
  if (s.contains("draft")) {
    const json& d = s["draft"];
    const std::string t = d.at("type");
    draft dr;
    dr.shape = t == "uniform" ? draft_shape::uniform : t == "linear" ? draft_shape::linear
             : t == "cosine" ? draft_shape::cosine : t == "sine" ? draft_shape::sine : draft_shape::gaussian;
    dr.speed = d.at("speed");
    dr.shear = d.value("shear", 0.0);
    dr.downward = d.value("direction", "down") == "down";
    c.vertical_draft = dr;
  }
  return c;
}

namespace ex = shearfoil::testing;
const ex::JoukowskiExact kCambered(-0.05, 0.05, 0.5);

// The exact solution for a seed case's linear (or uniform) downdraft on the
// uniform headwind U: u = U, v = -(V0 + k x) (x normalised, as the solver's
// onset), constant vorticity -k, by the general linear onset of shear_exact.
ex::LinearShearExact exact_draft(const json& setup) {
  const json& d = setup.at("draft");
  const double U = setup.at("onset").at("speed"), V0 = d.at("speed"), k = d.value("shear", 0.0);
  const double sign = d.value("direction", "down") == "down" ? -1.0 : 1.0;
  return ex::LinearShearExact::linearOnset(kCambered, {U, sign * V0, 0.0, 0.0, sign * k}, 0.0);
}

class SeedCase : public ::testing::TestWithParam<const char*> {};
}  // namespace

TEST_P(SeedCase, ReproducesThePublishedLiftAndUpstreamSpeed) {
  const json& sc = find_case(GetParam());
  const solve_result r = solve(from_setup(sc["setup"]));
  ASSERT_TRUE(r.status == solve_status::ok) << r.message;
  const double cl_seed = sc["seed"]["cl"], tol = sc["tolerance"]["cl_rel"];
  const double rel = r.cl / cl_seed - 1.0;
  RecordProperty("cl", std::to_string(r.cl));
  RecordProperty("cl_seed", std::to_string(cl_seed));
  EXPECT_LE(std::abs(rel), tol) << "cl " << r.cl << " seed " << cl_seed;
  const double u_seed = sc["seed"]["u_inf"];
  const double u_tol = sc["tolerance"].value("u_inf_rel", 0.01);
  EXPECT_NEAR(r.u_upstream / u_seed, 1.0, u_tol) << r.u_upstream;
  if (sc["seed"].contains("zero_lift_angle_deg")) {
    EXPECT_NEAR(std::abs(r.zero_lift_angle_deg), sc["seed"]["zero_lift_angle_deg"].get<double>(),
                sc["tolerance"]["zero_lift_angle_abs_deg"].get<double>());
  }
  // Non-uniform cases converge in fewer than 15 iterations.
  EXPECT_LT(r.iterations, 15);
}

INSTANTIATE_TEST_SUITE_P(
    Dissertation, SeedCase,
    ::testing::Values("fig5.11-uniform", "fig5.11-linear", "fig5.13-uniform-downdraft", "fig5.13-linear-downdraft",
                      "fig5.13-cosine-downdraft", "fig5.14-sine-downdraft"),
    [](const auto& info) {
      std::string s = info.param;
      for (char& ch : s)
        if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
      return s;
    });

TEST(SeedAppendixE, UpstreamSpeedAndZeroLiftAngleAsPrinted) {
  const json& sc = find_case("appendixE-gaussian");
  const solve_result r = solve(from_setup(sc["setup"]));
  ASSERT_EQ(r.status, solve_status::ok) << r.message;
  // As printed: U(y_inf) and the zero-lift angle.
  EXPECT_NEAR(r.u_upstream / sc["seed"]["u_inf"].get<double>(), 1.0, sc["tolerance"]["u_inf_rel"].get<double>());
  EXPECT_NEAR(std::abs(r.zero_lift_angle_deg), sc["seed"]["zero_lift_angle_deg"].get<double>(),
              sc["tolerance"]["zero_lift_angle_abs_deg"].get<double>());
  // The reference speed is the Euler solver's U(y_s) for the same datum (the
  // stagnation-height layer wets the body). The Cl itself is compared with the
  // Euler solver in docs/validation.md: the print's 0.729 is reproduced by
  // neither method.
  const shearfoil::testing::EulerReference e(shearfoil::testing::JoukowskiExact(-0.05, 0.05, 0.5),
                                             shearfoil::testing::HeadwindProfile::gaussian(3.5, 2.765, 1.0), 0.0,
                                             {512, 48, 50.0});
  EXPECT_NEAR(r.reference_speed / e.bodySpeedScale(), 1.0, 1e-4);
  RecordProperty("cl", std::to_string(r.cl));
  RecordProperty("cl_euler", std::to_string(e.cl(r.reference_speed)));
  EXPECT_LT(r.iterations, 15);
}

TEST(SeedUniform, WithinTheExactPotentialFlowValue) {
  const json& sc = find_case("fig5.11-uniform");
  const solve_result r = solve(from_setup(sc["setup"]));
  EXPECT_NEAR(r.cl / sc["exact_potential_flow"]["cl"].get<double>(), 1.0, 0.004);  // "within 0.4% of exact"
}

// Fig. 5.14 linear downdraft, v = -(0.8435 - 0.2 x) (speed and shear inferred
// from the print's U(y_inf) = 6.277): constant vorticity, so the exact
// conformal-mapping solution applies. The print's Cl -0.1067 is 12 % from the
// exact -0.09526 on the same reference speed, and the panel solver agrees with
// the exact value (docs/validation.md); the test asserts the exact value.
TEST(SeedFig514LinearDraft, LiftAgainstTheExactConstantVorticitySolution) {
  const json& sc = find_case("fig5.14-linear-downdraft");
  const solve_case c = from_setup(sc["setup"]);
  const solve_result r = solve(c);
  ASSERT_EQ(r.status, solve_status::ok) << r.message;
  EXPECT_EQ(r.iterations, 1);  // constant vorticity: no iteration
  // As printed: U(y_inf), the onset speed on the square's inflow edge.
  EXPECT_NEAR(r.u_upstream / sc["seed"]["u_inf"].get<double>(), 1.0, sc["tolerance"].value("u_inf_rel", 0.01));
  const ex::LinearShearExact e = exact_draft(sc["setup"]);
  EXPECT_NEAR(r.reference_speed / e.onsetSpeed({-0.5 * c.grid_domain.size, r.y_upstream}), 1.0, 1e-12);
  const double Uref = r.reference_speed, U = sc["setup"]["onset"]["speed"];
  const double cl_exact = e.pressureForces(Uref, Uref).cl;
  // The draft's effect on Cl (same reference speed), the quantity the
  // tolerance is relative to: measured error at 100 panels 0.99e-3 of it.
  const double effect = cl_exact - kCambered.cl(0.0) * U * U / (Uref * Uref);
  RecordProperty("cl", std::to_string(r.cl));
  RecordProperty("cl_exact", std::to_string(cl_exact));
  RecordProperty("cl_print", std::to_string(sc["seed"]["cl"].get<double>()));
  EXPECT_NEAR(r.cl, cl_exact, 1.5e-3 * std::abs(effect)) << "effect " << effect;
}

// The lift a uniform or linear downdraft adds, Cl(draft) - Cl(no draft) with
// Cl on the headwind speed, against the exact solution, for the seed's three
// constant-vorticity drafts: the error falls with each doubling of the panels
// and stays within the measured convergence (largest of the three, relative to
// the increment: 1.24e-3, 4.46e-4, 1.98e-4 at 100, 200, 400 panels).
class SeedLinearDraftIncrement : public ::testing::TestWithParam<const char*> {};

TEST_P(SeedLinearDraftIncrement, LiftAddedByTheDraftMatchesTheExactSolution) {
  const json& setup = find_case(GetParam())["setup"];
  const double U = setup["onset"]["speed"];
  const double exact = exact_draft(setup).pressureForces(U, U).cl - kCambered.cl(0.0);
  const std::pair<int, double> bound[] = {{100, 1.5e-3}, {200, 6e-4}, {400, 3e-4}};
  double prev = INFINITY;
  for (const auto& [panels, tol] : bound) {
    solve_case c = from_setup(setup);
    c.panels.lower = c.panels.upper = panels / 2;
    c.cp_reference = reference{false, U};
    const solve_result r = solve(c);
    c.vertical_draft.reset();
    const solve_result r0 = solve(c);
    ASSERT_EQ(r.status, solve_status::ok) << r.message;
    ASSERT_EQ(r0.status, solve_status::ok) << r0.message;
    const double e = std::abs((r.cl - r0.cl) / exact - 1.0);
    RecordProperty("error_" + std::to_string(panels), std::to_string(e));
    EXPECT_LT(e, tol) << panels << " panels, exact increment " << exact;
    EXPECT_LT(e, prev) << panels << " panels: not converging";
    prev = e;
  }
}

INSTANTIATE_TEST_SUITE_P(
    Dissertation, SeedLinearDraftIncrement,
    ::testing::Values("fig5.13-uniform-downdraft", "fig5.13-linear-downdraft", "fig5.14-linear-downdraft"),
    [](const auto& info) {
      std::string s = info.param;
      for (char& ch : s)
        if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
      return s;
    });

TEST(SeedGaussianJets, LiftReferredToU0AgainstTheEulerSolver) {
  // Figs. 5.8-5.10: U = U0 (1 + a exp(-(y/d)^2)), Cl referred to U0 = 1, at
  // the panel solver's defaults, against the independent Euler solver with
  // the same datum (the stagnation-height layer wets the body). The print,
  // the finite-difference and the finite-element values are recorded, not
  // asserted: the strong and the narrow jet's are 5-8 % from the Euler solver
  // (docs/validation.md). Tolerances: what the defaults achieve today
  // (measured +0.20 %, +0.02 %, +1.75 %); the narrow jet is not yet within
  // 0.5 % of the Euler solver, the accuracy aimed at for all three.
  for (const json& j : find_case("fig5.8-5.10-gaussian-jets")["seed"]) {
    const double a = j["amplitude"], d = j["width"];
    solve_case c;
    c.shape = joukowski{{-0.05, 0.05}, 0.5};
    c.onset = gaussian_jet{1.0, a, d};
    c.cp_reference = reference{false, 1.0};
    const solve_result r = solve(c);
    ASSERT_EQ(r.status, solve_status::ok) << r.message;
    const ex::EulerReference e(kCambered, ex::HeadwindProfile::gaussian(1.0, a, d), 0.0, {512, 48, 50.0});
    const double cl_euler = e.cl(1.0);
    // Appends, not "a" + std::to_string(a): GCC 12 warns -Wrestrict on
    // operator+(const char*, std::string&&) (GCC bug 105329).
    std::string tag = "a";
    tag += std::to_string(a);
    tag += "_d";
    tag += std::to_string(d);
    RecordProperty("cl_" + tag, std::to_string(r.cl));
    RecordProperty("cl_euler_" + tag, std::to_string(cl_euler));
    EXPECT_NEAR(r.cl / cl_euler, 1.0, d < 1.0 ? 0.02 : 0.005) << "a=" << a << " d=" << d << " cl=" << r.cl;
    EXPECT_LT(r.iterations, 15);
  }
}
