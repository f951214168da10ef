#!/usr/bin/env bash
# Whole-process CPU time (user + system) of `shearfoil solve` against XFOIL 6.99's
# inviscid solution, same airfoil and panel count (XFOIL's NACA command repanels to
# 160 nodes):
#   single point  NACA 2412, alpha 4 deg, 160 panels      target: shearfoil <= 0.5 x XFOIL
#   polar         the same at 100 angles, -4.95..4.95 deg  target: shearfoil <= XFOIL
# Each command runs REPEATS times (default 20) in a loop timed by bash's `time`
# (children's CPU included); the per-run mean is printed. Prints numbers, asserts
# nothing (speed is never a test). Needs xfoil and gcc (see the XFOIL notes:
# Debian's build traps FP exceptions, a preloaded shim disables that).
# usage: tests/bench/cli_vs_xfoil.sh [path/to/shearfoil] [dir of nofpe.c|.cpp and nofpe.map,
#        default tests/support/xfoil]
set -euo pipefail
root="$(cd "$(dirname "$0")/../.." && pwd)"
exe="${1:-$root/build/server/shearfoil}"
shim_src="${2:-${SHEARFOIL_XFOIL_SHIM_DIR:-$root/tests/support/xfoil}}"
repeats="${REPEATS:-20}"
command -v xfoil >/dev/null || { echo "cli_vs_xfoil: xfoil not installed (apt-get install xfoil)" >&2; exit 2; }
[[ -x "$exe" ]] || { echo "cli_vs_xfoil: $exe not built" >&2; exit 2; }
shim=""
for f in "$shim_src/nofpe.c" "$shim_src/nofpe.cpp"; do [[ -f "$f" ]] && { shim="$f"; break; }; done
[[ -n "$shim" && -f "$shim_src/nofpe.map" ]] || {
  echo "cli_vs_xfoil: $shim_src holds no nofpe.c (or .cpp) and nofpe.map (the XFOIL shim)" >&2; exit 2; }

work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
c++ -x "$([[ $shim == *.c ]] && echo c || echo c++)" -O2 -shared -fPIC -Wl,--version-script="$shim_src/nofpe.map" \
  -o "$work/libnofpe.so" "$shim"

cat > "$work/point.json" <<'JSON'
{"airfoil": {"type": "naca4", "code": "2412"}, "panels": 160, "alpha_deg": 4,
 "onset": {"type": "uniform", "speed": 1.0}}
JSON
cat > "$work/polar.json" <<'JSON'
{"airfoil": {"type": "naca4", "code": "2412"}, "panels": 160, "alpha_deg": 0,
 "onset": {"type": "uniform", "speed": 1.0},
 "sweep": {"type": "polar", "alpha_deg": {"from": -4.95, "to": 4.95, "step": 0.1}}}
JSON
# XFOIL: graphics off, NACA 2412, inviscid OPER, then leave. The timed runs
# print their results on stdout (as shearfoil does); the sanity runs also
# accumulate the polar in a file (PACC) to read CL and count the rows.
xfoil_script() { printf 'PLOP\nG F\n\nNACA 2412\nOPER\n%b%s\n\nQUIT\n' "$1" "$2"; }
xfoil_script "" "ALFA 4" > "$work/point.inp"
xfoil_script "" "ASEQ -4.95 4.95 0.1" > "$work/polar.inp"
xfoil_script "PACC\n$work/p.pol\n\n" "ALFA 4" > "$work/point-pacc.inp"
xfoil_script "PACC\n$work/p.pol\n\n" "ASEQ -4.95 4.95 0.1" > "$work/polar-pacc.inp"

run_xfoil() { LD_PRELOAD="$work/libnofpe.so" xfoil < "$work/$1.inp" > /dev/null 2>&1; }
run_shearfoil() { "$exe" solve "$work/$1.json" > /dev/null 2>&1; }

# cpu_ms FUNCTION ARG: mean CPU milliseconds (user + system) per run.
cpu_ms() {
  local TIMEFORMAT='%3U %3S' t
  t=$( { time (for ((i = 0; i < repeats; ++i)); do "$1" "$2"; done) ; } 2>&1 )
  awk -v t="$t" -v n="$repeats" 'BEGIN { split(t, a, " "); printf "%.2f", 1000 * (a[1] + a[2]) / n }'
}

# Sanity: both produce the point (and XFOIL's polar has its 100 rows).
run_shearfoil point; rm -f "$work/p.pol"; run_xfoil point-pacc
cl_x=$(awk 'f && NF >= 3 { print $2; exit } /^ *-----/ { f = 1 }' "$work/p.pol")
cl_s=$("$exe" solve "$work/point.json" | sed -n 's/.*"cl":\([-0-9.e+]*\).*/\1/p' | head -n 1)
rm -f "$work/p.pol"; run_xfoil polar-pacc
rows_x=$(awk 'f && NF >= 3 { n++ } /^ *-----/ { f = 1 } END { print n + 0 }' "$work/p.pol")

printf 'NACA 2412, 160 panels, inviscid; CL at 4 deg: shearfoil %s, XFOIL %s; XFOIL polar rows: %s\n' \
  "$cl_s" "$cl_x" "$rows_x"
printf '%-28s %12s %12s %8s %8s\n' "case ($repeats runs each)" "shearfoil ms" "XFOIL ms" "ratio" "target"
for c in point polar; do
  s=$(cpu_ms run_shearfoil "$c"); x=$(cpu_ms run_xfoil "$c")
  target=$([[ $c == point ]] && echo "<= 0.5" || echo "<= 1")
  awk -v c="$c" -v s="$s" -v x="$x" -v g="$target" \
    'BEGIN { printf "%-28s %12.2f %12.2f %8.3f %8s\n", c, s, x, s / x, g }'
done
