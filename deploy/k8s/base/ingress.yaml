# deploy/k8s/base/ingress.yaml: ingress-nginx in front of the replicas, the same
# shape as deploy/nginx/pond.conf.
#   pond-by-name  /ws and /api/v1/ponds, hashed on the pond name (?pond=NAME)
#                 over a consistent ring: every viewer of a pond meets on the
#                 replica that holds it; a replica added or lost moves only
#                 the ponds on its arc. Per-pond REST calls add ?pond=NAME too.
#   pond          everything else (web client, /api/v1/render), spread evenly
# Add `host:` to both rules, and a tls: section, for a real hostname.
apiVersion: networking.k8s.io/v1
kind: Ingress
metadata:
  name: pond-by-name
  annotations:
    nginx.ingress.kubernetes.io/upstream-hash-by: "$arg_pond"
    # A viewer may stay for hours; the server pings within this.
    nginx.ingress.kubernetes.io/proxy-read-timeout: "3600"
    nginx.ingress.kubernetes.io/proxy-send-timeout: "3600"
spec:
  ingressClassName: nginx
  rules:
    - http:
        paths:
          - path: /ws
            pathType: Exact
            backend:
              service:
                name: pond-by-name
                port:
                  name: http
          - path: /api/v1/ponds
            pathType: Prefix
            backend:
              service:
                name: pond-by-name
                port:
                  name: http
---
apiVersion: networking.k8s.io/v1
kind: Ingress
metadata:
  name: pond
  annotations:
    nginx.ingress.kubernetes.io/proxy-body-size: 16m
    nginx.ingress.kubernetes.io/proxy-read-timeout: "60"
spec:
  ingressClassName: nginx
  rules:
    - http:
        paths:
          - path: /
            pathType: Prefix
            backend:
              service:
                name: pond
                port:
                  name: http
