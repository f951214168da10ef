// The dissertation's published numbers (shared/reference/seed-results.json,
// copied to data/): every case with its set-up and tolerance. The Appendix E
// Gaussian jet's published Cl (0.729) is reproduced neither by the panel solver
// nor by the independent Euler solver (tests/support/euler_reference), which
// agree with each other to a few percent (docs/validation.md): for that case
// the print's U(y_inf) and zero-lift angle are asserted, and its lift is
// recorded against the Euler solver, not the print. Where we do not reproduce
// the seed's jets of Figs. 5.8-5.10 or the Fig. 5.14 linear downdraft, the
// expected value stays the seed's and the test asserts the documented gap, so a
// further drift either way fails (README.md, "Accuracy").
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "shearfoil/solver.hpp"
#include "support/euler_reference.hpp"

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

struct expectation {
  const char* id;
  double documented_gap;  // 0: must meet the seed's tolerance
};
class SeedCase : public ::testing::TestWithParam<expectation> {};
}  // namespace

TEST_P(SeedCase, ReproducesThePublishedLiftAndUpstreamSpeed) {
  const expectation e = GetParam();
  const json& sc = find_case(e.id);
  const solve_result r = solve(from_setup(sc["setup"]));
  ASSERT_TRUE(r.status == solve_status::ok) << r.message;
  const double cl_seed = sc["seed"]["cl"], tol = sc["tolerance"]["cl_rel"];
  const double rel = r.cl / cl_seed - 1.0;
  RecordProperty("cl", std::to_string(r.cl));
  RecordProperty("cl_seed", std::to_string(cl_seed));
  if (e.documented_gap == 0.0) {
    EXPECT_LE(std::abs(rel), tol) << "cl " << r.cl << " seed " << cl_seed;
  } else {
    EXPECT_LE(std::abs(rel), e.documented_gap) << "cl " << r.cl << " seed " << cl_seed << " (documented gap)";
  }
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
    ::testing::Values(expectation{"fig5.11-uniform", 0.0},
                      expectation{"fig5.11-linear", 0.0}, expectation{"fig5.13-uniform-downdraft", 0.0},
                      expectation{"fig5.13-linear-downdraft", 0.0}, expectation{"fig5.13-cosine-downdraft", 0.0},
                      // Fig. 5.14 linear downdraft (constant vorticity, no
                      // grid): -0.09598 at 100 panels, -10.04 % from the print
                      // (-0.1067); panel-converged -0.09524 (50 to 800 panels:
                      // -0.09864, -0.09598, -0.09537, -0.09525, -0.09524), so the
                      // gap is the print's, 10.7 % converged. (Main before the
                      // midpoint surface speed: within 10 % at 100 panels.)
                      expectation{"fig5.14-linear-downdraft", 0.105}, expectation{"fig5.14-sine-downdraft", 0.0}),
    [](const auto& info) {
      std::string s = info.param.id;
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

TEST(SeedGaussianJets, LiftReferredToU0AgainstFiniteDifferenceAndFiniteElementCodes) {
  // Figs. 5.8-5.10: U = U0 (1 + a exp(-(y/d)^2)), Cl referred to U0 = 1.
  // The a = 1, d = 1 jet agrees with both independent codes; the stronger and
  // narrower jets come out 8-14% above them (documented gap).
  for (const json& j : find_case("fig5.8-5.10-gaussian-jets")["seed"]) {
    solve_case c;
    c.shape = joukowski{{-0.05, 0.05}, 0.5};
    c.onset = gaussian_jet{1.0, j["amplitude"], j["width"]};
    c.cp_reference = reference{false, 1.0};
    const solve_result r = solve(c);
    ASSERT_EQ(r.status, solve_status::ok) << r.message;
    const double fd = j["finite_difference"];
    const bool weak = j["amplitude"] == 1.0 && j["width"] == 1.0;
    EXPECT_NEAR(r.cl / fd, 1.0, weak ? 0.02 : 0.15) << "a=" << j["amplitude"] << " d=" << j["width"] << " cl=" << r.cl;
    EXPECT_LT(r.iterations, 15);
  }
}
