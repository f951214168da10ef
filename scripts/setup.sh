#!/usr/bin/env bash
# Installs everything shearfoil needs on a fresh Debian 12 machine (run as root).
# Idempotent: packages already present are skipped by apt; valijson is extracted
# once into .deps/ (its Debian package's Depends pull in ~100 unrelated packages,
# while its headers need only nlohmann-json, so we unpack the .deb instead).
set -euo pipefail
cd "$(dirname "$0")/.."

pkgs=(build-essential cmake pkg-config git ca-certificates
      libcpp-httplib-dev nlohmann-json3-dev libeigen3-dev libsqlite3-dev sqlite3 libspdlog-dev
      libgtest-dev libgmock-dev libbenchmark-dev
      libpq-dev
      python3 curl
      xfoil)  # the live peer of the viscous tests (tests/support/xfoil)
# The PostgreSQL server runs the tests' throw-away clusters (the image needs
# only the client library, libpq).
if [[ "${SHEARFOIL_WITH_PG_SERVER:-1}" == 1 ]]; then
  pkgs+=(postgresql-15)
fi
if [[ "${SHEARFOIL_WITH_BROWSER:-1}" == 1 ]]; then
  pkgs+=(chromium)
  # Node.js and npm usually come with the machine (often not as Debian's
  # packages, whose npm then conflicts); install Debian's only when missing.
  command -v node >/dev/null 2>&1 || pkgs+=(nodejs)
  command -v npm >/dev/null 2>&1 || pkgs+=(npm)
fi

missing=()
for p in "${pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

apt_retry() {
  for i in 1 2 3 4 5; do
    if "$@"; then return 0; fi
    echo "apt busy or failed (attempt $i), retrying in 10 s" >&2; sleep 10
  done
  return 1
}

need_update=1
if ((${#missing[@]})); then
  export DEBIAN_FRONTEND=noninteractive
  apt_retry apt-get update -q; need_update=0
  apt_retry apt-get install -y -q --no-install-recommends "${missing[@]}"
fi

if [[ ! -f .deps/valijson/usr/include/valijson/validator.hpp ]]; then
  export DEBIAN_FRONTEND=noninteractive
  ((need_update)) && apt_retry apt-get update -q
  tmp=$(mktemp -d)
  (cd "$tmp" && apt_retry apt-get download libvalijson-dev)
  mkdir -p .deps/valijson
  dpkg-deb -x "$tmp"/libvalijson-dev_*.deb .deps/valijson
  rm -rf "$tmp"
fi

if [[ "${SHEARFOIL_WITH_BROWSER:-1}" == 1 && -f tests/web/package.json && ! -d tests/web/node_modules/playwright-core ]]; then
  (cd tests/web && npm install --no-audit --no-fund --loglevel=error)
fi
echo "setup: done"
