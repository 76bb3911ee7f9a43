# The training service on one machine, one container per process:
#
#   cd deploy && docker compose up                 (builds the images the first time)
#   docker compose up --scale actor=8               (more actors)
#   docker compose -f deploy/docker-compose.yml up  (the same, from the repository root)
#
# DDS Security is on (docs/operations.md, "Security"): the one-shot service
# "security" makes the run's material once per config in deploy/security/CONFIG/
# (pse security init --if-absent: CA, governance, a folder per role); every
# service waits for it, sees only its own role's folder, authenticates with that
# role's certificate, is held to its grant, and every pse topic is encrypted.
# deploy/security/CONFIG/ca.key, the CA's key, is mounted into no service. The
# plain bus is the opt-out: PSE_SECURITY_DIR= docker compose up
#
# Grafana: http://127.0.0.1:3000 (dashboard "PSE training", no login needed to
# view), Prometheus: http://127.0.0.1:9090. Checkpoints live in the volume
# "checkpoints", a folder per config: stop and start again and the learner
# resumes (and an off-policy replay its table, from the folder's replay/). Another config: PSE_CONFIG=navigation.pbtxt docker compose up
# (any file in configs/, which is mounted read-only). Metrics ports are fixed
# here (9101–9110) whatever the config says; prometheus/prometheus.yml scrapes them.
version: "3.8"

x-pse-service: &pse-service
  image: pse:latest
  build:
    context: ..
    dockerfile: deploy/Dockerfile
    target: runtime
  environment:
    CYCLONEDDS_URI: file:///etc/pse/cyclonedds/compose.xml
    PSE_DDS_PEERS: replay quantifier learner
    PSE_SECURITY_DIR: ${PSE_SECURITY_DIR-/etc/pse/security}
  restart: unless-stopped
  stop_grace_period: 30s

