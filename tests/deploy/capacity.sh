#!/usr/bin/env bash
# tests/deploy/capacity.sh: what one replica holds. Starts one `pond serve` on
# a free loopback port, runs tests/deploy/capacity.py against it (ponds x
# viewers at 30 fps, ponds kept moving by impulses), stops it with SIGTERM.
# Prints the machine's load beside the figures: on a shared machine they are
# lower bounds.
#
#   tests/deploy/capacity.sh [--scene '{"grid": 128}'] [--seconds 10] [CASES...]
#
# CASES default to 1x1 1x16 1x64 2x1 2x16 4x1 8x1. Environment: POND_BIN
# (build/release/cli/pond), POND_BACKEND (cpu).
set -euo pipefail

root=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
pond=${POND_BIN:-$root/build/release/cli/pond}
backend=${POND_BACKEND:-cpu}
py=/usr/bin/python3
[[ -x "$pond" ]] || { echo "capacity: no $pond (build it, or set POND_BIN)" >&2; exit 1; }
log=$(mktemp /tmp/pond-capacity.XXXXXX)

port=$("$py" -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
"$pond" serve --listen "127.0.0.1:$port" --backend "$backend" >"$log" 2>&1 &
server=$!
trap 'kill -TERM "$server" 2>/dev/null || true; wait "$server" 2>/dev/null || true; rm -f "$log"' EXIT

for _ in $(seq 1 100); do
  curl -fsS -o /dev/null --max-time 2 "http://127.0.0.1:$port/readyz" 2>/dev/null && break
  sleep 0.1
done
echo "capacity: $(curl -fsS "http://127.0.0.1:$port/readyz"), $(nproc) cores, load $(cut -d' ' -f1-3 /proc/loadavg)"

args=() cases=()
while (($#)); do
  case "$1" in
    --*) args+=("$1" "$2"); shift 2 ;;
    *) cases+=("$1"); shift ;;
  esac
done
((${#cases[@]})) || cases=(1x1 1x16 1x64 2x1 2x16 4x1 8x1)
timeout 900 "$py" "$root/tests/deploy/capacity.py" --url "ws://127.0.0.1:$port" --pid "$server" \
  "${args[@]}" "${cases[@]}"
echo "capacity: load after $(cut -d' ' -f1-3 /proc/loadavg)"
