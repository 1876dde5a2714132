#!/usr/bin/env bash
# deploy/test-container.sh: builds the Pond image with podman the way
# /work/shared/docs/CONTAINERS.md says, runs it as k8s would (read-only root,
# tmpfs /tmp, no capabilities), and checks that it serves: /readyz, a PNG over
# REST, a frame over WebSocket, the image's HEALTHCHECK; then that SIGTERM
# (`podman stop -t 10`) ends it with exit code 0 within 5 s. Prints what it
# measured: build time, image size, time to ready, stop time.
#
#   deploy/test-container.sh            (as root; .ci/run calls it)
#
# Environment: POND_IMAGE (localhost/pond:test), POND_TEST_PORT (a free port),
# POND_BUILD_TIMEOUT (1800 s), POND_DOCKERFILE (deploy/Dockerfile). The
# container is always removed; the image and the base image are kept so the
# next run builds from cache.
set -euo pipefail

root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
image=${POND_IMAGE:-localhost/pond:test}
base=localhost/debian:bookworm-slim
name="pond-test-$$"
work=$(mktemp -d /tmp/pond-container-test.XXXXXX)
py=/usr/bin/python3

say() { printf 'test-container: %s\n' "$*"; }
fail() { printf 'test-container: FAIL: %s\n' "$*" >&2; exit 1; }
now() { printf '%s' "$EPOCHREALTIME"; }
since() { awk -v a="$1" -v b="$EPOCHREALTIME" 'BEGIN { printf "%.2f", b - a }'; }

cleanup() {
  local rc=$?
  if podman container exists "$name" 2>/dev/null; then
    if ((rc != 0)); then
      echo "--- container log (last 40 lines) ---" >&2
      podman logs --tail 40 "$name" >&2 2>&1 || true
      [[ -s "$work/podman.log" ]] && { echo "--- podman ---" >&2; tail -20 "$work/podman.log" >&2; }
    fi
    podman rm -f -t 0 "$name" >/dev/null 2>&1 || true
  fi
  rm -rf "$work"
}
trap cleanup EXIT
trap 'exit 130' INT TERM

((EUID == 0)) || fail "run as root (podman builds with chroot isolation, apt installs)"
"$root/deploy/install-deps.sh" deploy

# --- base image: Debian 12 from debootstrap, slimmed like debian:bookworm-slim
if ! podman image exists "$base"; then
  say "bootstrapping $base (debootstrap minbase, about 40 s)"
  rootfs="$work/rootfs"
  debootstrap --variant=minbase bookworm "$rootfs" >"$work/debootstrap.log" 2>&1 \
    || { tail -20 "$work/debootstrap.log" >&2; fail "debootstrap"; }
  # What the official slim image leaves out, now and for later installs.
  cat >"$rootfs/etc/dpkg/dpkg.cfg.d/docker-slim" <<'EOF'
path-exclude /usr/share/doc/*
path-include /usr/share/doc/*/copyright
path-exclude /usr/share/man/*
path-exclude /usr/share/info/*
path-exclude /usr/share/lintian/*
path-exclude /usr/share/locale/*
path-include /usr/share/locale/locale.alias
EOF
  find "$rootfs/usr/share/doc" -mindepth 1 -not -name copyright -not -type d -delete
  find "$rootfs/usr/share/locale" -mindepth 1 -not -name locale.alias -not -type d -delete
  rm -rf "$rootfs"/usr/share/man/* "$rootfs"/usr/share/info/* \
    "$rootfs"/var/cache/apt/archives/*.deb "$rootfs"/var/cache/apt/*.bin \
    "$rootfs"/var/lib/apt/lists/* "$rootfs"/var/log/*.log "$rootfs"/var/log/apt/*
  tar -C "$rootfs" -c . | podman import --quiet - "$base" >/dev/null
  rm -rf "$rootfs"
fi

# --- build
old_id=$(podman image inspect --format '{{.Id}}' "$image" 2>/dev/null || true)
say "building $image (the build log is shown on failure)"
t0=$(now)
if ! timeout "${POND_BUILD_TIMEOUT:-1800}" \
    podman build --isolation chroot --format docker --build-arg "BASE_IMAGE=$base" \
      -t "$image" -f "${POND_DOCKERFILE:-$root/deploy/Dockerfile}" "$root" >"$work/build.log" 2>&1; then
  tail -40 "$work/build.log" >&2
  fail "podman build"
fi
build_s=$(since "$t0")
new_id=$(podman image inspect --format '{{.Id}}' "$image")
# The image this build replaced is now untagged: remove it (only that one).
if [[ -n "$old_id" && "$old_id" != "$new_id" ]]; then
  podman rmi "$old_id" >/dev/null 2>&1 || true
fi
size_bytes=$(podman image inspect --format '{{.Size}}' "$image")
size_mb=$(awk -v b="$size_bytes" 'BEGIN { printf "%.0f", b / 1e6 }')

# --- run, as CONTAINERS.md says, plus the k8s pod's restrictions. podman's own
# complaints (no systemd here to time the health check) go to podman.log,
# shown on failure.
port=${POND_TEST_PORT:-$("$py" -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')}
base_url="http://127.0.0.1:$port"
# As the image runs it: on 0.0.0.0, so a token is required (given here, as
# the manifests give it from a Secret or .env).
token=$("$py" -c 'import secrets; print(secrets.token_hex(16))')
auth=(-H "Authorization: Bearer $token")
t0=$(now)
podman run -d --name "$name" --runtime runc --cgroup-manager cgroupfs \
  --ulimit nofile=1024:1024 --ulimit nproc=1024:1024 --network host \
  --read-only --tmpfs /tmp:rw,size=64m,mode=1777 --cap-drop ALL --security-opt no-new-privileges \
  -e "POND_PORT=$port" -e "POND_TOKEN=$token" \
  "$image" serve --listen "0.0.0.0:$port" --web /opt/pond/web >/dev/null 2>>"$work/podman.log"

ready=""
for _ in $(seq 1 300); do
  if curl -fsS -o /dev/null --max-time 2 "$base_url/readyz" 2>/dev/null; then ready=1; break; fi
  [[ "$(podman inspect --format '{{.State.Running}}' "$name")" == true ]] \
    || fail "container exited before /readyz (exit code $(podman inspect --format '{{.State.ExitCode}}' "$name"))"
  sleep 0.1
done
[[ -n "$ready" ]] || fail "/readyz not 200 within 30 s"
ready_s=$(since "$t0")
say "ready on $base_url after $ready_s s"

curl -fsS -o /dev/null --max-time 5 "$base_url/livez" || fail "/livez"

# --- the token: none, 401; the page and the probes stay open
code=$(curl -sS -o /dev/null -w '%{http_code}' --max-time 10 "$base_url/api/v1/render?grid=8")
[[ "$code" == 401 ]] || fail "GET /api/v1/render without the token: $code, not 401"
code=$(curl -sS -o /dev/null -w '%{http_code}' --max-time 10 "$base_url/")
[[ "$code" == 200 ]] || fail "GET / (the page): $code, not 200"
logs=$(podman logs "$name" 2>&1)
[[ "$logs" == *"token on"* ]] || fail "the server's log does not say the token is on"
say "token: 401 without it on /api/v1/render, the page open"

# --- one frame over REST
curl -fsS "${auth[@]}" --max-time 60 -o "$work/frame.png" "$base_url/api/v1/render?grid=64&format=png" \
  || fail "GET /api/v1/render?grid=64&format=png"
sig=$(head -c 8 "$work/frame.png" | od -An -tx1 | tr -d ' \n')
[[ "$sig" == 89504e470d0a1a0a ]] || fail "REST render is not a PNG (starts $sig)"
rest_bytes=$(stat -c %s "$work/frame.png")
say "REST frame: PNG, $rest_bytes bytes"

# --- one frame over WebSocket
ws_line=$("$py" "$root/tests/deploy/ws_frame.py" --frames 1 --timeout 30 \
  "ws://127.0.0.1:$port/ws?pond=container-test&token=$token") || fail "WebSocket frame"
say "WebSocket frame: $ws_line"

# --- the image's HEALTHCHECK, run once by hand (no systemd timer here)
if podman healthcheck run "$name" >>"$work/podman.log" 2>&1; then
  health=healthy
else
  fail "HEALTHCHECK (podman healthcheck run) reports unhealthy"
fi

# --- SIGTERM: clean exit, fast
t0=$(now)
podman stop -t 10 "$name" >/dev/null 2>>"$work/podman.log"
stop_s=$(since "$t0")
exit_code=$(podman inspect --format '{{.State.ExitCode}}' "$name")
((exit_code == 0)) || fail "exit code $exit_code after SIGTERM (stopped in $stop_s s)"
awk -v s="$stop_s" 'BEGIN { exit !(s < 5) }' || fail "stop took $stop_s s (limit 5 s)"

echo "test-container: measured"
printf '  %-16s %s s\n' "build time" "$build_s"
printf '  %-16s %s MB (%s bytes)\n' "image size" "$size_mb" "$size_bytes"
printf '  %-16s %s s\n' "time to ready" "$ready_s"
printf '  %-16s %s s, exit code %s\n' "stop (SIGTERM)" "$stop_s" "$exit_code"
printf '  %-16s %s\n' "healthcheck" "$health"
echo "test-container: PASS"
