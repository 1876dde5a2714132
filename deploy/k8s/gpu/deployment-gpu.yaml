# deploy/k8s/gpu/deployment-gpu.yaml: one GPU per replica, on GPU nodes only.
apiVersion: apps/v1
kind: Deployment
metadata:
  name: pond
spec:
  template:
    spec:
      # Where the nvidia runtime is not the node's default (GPU operator with
      # containerd), uncomment: the RuntimeClass it installs is "nvidia".
      # runtimeClassName: nvidia
      nodeSelector:
        nvidia.com/gpu.present: "true"
      tolerations:
        - key: nvidia.com/gpu
          operator: Exists
          effect: NoSchedule
      containers:
        - name: pond
          env:
            - name: POND_BACKEND
              value: gl
          resources:
            requests:
              cpu: "1"
              memory: 1Gi
            limits:
              cpu: "2"
              memory: 4Gi
              nvidia.com/gpu: 1
