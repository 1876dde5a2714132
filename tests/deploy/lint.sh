#!/usr/bin/env bash
# tests/deploy/lint.sh: static checks of deploy/ that need no server, no
# image and no cluster: shellcheck of the scripts, yamllint, the kustomize
# overlays rendered and held to their promises (check_manifests.py), the
# compose file parsed, nginx -t of deploy/nginx/pond.conf, the Dockerfile's
# required lines. Tools that are missing are installed from Debian, except
# kubectl (Debian 12's kubernetes-client is 1.20): without it the kustomize
# checks are skipped, and the script says so.
set -euo pipefail

root=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
work=$(mktemp -d /tmp/pond-deploy-lint.XXXXXX)
trap 'rm -rf "$work"' EXIT
failed=0
ok() { printf 'ok %s\n' "$*"; }
bad() { printf 'FAIL %s\n' "$*"; failed=$((failed + 1)); }

"$root/deploy/install-deps.sh" deploy
for p in shellcheck yamllint; do
  command -v "$p" >/dev/null || { export DEBIAN_FRONTEND=noninteractive; apt-get install -y -qq --no-install-recommends "$p" >/dev/null; }
done

cd "$root"
scripts=(deploy/install-deps.sh deploy/test-container.sh deploy/image/healthcheck.sh tests/deploy/*.sh)
if shellcheck "${scripts[@]}"; then ok "shellcheck: ${#scripts[@]} scripts"; else bad "shellcheck"; fi

yaml_files=(deploy/compose.yaml deploy/k8s/*/*.yaml)
if yamllint -d '{extends: default, rules: {line-length: {max: 120}, document-start: disable, comments: {min-spaces-from-content: 1}}}' \
    "${yaml_files[@]}"; then ok "yamllint: ${#yaml_files[@]} files"; else bad "yamllint"; fi

if command -v kubectl >/dev/null; then
  if kubectl kustomize deploy/k8s/base >"$work/base.yaml" && kubectl kustomize deploy/k8s/gpu >"$work/gpu.yaml"; then
    ok "kustomize: base and gpu render"
  else bad "kustomize"; fi
  if /usr/bin/python3 tests/deploy/check_manifests.py "$work/base.yaml" "$work/gpu.yaml" deploy/compose.yaml; then
    ok "manifests hold their promises"
  else bad "manifests"; fi
else
  echo "skip kustomize and manifest checks: no kubectl on this machine"
fi

if /usr/bin/python3 - deploy/compose.yaml <<'PY'
import sys, yaml
c = yaml.safe_load(open(sys.argv[1]))
assert set(c["services"]) == {"pond", "pond-gpu"}, c["services"].keys()
PY
then ok "compose.yaml parses"; else bad "compose.yaml"; fi

# nginx -t of pond.conf as an http{} include, in a throwaway prefix.
mkdir -p "$work/conf" "$work/logs"
cp deploy/nginx/pond.conf deploy/nginx/pond-backends.conf "$work/conf/"
printf 'pid %s/nginx.pid;\nerror_log %s/error.log;\nevents {}\nhttp { access_log off; include pond.conf; }\n' \
  "$work" "$work" >"$work/conf/nginx.conf"
if "$(command -v nginx || echo /usr/sbin/nginx)" -t -q -p "$work" -c "$work/conf/nginx.conf"; then
  ok "nginx -t deploy/nginx/pond.conf"
else bad "nginx -t"; fi

df=deploy/Dockerfile
need=('^ARG BASE_IMAGE=debian:bookworm-slim' '^FROM \$\{BASE_IMAGE\} AS build-deps' '^FROM \$\{BASE_IMAGE\} AS runtime'
  'install-deps build' 'install-deps runtime' '^USER 10001' '^EXPOSE 8080' '^HEALTHCHECK .*pond-healthcheck'
  '^ENTRYPOINT \["' '^CMD \["serve", "--listen", "0.0.0.0:8080", "--web", "/opt/pond/web"\]'
  'NVIDIA_DRIVER_CAPABILITIES=graphics,compute,utility' 'NVIDIA_VISIBLE_DEVICES=all' 'egl_vendor.d/10_nvidia.json'
  'POND_BUILD_TESTS=OFF')
missing=()
for re in "${need[@]}"; do grep -Eq "$re" "$df" || missing+=("$re"); done
if ((${#missing[@]} == 0)); then ok "Dockerfile has its ${#need[@]} required lines"; else bad "Dockerfile lacks: ${missing[*]}"; fi
if /usr/bin/python3 -c 'import json, sys; d = json.load(open(sys.argv[1])); assert d["ICD"]["library_path"] == "libEGL_nvidia.so.0"' \
    deploy/image/10_nvidia.json; then ok "10_nvidia.json"; else bad "10_nvidia.json"; fi

for f in tests/deploy/*.py; do
  /usr/bin/python3 -m py_compile "$f" || bad "py_compile $f"
done
ok "python compiles"

echo "lint: $failed failed"
((failed == 0))
