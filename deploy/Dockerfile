# One image with every pse service binary and the pse command.
#
#   docker build -f deploy/Dockerfile -t pse:latest .          (from the repository root)
#   docker run --rm pse:latest pse --help
#
# Stage "build" installs exactly the Makefile's build packages (make deps-build) and
# builds the binaries; the runtime stage carries only the shared libraries they
# link, plus cyclonedds-tools for debugging discovery and kubernetes-client
# (kubectl), with which the Kubernetes Job k8s/05-security.yaml keeps the run's
# DDS Security material in Secrets. Stage "prometheus" is
# Debian's own Prometheus, the same server the integration test runs.

FROM debian:bookworm AS build
RUN apt-get update && apt-get install -y --no-install-recommends make ca-certificates && rm -rf /var/lib/apt/lists/*
WORKDIR /src
COPY Makefile ./
RUN make deps-build && rm -rf /var/lib/apt/lists/*
COPY . .
RUN rm -rf build && cmake -S . -B build -DCMAKE_BUILD_TYPE=Release \
 && cmake --build build -j "$(nproc)" --target pse pse-torch pse-replay pse-quantifier pse-learner pse-actor pse-robot

FROM debian:bookworm-slim AS runtime
RUN apt-get update && apt-get install -y --no-install-recommends \
      libtorch1.13 libopenblas0-pthread libtcmalloc-minimal4 libddsc0debian cyclonedds-tools kubernetes-client \
      libprometheus-cpp-core1.0 libprotobuf32 libspdlog1.10 libfmt9 libbullet3.24 libcpp-httplib0.11 libssl3 libonnx1 \
 && rm -rf /var/lib/apt/lists/*
COPY --from=build /src/build/bin/pse /src/build/bin/pse-torch /src/build/bin/pse-replay /src/build/bin/pse-quantifier \
                  /src/build/bin/pse-learner /src/build/bin/pse-actor /src/build/bin/pse-robot /opt/pse/bin/
COPY configs /etc/pse/configs
COPY deploy/cyclonedds /etc/pse/cyclonedds
COPY deploy/wait-for-peers.sh /opt/pse/bin/wait-for-peers
ENV PATH=/opt/pse/bin:$PATH \
    CYCLONEDDS_URI=file:///etc/pse/cyclonedds/compose.xml
# Services stop cleanly on SIGTERM (docker stop, Kubernetes).
STOPSIGNAL SIGTERM
WORKDIR /var/lib/pse
ENTRYPOINT ["wait-for-peers"]
CMD ["pse", "--help"]

FROM debian:bookworm-slim AS prometheus
RUN apt-get update && apt-get install -y --no-install-recommends prometheus && rm -rf /var/lib/apt/lists/* \
 && mkdir -p /prometheus && chown prometheus:prometheus /prometheus
# A fresh named volume on /prometheus takes this ownership.
USER prometheus
ENTRYPOINT ["/usr/bin/prometheus"]
CMD ["--config.file=/etc/prometheus/prometheus.yml", "--storage.tsdb.path=/prometheus"]
