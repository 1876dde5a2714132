# deploy/compose.yaml: Pond on one machine.
#   docker compose -f deploy/compose.yaml up -d --build            CPU backend, :8080
#   docker compose -f deploy/compose.yaml --profile gpu up -d pond-gpu   NVIDIA GPU, :8081
# The GPU service needs the NVIDIA container toolkit. Both run as the image's
# non-root user on a read-only root with a tmpfs /tmp, as in deploy/k8s/.
# podman: the `podman run` line of docs/deploy.md does the same by hand.

x-pond: &pond
  image: ${POND_IMAGE:-localhost/pond:latest}
  build:
    context: ..
    dockerfile: deploy/Dockerfile
    args:
      BASE_IMAGE: ${BASE_IMAGE:-debian:bookworm-slim}
  read_only: true
  tmpfs:
    - /tmp:size=256m
  cap_drop: [ALL]
  security_opt: ["no-new-privileges:true"]
  stop_signal: SIGTERM
  stop_grace_period: 10s
  restart: unless-stopped
  ulimits:
    nofile:
      soft: 65536
      hard: 65536

services:
  pond:
    <<: *pond
    environment:
      # cpu: without a GPU, `auto` would pick GL on llvmpipe, far slower (docs/deploy.md)
      POND_BACKEND: ${POND_BACKEND:-cpu}
      # The token, from deploy/.env (copy deploy/env.example). Unset, the server
      # makes one at start and logs the URL that carries it (compose logs pond).
      POND_TOKEN: ${POND_TOKEN:-}
    ports:
      - "${POND_PORT:-8080}:8080"

  pond-gpu:
    <<: *pond
    profiles: [gpu]
    environment:
      POND_BACKEND: gl
      POND_TOKEN: ${POND_TOKEN:-}
    ports:
      - "${POND_GPU_PORT:-8081}:8080"
    deploy:
      resources:
        reservations:
          devices:
            - driver: nvidia
              count: 1
              capabilities: [gpu]
