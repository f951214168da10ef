// Contract benchmarks: the cost of checking a case document, once the schemas
// are compiled (the first call of a process compiles them; the benchmarks
// warm up with one call before measuring).
//   BM_ValidatePlainCase     a plain case (NACA 2412, 160 panels, 4 deg, uniform
//                            onset) against the case schema (target: <= 1 M
//                            instructions a call; tests/bench/validate_instructions.sh
//                            counts them with callgrind)
//   BM_ParsePlainCase        parse_case of the same document: validation, the
//                            schema defaults and the conversion to solver types
//   BM_ExplainInvalidCase    a case with two bad fields: validation plus the
//                            explanation, one field_error per field
// The schema compile itself (once per process) is counted by
// validate_instructions.sh too, as the cost of the first call: for that,
// `contract_bench --validate-times=N` (or --parse-times=N) only validates (or
// parses) the plain case N times and exits, so whole-process instruction
// counts at two N differ by exactly the calls.
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <cstring>

#include <nlohmann/json.hpp>

#include "contract/case_json.hpp"
#include "contract/schema_check.hpp"

namespace {

using nlohmann::json;
namespace contract = shearfoil::contract;

const json& plain_case() {
  static const json c = json::parse(R"({"airfoil": {"type": "naca4", "code": "2412"}, "panels": 160,
                                        "alpha_deg": 4, "onset": {"type": "uniform", "speed": 1.0}})");
  return c;
}

const json& invalid_case() {
  static const json c = json::parse(R"({"airfoil": {"type": "naca4", "code": "2412"}, "panels": 161,
                                        "alpha_deg": 4, "onset": {"type": "uniform", "speed": -1.0}})");
  return c;
}

void BM_ValidatePlainCase(benchmark::State& state) {
  const json& c = plain_case();
  if (!contract::check_against_schema("schema/case.schema.json", c).empty()) {
    state.SkipWithError("the plain case does not validate");
    return;
  }
  for (auto _ : state) {
    auto errors = contract::check_against_schema("schema/case.schema.json", c);
    benchmark::DoNotOptimize(errors.data());
  }
}
BENCHMARK(BM_ValidatePlainCase);

void BM_ParsePlainCase(benchmark::State& state) {
  const json& c = plain_case();
  if (!contract::parse_case(c).value) {
    state.SkipWithError("the plain case does not parse");
    return;
  }
  for (auto _ : state) {
    auto parsed = contract::parse_case(c);
    benchmark::DoNotOptimize(parsed.value->panels.upper);
  }
}
BENCHMARK(BM_ParsePlainCase);

void BM_ExplainInvalidCase(benchmark::State& state) {
  const json& c = invalid_case();
  if (contract::check_against_schema("schema/case.schema.json", c).size() != 2) {
    state.SkipWithError("the invalid case does not have two errors");
    return;
  }
  for (auto _ : state) {
    auto errors = contract::check_against_schema("schema/case.schema.json", c);
    benchmark::DoNotOptimize(errors.data());
  }
}
BENCHMARK(BM_ExplainInvalidCase);

}  // namespace

// As in solver_bench: the context line says how the measured code was compiled
// (Google Benchmark's "built as DEBUG" warning is about Debian's libbenchmark).
int main(int argc, char** argv) {
  if (argc == 2) {
    const bool validate = std::strncmp(argv[1], "--validate-times=", 17) == 0;
    const bool parse = std::strncmp(argv[1], "--parse-times=", 14) == 0;
    if (validate || parse) {
      const long n = std::atol(std::strchr(argv[1], '=') + 1);
      std::size_t failures = 0;
      for (long i = 0; i < n; ++i) {
        if (validate) failures += contract::check_against_schema("schema/case.schema.json", plain_case()).size();
        else failures += contract::parse_case(plain_case()).value ? 0 : 1;
      }
      return failures == 0 ? 0 : 1;
    }
  }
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
