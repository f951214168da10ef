# shearfoil as one service: `docker compose -p shearfoil -f docker/compose.yaml up -d --build`
# from the repository root, then open http://localhost:8080/.
# The job database lives in the named volume shearfoil-data (/data in the
# container), so jobs and results survive a restart or an image upgrade.

services:
  shearfoil:
    build:
      context: ..
      dockerfile: docker/Dockerfile
      args:
        BASE: debian:bookworm-slim
    image: shearfoil:latest
    ports:
      - "8080:8080"
    environment:
      SHEARFOIL_DB: /data/shearfoil.db
      SHEARFOIL_BIND: 0.0.0.0
      SHEARFOIL_PORT: "8080"
      SPDLOG_LEVEL: info
      # Set a token to require `Authorization: Bearer …` on every mutating request.
      # SHEARFOIL_API_TOKEN: change-me
    volumes:
      - shearfoil-data:/data
    restart: unless-stopped
    # SIGTERM: the server stops accepting, lets running jobs finish, requeues
    # the rest and exits 0; give it time before the engine sends SIGKILL.
    stop_grace_period: 30s
    healthcheck:
      test: ["CMD", "curl", "-fsS", "-o", "/dev/null", "http://127.0.0.1:8080/healthz"]
      interval: 30s
      timeout: 3s
      start_period: 10s
      retries: 3
    read_only: true
    tmpfs:
      - /tmp
    security_opt:
      - no-new-privileges:true

# ---------------------------------------------------------------------------
# Profile `scale`: the same API on PostgreSQL, with workers that scale out.
#   docker compose -p shearfoil -f docker/compose.yaml --profile scale up -d --build \
#     --scale worker=4 postgres api worker
# The API (port 8081) runs no solver threads; each worker container runs two
# and claims jobs from PostgreSQL. Workers on other hosts only need the URI
# (docker/README.md). The default `shearfoil` service above is unaffected.
  postgres:
    profiles: ["scale"]
    image: postgres:15
    environment:
      POSTGRES_USER: shearfoil
      POSTGRES_DB: shearfoil
      # Change it; every shearfoil process reads it from the URI (or PGPASSWORD).
      POSTGRES_PASSWORD: shearfoil-change-me
    volumes:
      - shearfoil-pg:/var/lib/postgresql/data
    restart: unless-stopped
    healthcheck:
      test: ["CMD", "pg_isready", "-U", "shearfoil", "-d", "shearfoil"]
      interval: 5s
      timeout: 3s
      retries: 10

  api:
    profiles: ["scale"]
    image: shearfoil:latest
    build:
      context: ..
      dockerfile: docker/Dockerfile
      args:
        BASE: debian:bookworm-slim
    command: ["--workers", "0"]
    ports:
      - "8081:8080"
    environment:
      SHEARFOIL_DB: postgresql://shearfoil:shearfoil-change-me@postgres:5432/shearfoil
      SHEARFOIL_BIND: 0.0.0.0
      SHEARFOIL_PORT: "8080"
      SHEARFOIL_DB_POOL: "8"
      SPDLOG_LEVEL: info
    depends_on:
      postgres:
        condition: service_healthy
    restart: unless-stopped
    stop_grace_period: 30s
    healthcheck:
      test: ["CMD", "curl", "-fsS", "-o", "/dev/null", "http://127.0.0.1:8080/readyz"]
      interval: 15s
      timeout: 3s
      start_period: 10s
      retries: 3
    read_only: true
    tmpfs:
      - /tmp
    security_opt:
      - no-new-privileges:true

  worker:
    profiles: ["scale"]
    image: shearfoil:latest
    entrypoint: ["shearfoil", "worker"]
    environment:
      SHEARFOIL_DB: postgresql://shearfoil:shearfoil-change-me@postgres:5432/shearfoil
      SHEARFOIL_WORKERS: "2"
      SHEARFOIL_DB_POOL: "4"
      SPDLOG_LEVEL: info
    depends_on:
      postgres:
        condition: service_healthy
    restart: unless-stopped
    # SIGTERM: running jobs finish within the grace period or go back to the queue.
    stop_grace_period: 30s
    # A worker has no HTTP port: its liveness is its heartbeat row, listed as
    # shearfoil_process_* in /metrics of every API server.
    healthcheck:
      disable: true
    read_only: true
    tmpfs:
      - /tmp
    security_opt:
      - no-new-privileges:true

volumes:
  shearfoil-data:
  shearfoil-pg:
