# Stateless sightlined replicas on one PostgreSQL store (docs/operations.md,
# "Scale out"). The image is deploy/container/Dockerfile; set its name, e.g.
#   kustomize edit set image sightline/sightlined=registry.example/sightlined:0.1.0
apiVersion: apps/v1
kind: Deployment
metadata:
  name: sightlined
  labels:
    app.kubernetes.io/name: sightline
    app.kubernetes.io/component: server
spec:
  # The HPA (hpa.yaml) takes over from here; keep in step with its minReplicas.
  replicas: 3
  revisionHistoryLimit: 5
  selector:
    matchLabels:
      app.kubernetes.io/name: sightline
      app.kubernetes.io/component: server
  # One replica at a time: a new one must be serving before an old one drains.
  strategy:
    type: RollingUpdate
    rollingUpdate:
      maxSurge: 1
      maxUnavailable: 0
  template:
    metadata:
      labels:
        app.kubernetes.io/name: sightline
        app.kubernetes.io/component: server
      # /metrics on the HTTP port (docs/http.md), for Prometheus' pod discovery.
      annotations:
        prometheus.io/scrape: "true"
        prometheus.io/port: "8080"
        prometheus.io/path: /metrics
    spec:
      # More than SIGHTLINE_SHUTDOWN_GRACE (configmap.yaml): SIGTERM drains
      # (health NOT_SERVING, calls finish, a learning job goes back to the queue).
      terminationGracePeriodSeconds: 45
      automountServiceAccountToken: false
      enableServiceLinks: false
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
        seccompProfile:
          type: RuntimeDefault
      topologySpreadConstraints:
        - maxSkew: 1
          topologyKey: kubernetes.io/hostname
          whenUnsatisfiable: ScheduleAnyway
          labelSelector:
            matchLabels:
              app.kubernetes.io/name: sightline
              app.kubernetes.io/component: server
      containers:
        - name: sightlined
          image: sightline/sightlined:dev
          imagePullPolicy: IfNotPresent
          # Appended to the image's ENTRYPOINT (sightlined --listen 0.0.0.0:50051).
          args:
            - --worker-id=$(POD_NAME)
            - --shutdown-grace=$(SIGHTLINE_SHUTDOWN_GRACE)
            - --threads=$(SIGHTLINE_THREADS)
            - --selection-threads=$(SIGHTLINE_SELECTION_THREADS)
            - --nbv-threads=$(SIGHTLINE_NBV_THREADS)
            - --plan-threads=$(SIGHTLINE_PLAN_THREADS)
            - --learn-workers=$(SIGHTLINE_LEARN_WORKERS)
            - --job-lease=$(SIGHTLINE_JOB_LEASE)
            - --model-refresh=$(SIGHTLINE_MODEL_REFRESH)
            - --store-pool=$(SIGHTLINE_STORE_POOL)
            - --store-timeout=$(SIGHTLINE_STORE_TIMEOUT)
            - --log-format=$(SIGHTLINE_LOG_FORMAT)
            # HTTP/JSON API, /metrics, /healthz, /readyz.
            - --http-listen=0.0.0.0:8080
            # The kubelet's grpc: probes below speak plaintext only, so TLS
            # ends in front of the pod (ingress or service mesh). Serving TLS
            # here instead: mount a kubernetes.io/tls secret, replace this
            # with --tls-cert/--tls-key and the probes with tcpSocket ones
            # (docs/operations.md, "TLS").
            - --plaintext
          envFrom:
            - configMapRef:
                name: sightlined
            # SIGHTLINE_STORE (and any PG* variables): secret.example.yaml.
            - secretRef:
                name: sightlined-store
          env:
            - name: POD_NAME
              valueFrom:
                fieldRef:
                  fieldPath: metadata.name
          ports:
            - name: grpc
              containerPort: 50051
              protocol: TCP
            - name: http
              containerPort: 8080
              protocol: TCP
          # Native gRPC probes (Kubernetes >= 1.24) of grpc.health.v1.Health,
          # service "": SERVING while serving, NOT_SERVING while draining.
          # startupProbe covers schema migrations on start.
          startupProbe:
            grpc:
              port: 50051
            periodSeconds: 2
            failureThreshold: 60
          readinessProbe:
            grpc:
              port: 50051
            periodSeconds: 5
            timeoutSeconds: 2
            failureThreshold: 2
          # failureThreshold * periodSeconds stays above the shutdown grace,
          # so a draining replica is not restarted.
          livenessProbe:
            grpc:
              port: 50051
            periodSeconds: 10
            timeoutSeconds: 5
            failureThreshold: 6
          # A starting point: measure (bench/RESULTS.md, docs/operations.md
          # "Sizing"). Next-best-view caches up to 8 prepared maps.
          resources:
            requests:
              cpu: 500m
              memory: 512Mi
            limits:
              cpu: "2"
              memory: 2Gi
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities:
              drop: [ALL]
          volumeMounts:
            - name: tmp
              mountPath: /tmp
      volumes:
        - name: tmp
          emptyDir:
            sizeLimit: 64Mi
