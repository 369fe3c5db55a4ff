# In-cluster address: sightlined:50051 (gRPC), sightlined:8080 (HTTP/JSON). gRPC keeps one HTTP/2 connection per
# client, so a ClusterIP spreads connections, not calls; clients that need
# per-call balancing go through an L7 proxy or service mesh.
apiVersion: v1
kind: Service
metadata:
  name: sightlined
  labels:
    app.kubernetes.io/name: sightline
    app.kubernetes.io/component: server
spec:
  type: ClusterIP
  selector:
    app.kubernetes.io/name: sightline
    app.kubernetes.io/component: server
  ports:
    - name: grpc
      port: 50051
      targetPort: grpc
      protocol: TCP
      appProtocol: grpc
    # HTTP/JSON API (docs/http.md); also where /metrics is scraped.
    - name: http
      port: 8080
      targetPort: http
      protocol: TCP
      appProtocol: http
