# Three sightlined replicas on one PostgreSQL, for trying a fleet on one host.
#
#   echo "SIGHTLINE_PG_PASSWORD=$(openssl rand -hex 16)" > deploy/.env
#   docker compose -f deploy/compose.yaml up -d --build
#   export SIGHTLINE_TOKEN=$(docker compose -f deploy/compose.yaml exec sightlined \
#     sh -c 'sightline admin token create --role admin --namespace default --store "$SIGHTLINE_STORE"')
#   sightline --server 127.0.0.1:50051 models      # replicas: ports 50051-50053
#
# deploy/.env is read because deploy/ is the project directory. Keep it out of
# version control. The password is visible to `docker inspect`; use a
# Kubernetes Secret (deploy/k8s) or similar in production.
name: sightline

services:
  postgres:
    image: postgres:15
    restart: unless-stopped
    environment:
      POSTGRES_USER: sightline
      POSTGRES_DB: sightline
      POSTGRES_PASSWORD: ${SIGHTLINE_PG_PASSWORD:?set SIGHTLINE_PG_PASSWORD in deploy/.env}
    volumes:
      - pgdata:/var/lib/postgresql/data
    healthcheck:
      test: ["CMD-SHELL", "pg_isready -U sightline -d sightline"]
      interval: 5s
      timeout: 3s
      retries: 12
      start_period: 10s

  sightlined:
    build:
      context: ..
      dockerfile: deploy/container/Dockerfile
    image: sightline/sightlined:dev
    restart: unless-stopped
    deploy:
      replicas: 3
    depends_on:
      postgres:
        condition: service_healthy
    environment:
      SIGHTLINE_STORE: postgresql://sightline@postgres:5432/sightline
      PGPASSWORD: ${SIGHTLINE_PG_PASSWORD:?set SIGHTLINE_PG_PASSWORD in deploy/.env}
      PGAPPNAME: sightlined
    # Appended to the image's ENTRYPOINT (sightlined --listen 0.0.0.0:50051).
    # --plaintext: the host ports below are on loopback only. For TLS mount a
    # certificate and pass --tls-cert/--tls-key instead (docs/operations.md).
    command: ["--shutdown-grace", "20", "--store-pool", "4", "--log-format", "json", "--plaintext"]
    # More than --shutdown-grace, so SIGTERM drains before SIGKILL.
    stop_grace_period: 40s
    # One host port per replica, on loopback only; no load balancer in front.
    ports:
      - "127.0.0.1:50051-50053:50051"
    read_only: true
    tmpfs:
      - /tmp
    cap_drop: [ALL]
    security_opt:
      - no-new-privileges:true

volumes:
  pgdata:
