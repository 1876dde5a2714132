# deploy/k8s/gpu: the base on NVIDIA nodes, one GPU per replica (the GL backend
# through EGL's device platform). Needs the NVIDIA device plugin (or GPU
# operator) on the cluster; the image already asks for the `graphics`
# capability and carries glvnd's vendor file for libEGL_nvidia.
#   kubectl apply -k deploy/k8s/gpu
apiVersion: kustomize.config.k8s.io/v1beta1
kind: Kustomization
resources:
  - ../base
patches:
  - path: deployment-gpu.yaml
  - path: hpa-gpu.yaml
