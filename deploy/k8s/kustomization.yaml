# kubectl apply -k deploy/k8s   (into the current namespace; add
# `namespace: NAME` here or pass -n). The Secret is created separately
# (secret.example.yaml) and is deliberately not listed.
apiVersion: kustomize.config.k8s.io/v1beta1
kind: Kustomization
resources:
  - configmap.yaml
  - deployment.yaml
  - service.yaml
  - pdb.yaml
  - hpa.yaml
images:
  - name: sightline/sightlined
    newTag: dev
