# deploy/k8s/base/hpa.yaml: replicas follow CPU (rendering is CPU-bound on
# llvmpipe and the CPU backend). Scaling changes the hash ring: the ponds on a
# new replica's arc go there for new viewers while their open WebSockets stay
# where they are, so scale slowly and scale down more slowly still.
apiVersion: autoscaling/v2
kind: HorizontalPodAutoscaler
metadata:
  name: pond
spec:
  scaleTargetRef:
    apiVersion: apps/v1
    kind: Deployment
    name: pond
  minReplicas: 2
  maxReplicas: 10
  metrics:
    - type: Resource
      resource:
        name: cpu
        target:
          type: Utilization
          averageUtilization: 70
  behavior:
    scaleUp:
      stabilizationWindowSeconds: 60
      policies:
        - type: Pods
          value: 1
          periodSeconds: 120
    scaleDown:
      stabilizationWindowSeconds: 600
      policies:
        - type: Pods
          value: 1
          periodSeconds: 300
