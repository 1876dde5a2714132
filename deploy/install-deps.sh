#!/usr/bin/env bash
# Installs every Debian 12 package that building, running and testing Pond need.
# Idempotent and quiet: packages already present are skipped, apt runs only when
# something is missing. Used by the README, by .ci/run and by deploy/Dockerfile.
#
#   deploy/install-deps.sh            build + run + test (default)
#   deploy/install-deps.sh runtime    only what the server needs at run time
#   deploy/install-deps.sh deploy     the container and scale-out tests' tools
#                                     (podman, runc, debootstrap, nginx), not in all
set -euo pipefail

profile="${1:-all}"

runtime=(
  libegl1 libegl-mesa0 libgl1-mesa-dri libgles2 libglvnd0
  libopengl0 libpng16-16 libboost-system1.74.0 ca-certificates
)
build=(
  build-essential cmake ninja-build pkg-config git
  libboost-dev libboost-system-dev nlohmann-json3-dev
  libpng-dev libegl-dev libgles-dev libgl-dev libopengl-dev catch2
)
test=(
  python3 python3-numpy python3-websockets python3-jsonschema python3-matplotlib curl chromium
  clang-14 libclang-rt-14-dev   # tests/fuzz/run.sh: libFuzzer, ASan, UBSan
)
deploy=(
  podman runc debootstrap nginx-light python3 python3-websockets python3-yaml curl
)

case "$profile" in
  runtime) want=("${runtime[@]}") ;;
  build)   want=("${runtime[@]}" "${build[@]}") ;;
  all)     want=("${runtime[@]}" "${build[@]}" "${test[@]}") ;;
  deploy)  want=("${deploy[@]}") ;;
  *) echo "usage: $0 [all|build|runtime|deploy]" >&2; exit 2 ;;
esac

missing=()
for p in "${want[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

# Node.js and npm drive the browser tests. A machine may already carry a
# Node.js build with npm inside it (which conflicts with Debian's npm package),
# so ask for Debian's only when there is no npm at all.
if [[ "$profile" == all ]] && ! command -v npm >/dev/null 2>&1; then
  missing+=(nodejs npm)
fi

if ((${#missing[@]})); then
  echo "install-deps: installing ${missing[*]}" >&2
  export DEBIAN_FRONTEND=noninteractive DEBCONF_NOWARNINGS=yes
  apt-get update -qq >/dev/null
  apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi
