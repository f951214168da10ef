#!/bin/sh
# Builds the sample gridded wind field shipped in examples/fields/ and the
# example case that flies through it, from the built-in analytic microburst
# (Oseguera & Bowles 1988, NASA TM-100632, with shearfoil's default targets:
# radius 1000 m, peak outflow 10 m/s at 60 m, outflow depth 200 m, axis at
# x = 0), sampled on 49 x 17 nodes spanning x = -6000..6000 ft and altitude
# 0..2000 ft (spacing 250 ft by 125 ft), winds in knots.
#
#   examples/fields/microburst-sample.json  wind-field document (POST /v1/windfields)
#   examples/fields/microburst-sample.csv   the same grid as CSV (x,z,u,w per node)
#   examples/sample-field-crossing.json     a flight sweep through the grid, inline
#
# Usage: scripts/make-sample-field.sh   (uses build/server/shearfoil, or $SHEARFOIL)
set -eu
root=$(cd "$(dirname "$0")/.." && pwd)
exe=${SHEARFOIL:-"$root/build/server/shearfoil"}
if [ ! -x "$exe" ]; then
  echo "make-sample-field: $exe not found; build first (scripts/build.sh) or set SHEARFOIL" >&2
  exit 1
fi
grid="--length ft --speed kt --nx 49 --nz 17 --x-min -6000 --x-max 6000 --z-min 0 --z-max 2000"
name="sample microburst (Oseguera-Bowles, shearfoil defaults), 49 x 17 nodes, ft and kt"
mkdir -p "$root/examples/fields"

# shellcheck disable=SC2086  # $grid is a list of options
"$exe" windfield $grid --name "$name" > "$root/examples/fields/microburst-sample.json"
# shellcheck disable=SC2086
"$exe" windfield $grid --name "$name" --csv > "$root/examples/fields/microburst-sample.csv"
# shellcheck disable=SC2086
onset=$("$exe" windfield $grid --onset)

# The crossing case: the grid inline as the onset (airspeed and chord take
# their defaults, 100 m/s and 10 ft).
{
  printf '{"name": "Flight through the sample gridded microburst (examples/fields/microburst-sample.json), alpha 0, V_air 100 m/s",\n'
  printf ' "airfoil": {"type": "joukowski"},\n'
  printf ' "alpha_deg": 0,\n'
  printf ' "sweep": {"type": "flight", "x": {"from": -5000, "to": 5000, "count": 21}, "altitudes": [250, 750, 1250, 1750], "compare_uniform": true},\n'
  printf ' "onset": %s}\n' "$onset"
} > "$root/examples/sample-field-crossing.json"

# Check what was written: the case parses and the document round-trips.
"$exe" solve --table "$root/examples/sample-field-crossing.json" > /dev/null
echo "wrote examples/fields/microburst-sample.json, examples/fields/microburst-sample.csv, examples/sample-field-crossing.json"