services:
  # Once per config: the run's DDS Security material (left as it is when there).
  security:
    <<: *pse-service
    command: ["pse", "security", "init", "--out", "/var/lib/pse/security/${PSE_CONFIG:-formation_change.pbtxt}",
              "--config", "/etc/pse/configs/${PSE_CONFIG:-formation_change.pbtxt}", "--if-absent"]
    environment:
      PSE_DDS_PEERS: ""  # Joins no bus: the image's entrypoint need not wait for the services, which wait for it.
    volumes:
      - ../configs:/etc/pse/configs:ro
      - ./security:/var/lib/pse/security
    restart: "no"

  replay:
    <<: *pse-service
    command: ["pse-replay", "--config", "/etc/pse/configs/${PSE_CONFIG:-formation_change.pbtxt}",
              "--metrics-bind", "0.0.0.0", "--metrics-port", "9101",
              "--checkpoint-dir", "/var/lib/pse/checkpoints/${PSE_CONFIG:-formation_change.pbtxt}/replay"]
    depends_on:
      security: {condition: service_completed_successfully}
    volumes:  # QMIX / MADDPG: the table's saves, resumed after a restart.
      - ../configs:/etc/pse/configs:ro
      - ./cyclonedds:/etc/pse/cyclonedds:ro
      - ./security/${PSE_CONFIG:-formation_change.pbtxt}/replay:/etc/pse/security/replay:ro
      - checkpoints:/var/lib/pse/checkpoints
    healthcheck:
      test: ["CMD-SHELL", "bash -c 'exec 3<>/dev/tcp/127.0.0.1/9101'"]
      interval: 10s
      timeout: 3s
      retries: 3

  quantifier:
    <<: *pse-service
    command: ["pse-quantifier", "--config", "/etc/pse/configs/${PSE_CONFIG:-formation_change.pbtxt}",
              "--metrics-bind", "0.0.0.0", "--metrics-port", "9103"]
    depends_on:
      security: {condition: service_completed_successfully}
      replay: {condition: service_started}
    volumes:
      - ../configs:/etc/pse/configs:ro
      - ./cyclonedds:/etc/pse/cyclonedds:ro
      - ./security/${PSE_CONFIG:-formation_change.pbtxt}/quantifier:/etc/pse/security/quantifier:ro
    healthcheck:
      test: ["CMD-SHELL", "bash -c 'exec 3<>/dev/tcp/127.0.0.1/9103'"]
      interval: 10s
      timeout: 3s
      retries: 3

  # Rank 0 of the learners. Two data-parallel learners (MAPPO):
  #   PSE_LEARNERS=2 docker compose --profile learners2 up
  # adds learner-1; the ranks meet at this container's name on port 29400.
  learner:
    <<: *pse-service
    command: ["pse-learner", "--config", "/etc/pse/configs/${PSE_CONFIG:-formation_change.pbtxt}",
              "--metrics-bind", "0.0.0.0", "--metrics-port", "9102",
              "--checkpoint-dir", "/var/lib/pse/checkpoints/${PSE_CONFIG:-formation_change.pbtxt}",
              "--rank", "0", "--learners", "${PSE_LEARNERS:-1}", "--rendezvous-host", "learner"]
    depends_on:
      security: {condition: service_completed_successfully}
      replay: {condition: service_started}
      quantifier: {condition: service_started}
    volumes:
      - ../configs:/etc/pse/configs:ro
      - ./cyclonedds:/etc/pse/cyclonedds:ro
      - ./security/${PSE_CONFIG:-formation_change.pbtxt}/learner:/etc/pse/security/learner:ro
      - checkpoints:/var/lib/pse/checkpoints
    healthcheck:
      test: ["CMD-SHELL", "bash -c 'exec 3<>/dev/tcp/127.0.0.1/9102'"]
      interval: 10s
      timeout: 3s
      retries: 3

  # Rank 1 (profile learners2): trains beside rank 0 on its share of each
  # iteration; it neither publishes nor checkpoints, so it needs no checkpoints.
  learner-1:
    <<: *pse-service
    profiles: ["learners2"]
    command: ["pse-learner", "--config", "/etc/pse/configs/${PSE_CONFIG:-formation_change.pbtxt}",
              "--metrics-bind", "0.0.0.0", "--metrics-port", "9102",
              "--checkpoint-dir", "/var/lib/pse/checkpoints/rank-1",
              "--rank", "1", "--learners", "2", "--rendezvous-host", "learner"]
    depends_on:
      learner: {condition: service_started}
    volumes:
      - ../configs:/etc/pse/configs:ro
      - ./cyclonedds:/etc/pse/cyclonedds:ro
      - ./security/${PSE_CONFIG:-formation_change.pbtxt}/learner:/etc/pse/security/learner:ro
    healthcheck:
      test: ["CMD-SHELL", "bash -c 'exec 3<>/dev/tcp/127.0.0.1/9102'"]
      interval: 10s
      timeout: 3s
      retries: 3

  # Scalable: replicas are identical; --index -1 seeds each from its container
  # hostname, and each serves metrics on 9110 in its own network namespace.
  actor:
    <<: *pse-service
    command: ["pse-actor", "--config", "/etc/pse/configs/${PSE_CONFIG:-formation_change.pbtxt}",
              "--metrics-bind", "0.0.0.0", "--metrics-port", "9110", "--index", "-1"]
    depends_on:
      security: {condition: service_completed_successfully}
      replay: {condition: service_started}
      quantifier: {condition: service_started}
      learner: {condition: service_started}
    volumes:
      - ../configs:/etc/pse/configs:ro
      - ./cyclonedds:/etc/pse/cyclonedds:ro
      - ./security/${PSE_CONFIG:-formation_change.pbtxt}/actor:/etc/pse/security/actor:ro
    healthcheck:
      test: ["CMD-SHELL", "bash -c 'exec 3<>/dev/tcp/127.0.0.1/9110'"]
      interval: 10s
      timeout: 3s
      retries: 3

  prometheus:
    image: pse-prometheus:latest
    build:
      context: ..
      dockerfile: deploy/Dockerfile
      target: prometheus
    volumes:
      - ./prometheus/prometheus.yml:/etc/prometheus/prometheus.yml:ro
      - prometheus-data:/prometheus
    ports:
      - "127.0.0.1:9090:9090"
    restart: unless-stopped

  grafana:
    image: grafana/grafana-oss:10.4.2
    environment:
      GF_AUTH_ANONYMOUS_ENABLED: "true"
      GF_AUTH_ANONYMOUS_ORG_ROLE: Viewer
      GF_DASHBOARDS_DEFAULT_HOME_DASHBOARD_PATH: /var/lib/grafana/dashboards/pse.json
    volumes:
      - ./grafana/provisioning:/etc/grafana/provisioning:ro
      - ./grafana/dashboards:/var/lib/grafana/dashboards:ro
    ports:
      - "127.0.0.1:3000:3000"
    depends_on: [prometheus]
    restart: unless-stopped

volumes:
  checkpoints:
  prometheus-data:
