#!/bin/bash
# healthcheck.sh: the image's HEALTHCHECK. GET /livez on the local server with
# bash's /dev/tcp, so the runtime image needs no curl. Port: $POND_PORT (8080).
set -u
port="${POND_PORT:-8080}"
exec 3<>"/dev/tcp/127.0.0.1/${port}" || exit 1
printf 'GET /livez HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n' >&3
IFS= read -r -t 2 status <&3 || exit 1
[[ "$status" == "HTTP/1."?" 200"* ]]
