# deploy/k8s/base: Pond on CPU nodes (the CPU backend).
#   kubectl apply -k deploy/k8s/base        (the GPU variant: deploy/k8s/gpu)
# Set the image pushed by your registry here or with `kustomize edit set image`.
apiVersion: kustomize.config.k8s.io/v1beta1
kind: Kustomization
labels:
  - pairs:
      app.kubernetes.io/name: pond
      app.kubernetes.io/part-of: pond
    includeSelectors: false
resources:
  - deployment.yaml
  - service.yaml
  - ingress.yaml
  - hpa.yaml
  - pdb.yaml
images:
  - name: pond
    newName: registry.example.com/pond
    newTag: "0.1.0"
