# deploy/k8s/gpu/hpa-gpu.yaml: CPU stays the signal (encoding PNGs is CPU work
# even when the GPU renders); the ceiling is the GPUs the cluster has.
apiVersion: autoscaling/v2
kind: HorizontalPodAutoscaler
metadata:
  name: pond
spec:
  minReplicas: 1
  maxReplicas: 4
