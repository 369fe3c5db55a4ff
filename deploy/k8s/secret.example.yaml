# The store URL with the database password. An example: not in
# kustomization.yaml, so `kubectl apply -k` never overwrites the real one.
# Create the real Secret once, e.g.
#   kubectl create secret generic sightlined-store \
#     --from-literal=SIGHTLINE_STORE='postgresql://sightline:PASSWORD@postgres.example.internal:5432/sightline?sslmode=verify-full'
# or copy this file, replace the placeholder and apply it. Instead of the
# password in the URL, a PGPASSWORD key (libpq environment variable) works too;
# other libpq variables (PGSSLMODE, PGSSLROOTCERT, ...) can be added as keys.
apiVersion: v1
kind: Secret
metadata:
  name: sightlined-store
  labels:
    app.kubernetes.io/name: sightline
    app.kubernetes.io/component: server
type: Opaque
stringData:
  SIGHTLINE_STORE: "postgresql://sightline:CHANGE_ME@postgres.example.internal:5432/sightline?sslmode=require"
