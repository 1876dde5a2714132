#!/usr/bin/python3
"""check_manifests.py: holds the rendered k8s manifests and compose file to
what docs/deploy.md promises. Reads `kubectl kustomize` output of the base and
gpu overlays and deploy/compose.yaml; prints `ok`/`FAIL` lines and exits 1 on
any failure.

  check_manifests.py BASE.yaml GPU.yaml deploy/compose.yaml
"""
import sys

import yaml

failures = 0


def check(what, ok):
    global failures
    print(f"{'ok' if ok else 'FAIL'} {what}")
    failures += not ok


def by_kind(path):
    with open(path) as f:
        docs = [d for d in yaml.safe_load_all(f) if d]
    out = {}
    for d in docs:
        out.setdefault(d["kind"], []).append(d)
    return out


def server(docs):
    (dep,) = docs["Deployment"]
    pod = dep["spec"]["template"]["spec"]
    (c,) = pod["containers"]
    return dep, pod, c


def check_common(name, docs):
    dep, pod, c = server(docs)
    check(f"{name}: readiness probe GET /readyz", c["readinessProbe"]["httpGet"]["path"] == "/readyz")
    check(f"{name}: liveness probe GET /livez", c["livenessProbe"]["httpGet"]["path"] == "/livez")
    res = c.get("resources", {})
    check(f"{name}: cpu and memory requests and limits",
          all(k in res.get(w, {}) for w in ("requests", "limits") for k in ("cpu", "memory")))
    sc, psc = c.get("securityContext", {}), pod.get("securityContext", {})
    check(f"{name}: non-root (runAsNonRoot, uid 10001)",
          psc.get("runAsNonRoot") is True and psc.get("runAsUser") == 10001)
    check(f"{name}: readOnlyRootFilesystem, no privilege escalation, capabilities dropped",
          sc.get("readOnlyRootFilesystem") is True and sc.get("allowPrivilegeEscalation") is False
          and sc.get("capabilities", {}).get("drop") == ["ALL"])
    tmp = [m for m in c.get("volumeMounts", []) if m["mountPath"] == "/tmp"]
    vols = {v["name"]: v for v in pod.get("volumes", [])}
    check(f"{name}: /tmp is an emptyDir", len(tmp) == 1 and "emptyDir" in vols.get(tmp[0]["name"], {}))
    ports = {p["name"]: p["containerPort"] for p in c["ports"]}
    check(f"{name}: container port 8080 named http", ports.get("http") == 8080)
    pre = c.get("lifecycle", {}).get("preStop", {}).get("exec", {}).get("command", [])
    pre_s = int(pre[1]) if len(pre) == 2 and pre[0] == "sleep" else 0
    grace = pod.get("terminationGracePeriodSeconds", 30)
    check(f"{name}: termination grace {grace} s covers preStop {pre_s} s + the server's 4.5 s",
          grace >= pre_s + 5)
    ings = {i["metadata"]["name"]: i for i in docs["Ingress"]}
    hashed = ings.get("pond-by-name", {})
    ann = hashed.get("metadata", {}).get("annotations", {})
    check(f"{name}: Ingress pond-by-name hashes on $arg_pond",
          ann.get("nginx.ingress.kubernetes.io/upstream-hash-by") == "$arg_pond")
    paths = [p["path"] for r in hashed["spec"]["rules"] for p in r["http"]["paths"]]
    backends = {p["backend"]["service"]["name"] for r in hashed["spec"]["rules"] for p in r["http"]["paths"]}
    check(f"{name}: /ws goes through the hashed Ingress to its own Service",
          "/ws" in paths and backends == {"pond-by-name"})
    other = [i for n, i in ings.items() if n != "pond-by-name"]
    check(f"{name}: no other Ingress hashes, none shares the hashed Service",
          all("nginx.ingress.kubernetes.io/upstream-hash-by" not in i["metadata"].get("annotations", {})
              and all(p["backend"]["service"]["name"] != "pond-by-name"
                      for r in i["spec"]["rules"] for p in r["http"]["paths"]) for i in other))
    services = {s["metadata"]["name"]: s for s in docs["Service"]}
    sel = dep["spec"]["selector"]["matchLabels"]
    check(f"{name}: both Services select the Deployment's pods",
          {"pond", "pond-by-name"} <= set(services)
          and all(s["spec"]["selector"] == sel for s in services.values()))
    env = {e["name"]: e for e in c.get("env", [])}
    ref = env.get("POND_TOKEN", {}).get("valueFrom", {}).get("secretKeyRef", {})
    check(f"{name}: POND_TOKEN from a Secret (pond-token, key token), not optional",
          ref.get("name") == "pond-token" and ref.get("key") == "token" and not ref.get("optional", False))
    check(f"{name}: the server is not told --no-auth", "--no-auth" not in c.get("args", []))
    (hpa,) = docs["HorizontalPodAutoscaler"]
    check(f"{name}: HPA scales the Deployment",
          hpa["spec"]["scaleTargetRef"]["name"] == dep["metadata"]["name"]
          and hpa["spec"]["minReplicas"] <= hpa["spec"]["maxReplicas"])


def main():
    base, gpu = by_kind(sys.argv[1]), by_kind(sys.argv[2])
    check_common("base", base)
    check_common("gpu", gpu)
    _, pod, c = server(base)
    check("base: no GPU asked for", "nvidia.com/gpu" not in c["resources"].get("limits", {}))
    _, pod, c = server(gpu)
    check("gpu: nvidia.com/gpu limit 1", c["resources"]["limits"].get("nvidia.com/gpu") == 1)
    check("gpu: nodeSelector for GPU nodes", bool(pod.get("nodeSelector")))
    with open(sys.argv[3]) as f:
        compose = yaml.safe_load(f)
    gpu_svc = compose["services"]["pond-gpu"]
    devs = gpu_svc["deploy"]["resources"]["reservations"]["devices"]
    check("compose: pond-gpu reserves an nvidia device, in profile gpu",
          devs[0]["driver"] == "nvidia" and "gpu" in devs[0]["capabilities"] and gpu_svc["profiles"] == ["gpu"])
    check("compose: pond has no profile (starts by default)", "profiles" not in compose["services"]["pond"])
    check("compose: both services take POND_TOKEN from the environment (.env)",
          all(compose["services"][n]["environment"].get("POND_TOKEN") == "${POND_TOKEN:-}" for n in ("pond", "pond-gpu")))
    print(f"check_manifests: {failures} failed")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
