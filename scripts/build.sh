#!/usr/bin/env bash
# Configures and builds shearfoil (Release) into build/. Used by run.sh and test.sh.
set -euo pipefail
cd "$(dirname "$0")/.."
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release ${SHEARFOIL_CMAKE_ARGS:-} >/dev/null
cmake --build build -j "${SHEARFOIL_JOBS:-2}" ${SHEARFOIL_TARGET:+--target "$SHEARFOIL_TARGET"}
