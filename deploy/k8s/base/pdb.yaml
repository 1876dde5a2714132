# deploy/k8s/base/pdb.yaml: a node drain takes one replica at a time, so only
# one replica's ponds move at once.
apiVersion: policy/v1
kind: PodDisruptionBudget
metadata:
  name: pond
spec:
  maxUnavailable: 1
  selector:
    matchLabels:
      app.kubernetes.io/name: pond
      app.kubernetes.io/component: server
