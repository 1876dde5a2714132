#!/usr/bin/env bash
# tests/deploy/scaleout.sh: several `pond serve` replicas on loopback ports
# behind Debian's nginx running deploy/nginx/pond.conf as it is (hash
# $arg_pond consistent, WebSocket upgrades proxied), the shape of the k8s
# Ingress. Checks (tests/deploy/scaleout_check.py): viewers of one pond meet on
# one replica, ponds spread over replicas, and losing a replica moves only its
# ponds. Also renders a PNG through the proxy.
#
#   tests/deploy/scaleout.sh                  (as root; installs nginx if missing)
#
# Environment: POND_BIN (default build/release/cli/pond, built if missing),
# POND_REPLICAS (3), POND_BACKEND (cpu: three llvmpipe contexts on two cores
# would only measure contention). Everything runs on 127.0.0.1 and stops by itself.
set -euo pipefail

root=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
replicas=${POND_REPLICAS:-3}
backend=${POND_BACKEND:-cpu}
py=/usr/bin/python3
work=$(mktemp -d /tmp/pond-scaleout.XXXXXX)
pids=()

say() { printf 'scaleout: %s\n' "$*"; }
fail() { printf 'scaleout: FAIL: %s\n' "$*" >&2; exit 1; }

cleanup() {
  local rc=$? pid
  for pid in "${pids[@]}"; do kill -TERM "$pid" 2>/dev/null || true; done
  for pid in "${pids[@]}"; do
    for _ in $(seq 1 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
    kill -KILL "$pid" 2>/dev/null || true
  done
  if ((rc != 0)); then
    for f in "$work"/*.log; do
      [[ -e "$f" ]] || continue
      echo "--- $(basename "$f") (last 15 lines) ---" >&2
      tail -15 "$f" >&2
    done
  fi
  rm -rf "$work"
}
trap cleanup EXIT
trap 'exit 130' INT TERM

"$root/deploy/install-deps.sh" deploy
nginx_bin=$(command -v nginx || echo /usr/sbin/nginx)

pond=${POND_BIN:-$root/build/release/cli/pond}
if [[ ! -x "$pond" ]]; then
  say "building $pond (Release, tests off)"
  cmake -S "$root" -B "$root/build/release" -G Ninja -DCMAKE_BUILD_TYPE=Release -DPOND_BUILD_TESTS=OFF >/dev/null
  ninja -C "$root/build/release" >/dev/null
fi

# Free loopback ports: one for nginx, one per replica.
mapfile -t ports < <("$py" - "$((replicas + 1))" <<'EOF'
import socket, sys
socks = [socket.socket() for _ in range(int(sys.argv[1]))]
for s in socks:
    s.bind(("127.0.0.1", 0))
for s in socks:
    print(s.getsockname()[1])
EOF
)
proxy_port=${ports[0]}
backends=()
for ((i = 1; i <= replicas; i++)); do
  port=${ports[$i]}
  "$pond" serve --listen "127.0.0.1:$port" --backend "$backend" >"$work/replica-$port.log" 2>&1 &
  pids+=("$!")
  backends+=("127.0.0.1:$port=$!")
done

# nginx: deploy/nginx/pond.conf unchanged but for its listen port, with this
# run's replicas as pond-backends.conf, inside a throwaway prefix.
mkdir -p "$work/conf" "$work/logs" "$work/tmp"
sed "s/^\(\s*listen\) 8080;/\1 127.0.0.1:$proxy_port;/" "$root/deploy/nginx/pond.conf" >"$work/conf/pond.conf"
grep -q "listen 127.0.0.1:$proxy_port;" "$work/conf/pond.conf" || fail "no 'listen 8080;' line in deploy/nginx/pond.conf"
for b in "${backends[@]}"; do
  echo "server ${b%%=*} max_fails=1 fail_timeout=10s;"
done >"$work/conf/pond-backends.conf"
cat >"$work/conf/nginx.conf" <<EOF
worker_processes 1;
pid $work/nginx.pid;
error_log $work/nginx-error.log warn;
events { worker_connections 512; }
http {
    access_log $work/nginx-access.log;
    client_body_temp_path $work/tmp/body;
    proxy_temp_path $work/tmp/proxy;
    fastcgi_temp_path $work/tmp/fastcgi;
    uwsgi_temp_path $work/tmp/uwsgi;
    scgi_temp_path $work/tmp/scgi;
    # Test only: name the replica that answered (it would leak addresses in production).
    add_header X-Pond-Upstream \$upstream_addr always;
    include pond.conf;
}
EOF
"$nginx_bin" -t -q -p "$work" -c "$work/conf/nginx.conf" 2>"$work/nginx-t.log" \
  || { cat "$work/nginx-t.log" >&2; fail "nginx -t"; }
"$nginx_bin" -p "$work" -c "$work/conf/nginx.conf" -g 'daemon off;' >"$work/nginx.log" 2>&1 &
pids+=("$!")

wait_ready() {
  local url=$1
  for _ in $(seq 1 300); do
    curl -fsS -o /dev/null --max-time 2 "$url" 2>/dev/null && return 0
    sleep 0.1
  done
  fail "$url not ready within 30 s"
}
for b in "${backends[@]}"; do wait_ready "http://${b%%=*}/readyz"; done
wait_ready "http://127.0.0.1:$proxy_port/readyz"
say "$replicas replicas (${backends[*]%%=*}) behind nginx on 127.0.0.1:$proxy_port"

curl -fsS --max-time 60 -o "$work/frame.png" "http://127.0.0.1:$proxy_port/api/v1/render?grid=64&format=png" \
  || fail "REST render through nginx"
[[ "$(head -c 8 "$work/frame.png" | od -An -tx1 | tr -d ' \n')" == 89504e470d0a1a0a ]] \
  || fail "REST render through nginx is not a PNG"
say "REST render through nginx: PNG, $(stat -c %s "$work/frame.png") bytes"

args=()
for b in "${backends[@]}"; do args+=(--backend "$b"); done
timeout 120 "$py" "$root/tests/deploy/scaleout_check.py" --proxy "http://127.0.0.1:$proxy_port" "${args[@]}"
