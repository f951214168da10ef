#!/usr/bin/env bash
# Whole-process timing of a viscous point and a 17-angle viscous polar,
# shearfoil beside XFOIL (Debian's xfoil 6.99, run in batch with the no-trap
# shim of tests/support/xfoil), same coordinates, Re 1e6, ncrit 9.
# Usage: tests/bench/viscous_vs_xfoil.sh [BUILD_DIR]   (default: build)
# Prints the median CPU time (user + sys) of 5 runs of each: the machine is
# shared, and CPU time is less noisy than wall time. A number, never a test.
# XFOIL runs in a temporary folder (it writes :00.bl dumps into its working
# folder), never in the source tree.
set -euo pipefail
cd "$(dirname "$0")/../.."
build=${1:-build}
exe=$build/server/shearfoil
shim=$(find "$build" -name 'libshearfoil_xfoil_nofpe.so' | head -1)
[[ -n $shim ]] && shim=$(realpath "$shim")
command -v xfoil >/dev/null || { echo "xfoil not installed (scripts/setup.sh installs it)" >&2; exit 1; }
[[ -x $exe && -n $shim ]] || { echo "build $exe and shearfoil_xfoil_nofpe first" >&2; exit 1; }
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT

point='{"airfoil":{"type":"naca4","code":"2412","trailing_edge":"closed_form"},"panels":160,"alpha_deg":4,
        "onset":{"type":"uniform","speed":1},"viscous":{"reynolds":1e6}}'
polar='{"airfoil":{"type":"naca4","code":"2412","trailing_edge":"closed_form"},"panels":160,
        "onset":{"type":"uniform","speed":1},"viscous":{"reynolds":1e6},
        "sweep":{"type":"polar","alpha_deg":{"from":-4,"to":12,"step":1}}}'
echo "$point" > "$tmp/point.json"; echo "$polar" > "$tmp/polar.json"
# The same coordinates for XFOIL (Selig order), from shearfoil's panel nodes.
"$exe" solve "$tmp/point.json" | python3 -c '
import json, sys
p = json.load(sys.stdin)["panels"]
print("shearfoil 2412")
for x, y in reversed(list(zip(p["nodes_x"], p["nodes_y"]))): print(f"{x:.8f} {y:.8f}")' > "$tmp/foil.dat"
xf_script() {  # $1: the ALFA/ASEQ line
  printf 'PLOP\nG F\n\nLOAD %s\nPANE\nOPER\nVISC 1e6\nITER 100\n%s\n\nQUIT\n' "$tmp/foil.dat" "$1"
}
xf_script "ALFA 4" > "$tmp/xf_point.inp"
xf_script "ASEQ -4 12 1" > "$tmp/xf_polar.inp"

median_ms() {  # runs "$@" 5 times; CPU time of the child in ms
  local t=()
  for _ in 1 2 3 4 5; do
    /usr/bin/time -f '%U %S' -o "$tmp/time" "$@" >/dev/null 2>&1
    t+=($(awk '{printf "%d", ($1 + $2) * 1000}' "$tmp/time"))
  done
  printf '%s\n' "${t[@]}" | sort -n | sed -n 3p
}
run_xfoil() { cd "$tmp" && LD_PRELOAD="$shim" xfoil < "$1"; }
export -f run_xfoil; export tmp shim
printf '%-34s %10s %10s\n' "" "shearfoil" "xfoil"
printf '%-34s %8s ms %8s ms\n' "one viscous point (2412, a=4)" "$(median_ms "$exe" solve "$tmp/point.json")" \
  "$(median_ms bash -c 'run_xfoil "$0"' "$tmp/xf_point.inp")"
printf '%-34s %8s ms %8s ms\n' "17-angle viscous polar (-4..12)" "$(median_ms "$exe" solve "$tmp/polar.json")" \
  "$(median_ms bash -c 'run_xfoil "$0"' "$tmp/xf_polar.inp")"
