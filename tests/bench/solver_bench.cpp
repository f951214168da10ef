// Solver benchmarks: the solver's speed targets and scaling.
//   BM_UniformFullSolve/100      uniform flow, 100 panels, whole solve()   (target <= 1 ms)
//   BM_AppendixE                 Gaussian jet of Appendix E at the defaults (41 x 41, 100 panels,
//                                stagnation-height datum, grid extrapolation with its 21 x 21
//                                companion, and the half-square companion that states
//                                cl_uncertainty), to convergence (target <= 50 ms)
//   BM_AppendixEInflowEdge       the same with the dissertation's inflow-edge datum, no companion
//   BM_AppendixERefined          the refined study: S 40, G 161, N 400 (target <= 1 s)
//   BM_RefinedStudy/<jet>        the same refined study for the other jets of test_datum.cpp's
//                                ConvergedByDefault (a 2 d 1, a 1 d 1, a 1 d 0.5, a 0.1 d 1)
//   BM_UniformPanels/N           N = 50 .. 800
//   BM_JetGrid/G                 G = 21 .. 161 (100 panels)
//   BM_JetPanels/N               N = 50 .. 800 (41 x 41)
//   BM_Polar100                  100 angles, uniform flow, 100 panels (target <= 20 ms)
//   BM_Crossing10x4              built-in microburst, 10 stations x 4 altitudes, rotational
//                                station solves on the 50-chord square, 41 x 41, 100 panels
//                                (target <= 2 s end to end)
//   BM_Crossing10x4Uniform       the same with the uniform-centre-wind model (Fig. 5.18)
#include <benchmark/benchmark.h>

#include "shearfoil/solver.hpp"
#include "shearfoil/solver/flight.hpp"

using namespace shearfoil::solver;

namespace {
solve_case uniform_case(int n) {
  solve_case c;
  c.shape = naca4{0.02, 0.4, 0.12};
  c.alpha_deg = 4.0;
  c.panels.lower = c.panels.upper = n / 2;
  return c;
}
solve_case jet_case(int n, int g) {
  solve_case c;
  c.shape = joukowski{{-0.05, 0.05}, 0.5};
  c.onset = gaussian_jet{3.5, 2.765, 1.0};
  c.panels.lower = c.panels.upper = n / 2;
  c.grid_domain.grid = g;
  return c;
}
void run(benchmark::State& state, const solve_case& c) {
  int iterations = 0;
  for (auto _ : state) {
    solve_result r = solve(c);
    iterations = r.iterations;
    benchmark::DoNotOptimize(r.cl);
  }
  state.counters["iterations"] = iterations;
}
}  // namespace

static void BM_UniformFullSolve(benchmark::State& state) { run(state, uniform_case(static_cast<int>(state.range(0)))); }
BENCHMARK(BM_UniformFullSolve)->Arg(100)->Unit(benchmark::kMicrosecond);

static void BM_AppendixE(benchmark::State& state) { run(state, jet_case(100, 41)); }
BENCHMARK(BM_AppendixE)->Unit(benchmark::kMillisecond);

static void BM_AppendixEInflowEdge(benchmark::State& state) {
  solve_case c = jet_case(100, 41);
  c.datum.kind = datum_kind::inflow_edge;
  c.estimate_uncertainty = false;
  run(state, c);
}
BENCHMARK(BM_AppendixEInflowEdge)->Unit(benchmark::kMillisecond);

static void BM_AppendixERefined(benchmark::State& state) {
  solve_case c = jet_case(400, 161);
  c.grid_domain.size = 40.0;
  c.estimate_uncertainty = false;
  run(state, c);
}
BENCHMARK(BM_AppendixERefined)->Unit(benchmark::kMillisecond)->Iterations(1);

static void BM_RefinedStudy(benchmark::State& state, double amplitude, double width) {
  solve_case c = jet_case(400, 161);
  c.onset = gaussian_jet{1.0, amplitude, width};
  c.grid_domain.size = 40.0;
  c.estimate_uncertainty = false;
  run(state, c);
}
BENCHMARK_CAPTURE(BM_RefinedStudy, a2_d1, 2.0, 1.0)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK_CAPTURE(BM_RefinedStudy, a1_d1, 1.0, 1.0)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK_CAPTURE(BM_RefinedStudy, a1_d0p5, 1.0, 0.5)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK_CAPTURE(BM_RefinedStudy, a0p1_d1, 0.1, 1.0)->Unit(benchmark::kMillisecond)->Iterations(1);

static void BM_UniformPanels(benchmark::State& state) { run(state, uniform_case(static_cast<int>(state.range(0)))); }
BENCHMARK(BM_UniformPanels)->Arg(50)->Arg(100)->Arg(200)->Arg(400)->Arg(800)->Unit(benchmark::kMillisecond);

static void BM_JetGrid(benchmark::State& state) { run(state, jet_case(100, static_cast<int>(state.range(0)))); }
BENCHMARK(BM_JetGrid)->Arg(21)->Arg(41)->Arg(81)->Arg(161)->Unit(benchmark::kMillisecond);

static void BM_JetPanels(benchmark::State& state) { run(state, jet_case(static_cast<int>(state.range(0)), 41)); }
BENCHMARK(BM_JetPanels)->Arg(50)->Arg(100)->Arg(200)->Arg(400)->Arg(800)->Unit(benchmark::kMillisecond);

// A 100-angle uniform-flow polar at 100 panels (one factorisation).
static void BM_Polar100(benchmark::State& state) {
  solve_case c = uniform_case(100);
  std::vector<double> alphas;
  for (int k = 0; k < 100; ++k) alphas.push_back(-10.0 + 0.2 * k);
  for (auto _ : state) {
    auto r = solve_polar(c, alphas);
    benchmark::DoNotOptimize(r.back().cl);
  }
}
BENCHMARK(BM_Polar100)->Unit(benchmark::kMillisecond);

// The reference crossing: V_air 100 m/s, altitudes 250/750/1250/1750 ft, 10
// stations across the downburst, alpha 5 deg.
static void crossing(benchmark::State& state, station_model model) {
  crossing_options o;
  o.base.shape = joukowski{{-0.05, 0.05}, 0.5};
  o.base.alpha_deg = 5.0;
  o.base.grid_domain = {50.0, 41, {0.0, 0.0}};
  o.airspeed = 100.0;
  o.model = model;
  for (int i = 0; i < 10; ++i) o.x.push_back(-2250.0 + 500.0 * i);
  for (double ft : {250.0, 750.0, 1250.0, 1750.0}) o.altitudes.push_back(ft * metres_per_foot);
  const wind_model wind = default_microburst();
  for (auto _ : state) {
    crossing_table t = solve_crossing(wind, o);
    benchmark::DoNotOptimize(t.rows.back().cl_prime);
  }
  state.counters["stations"] = 40;
}
static void BM_Crossing10x4(benchmark::State& state) { crossing(state, station_model::rotational); }
BENCHMARK(BM_Crossing10x4)->Unit(benchmark::kMillisecond);
static void BM_Crossing10x4Uniform(benchmark::State& state) { crossing(state, station_model::uniform_center); }
BENCHMARK(BM_Crossing10x4Uniform)->Unit(benchmark::kMillisecond);

// Google Benchmark's "Library was built as DEBUG" warning describes Debian's
// build of libbenchmark (compiled without NDEBUG), not this program: the
// context line says how the code under measurement was compiled.
int main(int argc, char** argv) {
#ifdef NDEBUG
  benchmark::AddCustomContext("shearfoil_build", "optimized, NDEBUG (assertions off)");
#else
  benchmark::AddCustomContext("shearfoil_build", "NOT optimized for timing: assertions on");
#endif
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
