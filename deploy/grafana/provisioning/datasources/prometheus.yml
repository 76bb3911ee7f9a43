# The compose network's Prometheus, under the uid the dashboard names.
apiVersion: 1
datasources:
  - name: Prometheus
    uid: pse-prometheus
    type: prometheus
    access: proxy
    url: http://prometheus:9090
    isDefault: true
    jsonData:
      timeInterval: 5s
