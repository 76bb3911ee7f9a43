# Debian's Prometheus watching `make run` (pse up on the default config) on
# this machine: the services' default metrics ports on loopback.
#   prometheus --config.file=deploy/prometheus/local.yml --storage.tsdb.path=runs/prometheus \
#              --web.listen-address=127.0.0.1:9090
# then http://127.0.0.1:9090/graph. Job names match prometheus.yml, so the
# Grafana dashboard's queries work against either. pse up gives actor i the
# port 9110 + i: list more targets if you run more than two actors.
global:
  scrape_interval: 5s
  evaluation_interval: 5s

scrape_configs:
  - job_name: replay
    static_configs:
      - targets: ["127.0.0.1:9101"]
  - job_name: learner
    static_configs:
      - targets: ["127.0.0.1:9102"]
  - job_name: quantifier
    static_configs:
      - targets: ["127.0.0.1:9103"]
  - job_name: actor
    static_configs:
      - targets: ["127.0.0.1:9110", "127.0.0.1:9111"]
