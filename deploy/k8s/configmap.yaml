# sightlined flags. deployment.yaml passes each key as $(KEY) in the
# container's args, so a change here needs a rollout:
#   kubectl rollout restart deployment/sightlined
apiVersion: v1
kind: ConfigMap
metadata:
  name: sightlined
  labels:
    app.kubernetes.io/name: sightline
    app.kubernetes.io/component: server
data:
  # Seconds in-flight calls get on SIGTERM; keep below the Deployment's
  # terminationGracePeriodSeconds (45) with room for a learning job to stop.
  SIGHTLINE_SHUTDOWN_GRACE: "20"
  # RPC polling threads, the parallelism of one topology selection / one
  # next-best-view request, and next-best-view requests planned at once.
  # Match the CPU limit: inside a container the defaults count the node's
  # cores, not the pod's.
  SIGHTLINE_THREADS: "2"
  SIGHTLINE_SELECTION_THREADS: "2"
  SIGHTLINE_NBV_THREADS: "2"
  SIGHTLINE_PLAN_THREADS: "2"
  SIGHTLINE_LEARN_WORKERS: "1"
  # Seconds a claimed learning job stays claimed without progress; a dead
  # replica's job is taken over by another after this.
  SIGHTLINE_JOB_LEASE: "30"
  # Seconds a replica may serve an older newest-version of a model.
  SIGHTLINE_MODEL_REFRESH: "1"
  SIGHTLINE_LOG_FORMAT: json
  # PostgreSQL connections per replica (replicas x pool must fit the
  # server's max_connections), and milliseconds one statement may run.
  SIGHTLINE_STORE_POOL: "4"
  SIGHTLINE_STORE_TIMEOUT: "30000"
