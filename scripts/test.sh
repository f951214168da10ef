#!/usr/bin/env bash
# Fresh machine to all tests: installs packages (including Chromium and the
# browser-test driver), builds, and runs every test with CTest.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build.sh
ctest --test-dir build --output-on-failure -j "${SHEARFOIL_TEST_JOBS:-2}" --timeout 900
