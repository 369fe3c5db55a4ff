# syntax=docker/dockerfile:1
# The sightlined image (sightline and sightline-sim included). Build from the
# repository root, which is the build context:
#
#   docker build -f deploy/container/Dockerfile -t sightline/sightlined:dev .
#
# Only the source folders the build needs are copied (there is no
# .dockerignore, and build/ must not enter the image).

############################ builder ##########################################
FROM debian:12 AS builder
ARG DEBIAN_FRONTEND=noninteractive
# scripts/install-deps without the test, benchmark and tooling packages, plus
# libpq-dev for the PostgreSQL store; libjs-three is the three.js the web
# console embeds. tests/deploy/validate_deploy.py checks that every build
# package of scripts/install-deps is listed here.
RUN apt-get update \
 && apt-get install -y --no-install-recommends \
      build-essential cmake ninja-build pkg-config \
      protobuf-compiler protobuf-compiler-grpc libprotobuf-dev libgrpc++-dev \
      libeigen3-dev libsqlite3-dev libssl-dev libpq-dev \
      libcli11-dev nlohmann-json3-dev libcpp-httplib-dev libjs-three \
 && rm -rf /var/lib/apt/lists/*

WORKDIR /src
COPY CMakeLists.txt ./
COPY proto proto
COPY core core
COPY convert convert
COPY formats formats
COPY storage storage
COPY auth auth
COPY requests requests
COPY console console
COPY server server
COPY clients clients
COPY examples examples

# Parallel jobs: the default (all cores) may run out of memory on small hosts.
ARG JOBS=
RUN cmake -S . -B /build -G Ninja -DCMAKE_BUILD_TYPE=Release \
      -DSIGHTLINE_BUILD_TESTS=OFF -DSIGHTLINE_BUILD_BENCH=OFF \
 && cmake --build /build ${JOBS:+--parallel $JOBS} \
 && DESTDIR=/out cmake --install /build --prefix /usr/local --strip

############################ runtime ##########################################
FROM debian:12-slim
ARG DEBIAN_FRONTEND=noninteractive
# Shared libraries only (libgrpc++1.51 pulls libgrpc29, abseil, re2, c-ares).
RUN apt-get update \
 && apt-get install -y --no-install-recommends \
      libgrpc++1.51 libprotobuf32 libsqlite3-0 libssl3 libpq5 libcpp-httplib0.11 ca-certificates \
 && rm -rf /var/lib/apt/lists/*

RUN groupadd --system --gid 10001 sightline \
 && useradd --system --uid 10001 --gid 10001 --home-dir /var/lib/sightline \
      --no-create-home --shell /usr/sbin/nologin sightline \
 && install -d -o 10001 -g 10001 -m 0750 /var/lib/sightline

COPY --from=builder /out/usr/local/bin/ /usr/local/bin/

USER 10001:10001
WORKDIR /var/lib/sightline
# SQLite here needs a volume on /var/lib/sightline (one replica only); fleets
# set SIGHTLINE_STORE=postgresql://... and keep the root file system read-only.
ENV SIGHTLINE_STORE=sqlite:///var/lib/sightline/sightline.db
EXPOSE 50051
# sightlined drains on SIGTERM (it blocks the signal and waits for it, which
# also works as PID 1). Give it more than --shutdown-grace before SIGKILL
# (docker stop -t, compose stop_grace_period, terminationGracePeriodSeconds).
STOPSIGNAL SIGTERM
# No HEALTHCHECK: health is the gRPC health service only, and the image holds
# no gRPC health client (grpc_health_probe or a `sightline health` command).
# Kubernetes probes it natively (grpc: probes, deploy/k8s/deployment.yaml).
# Not on loopback, so the appended arguments must choose: --tls-cert and
# --tls-key, or --plaintext (docs/operations.md, "TLS"); neither: exit 2.
ENTRYPOINT ["/usr/local/bin/sightlined", "--listen", "0.0.0.0:50051"]
CMD []
