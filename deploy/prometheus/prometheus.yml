# Scrapes every pse service of deploy/docker-compose.yml. Job names are the
# compose services; actors are found by DNS (one A record per replica), so
# `--scale actor=N` needs no change here. The ports are the ones the compose
# file gives each service (--metrics-port).
global:
  scrape_interval: 5s
  evaluation_interval: 5s

scrape_configs:
  - job_name: replay
    static_configs:
      - targets: ["replay:9101"]
  - job_name: learner
    static_configs:
      - targets: ["learner:9102"]
  - job_name: quantifier
    static_configs:
      - targets: ["quantifier:9103"]
  - job_name: actor
    dns_sd_configs:
      - names: ["actor"]
        type: A
        port: 9110
        refresh_interval: 10s
