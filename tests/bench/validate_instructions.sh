#!/usr/bin/env bash
# Instructions (callgrind) of checking a plain case (NACA 2412, 160 panels,
# 4 deg, uniform onset) against the case schema, and of parse_case of it:
#   first call  the schema compile (once per process) plus one call
#   per call    every later call (target for validation: <= 1 M instructions)
# Whole-process counts of `contract_bench --validate-times=N` at N = 0, 1 and
# 1 + R differ by exactly the calls. Prints numbers, asserts nothing. Needs
# valgrind (apt-get install valgrind).
# usage: tests/bench/validate_instructions.sh [path/to/contract_bench]
set -euo pipefail
root="$(cd "$(dirname "$0")/../.." && pwd)"
exe="${1:-$root/build/tests/bench/contract_bench}"
repeats="${REPEATS:-50}"
command -v valgrind >/dev/null || { echo "validate_instructions: valgrind not installed" >&2; exit 2; }
[[ -x "$exe" ]] || { echo "validate_instructions: $exe not built (target contract_bench)" >&2; exit 2; }
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT

# instructions ARG: the whole-process instruction count of `exe ARG`.
instructions() {
  valgrind --tool=callgrind --callgrind-out-file="$work/out" "$exe" "$1" > /dev/null 2> "$work/log"
  sed -n 's/.*Collected : *\([0-9]*\).*/\1/p' "$work/log"
}
printf '%-22s %14s %14s\n' "plain case" "first call" "per call"
for what in validate parse; do
  i0=$(instructions "--$what-times=0")
  i1=$(instructions "--$what-times=1")
  ir=$(instructions "--$what-times=$((1 + repeats))")
  awk -v w="$what" -v a="$i0" -v b="$i1" -v c="$ir" -v r="$repeats" \
    'BEGIN { printf "%-22s %14d %14d\n", w, b - a, (c - b) / r }'
done
