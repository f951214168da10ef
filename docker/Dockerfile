# shearfoil as a container: `shearfoil serve` on 0.0.0.0:8080 with its SQLite
# job database on the /data volume.
#
# Two stages on Debian 12 (bookworm):
#   build   - installs the build dependencies with scripts/setup.sh (the same
#             package list as a developer machine; valijson's headers are
#             unpacked from its .deb), compiles a Release build without tests.
#   runtime - a slim base with only the shared libraries the executables link
#             (`shearfoil` for the CLI, `shearfoil-serve` for the service:
#             SQLite, spdlog + fmt, Debian's compiled cpp-httplib + OpenSSL,
#             brotli, zlib) and curl for the health check; runs as a non-root
#             user.
#
# Build from the repository root:
#   docker build -f docker/Dockerfile -t shearfoil .
# The base image is a build argument, so a machine without registry access can
# use a local Debian 12 image (see docker/README.md):
#   buildah bud --format docker --build-arg BASE=localhost/bookworm-minbase -f docker/Dockerfile .
# (--format docker keeps HEALTHCHECK, which the OCI image format drops.)
ARG BASE=debian:bookworm-slim

# ------------------------------------------------------------------ build
FROM ${BASE} AS build
ARG DEBIAN_FRONTEND=noninteractive
WORKDIR /src
# The dependency layer depends only on the setup script, so source edits do
# not reinstall packages.
COPY scripts/setup.sh scripts/setup.sh
RUN SHEARFOIL_WITH_BROWSER=0 SHEARFOIL_WITH_PG_SERVER=0 bash scripts/setup.sh \
 && rm -rf /var/lib/apt/lists/* /var/cache/apt/archives/*.deb
# Only what the executable is built from (tests, build trees and node_modules
# stay out of the image).
COPY CMakeLists.txt ./
COPY solver solver
COPY server server
COPY schema schema
COPY web web
RUN cmake -S . -B /build -DCMAKE_BUILD_TYPE=Release \
          -DSHEARFOIL_BUILD_TESTS=OFF -DSHEARFOIL_BUILD_BENCH=OFF \
 && cmake --build /build -j"$(nproc)" --target shearfoil \
 && install -D -m 0755 /build/server/shearfoil /out/shearfoil \
 && install -D -m 0755 /build/server/shearfoil-serve /out/shearfoil-serve \
 && strip /out/shearfoil /out/shearfoil-serve \
 && /out/shearfoil --version

# ---------------------------------------------------------------- runtime
FROM ${BASE} AS runtime
ARG DEBIAN_FRONTEND=noninteractive
RUN apt-get update -q \
 && apt-get install -y -q --no-install-recommends \
      libsqlite3-0 libpq5 libspdlog1.10 libfmt9 libcpp-httplib0.11 libssl3 libbrotli1 zlib1g \
      libstdc++6 curl \
 && rm -rf /var/lib/apt/lists/* /var/cache/apt/archives/*.deb
RUN groupadd --system --gid 10001 shearfoil \
 && useradd --system --uid 10001 --gid shearfoil --home-dir /data --no-create-home \
            --shell /usr/sbin/nologin shearfoil \
 && mkdir -p /data && chown shearfoil:shearfoil /data && chmod 0750 /data
# `shearfoil serve` execs `shearfoil-serve` from the same directory.
COPY --from=build /out/shearfoil /out/shearfoil-serve /usr/local/bin/
# Fail the build here, not at start-up, if a shared library is missing.
RUN if ldd /usr/local/bin/shearfoil /usr/local/bin/shearfoil-serve | grep 'not found'; then exit 1; fi \
 && shearfoil --version

ENV SHEARFOIL_DB=/data/shearfoil.db \
    SHEARFOIL_BIND=0.0.0.0 \
    SHEARFOIL_PORT=8080
VOLUME ["/data"]
WORKDIR /data
USER shearfoil:shearfoil
EXPOSE 8080
# SIGTERM lets running jobs finish (up to the server's grace period) and
# requeues the rest; give `docker stop` at least that long (-t / stop_grace_period).
STOPSIGNAL SIGTERM
HEALTHCHECK --interval=30s --timeout=3s --start-period=10s --retries=3 \
  CMD curl -fsS -o /dev/null "http://127.0.0.1:${SHEARFOIL_PORT:-8080}/healthz" || exit 1
ENTRYPOINT ["shearfoil", "serve"]
