# Loads every dashboard JSON in /var/lib/grafana/dashboards (deploy/grafana/dashboards).
apiVersion: 1
providers:
  - name: pse
    folder: PSE
    type: file
    allowUiUpdates: false
    options:
      path: /var/lib/grafana/dashboards
