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

volumes:
  shearfoil-data:
