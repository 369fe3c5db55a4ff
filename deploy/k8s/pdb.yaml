# Voluntary disruptions (node drains) leave at least two replicas serving.
apiVersion: policy/v1
kind: PodDisruptionBudget
metadata:
  name: sightlined
  labels:
    app.kubernetes.io/name: sightline
    app.kubernetes.io/component: server
spec:
  minAvailable: 2
  selector:
    matchLabels:
      app.kubernetes.io/name: sightline
      app.kubernetes.io/component: server
