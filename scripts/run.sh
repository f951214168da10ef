#!/usr/bin/env bash
# Fresh machine to running service: installs packages, builds, and starts
# `shearfoil serve` on its embedded default (./shearfoil.db, port 8080).
# Extra arguments are passed to `shearfoil serve` (e.g. --bind 0.0.0.0).
set -euo pipefail
cd "$(dirname "$0")/.."
SHEARFOIL_WITH_BROWSER=0 bash scripts/setup.sh
SHEARFOIL_TARGET=shearfoil bash scripts/build.sh
exec ./build/server/shearfoil serve "$@"
