# deploy/k8s/base/service.yaml: two Services over the same pods. ingress-nginx
# keeps its balancing (upstream-hash-by) per Service port, so the pond-sharded
# paths need a Service of their own: `pond-by-name` (hashed on ?pond=, see
# ingress.yaml) and `pond` (web client, REST renders, spread evenly).
apiVersion: v1
kind: Service
metadata:
  name: pond
spec:
  selector:
    app.kubernetes.io/name: pond
    app.kubernetes.io/component: server
  ports:
    - name: http
      port: 80
      targetPort: http
---
apiVersion: v1
kind: Service
metadata:
  name: pond-by-name
spec:
  selector:
    app.kubernetes.io/name: pond
    app.kubernetes.io/component: server
  ports:
    - name: http
      port: 80
      targetPort: http
