# Headless Services: stable DNS names for DDS peer discovery (no virtual IP:
# DDS speaks UDP to the pod itself). publishNotReadyAddresses lets a name
# resolve before the pod is ready, so discovery never waits on readiness.
# pse-learner also governs the learner StatefulSet.
apiVersion: v1
kind: Service
metadata:
  name: pse-replay
  namespace: pse
  labels:
    app.kubernetes.io/part-of: pse
spec:
  clusterIP: None
  publishNotReadyAddresses: true
  selector:
    app.kubernetes.io/name: pse
    app.kubernetes.io/component: replay
  ports:
    - name: metrics
      port: 9101
      targetPort: metrics
---
apiVersion: v1
kind: Service
metadata:
  name: pse-quantifier
  namespace: pse
  labels:
    app.kubernetes.io/part-of: pse
spec:
  clusterIP: None
  publishNotReadyAddresses: true
  selector:
    app.kubernetes.io/name: pse
    app.kubernetes.io/component: quantifier
  ports:
    - name: metrics
      port: 9103
      targetPort: metrics
---
apiVersion: v1
kind: Service
metadata:
  name: pse-learner
  namespace: pse
  labels:
    app.kubernetes.io/part-of: pse
spec:
  clusterIP: None
  publishNotReadyAddresses: true
  selector:
    app.kubernetes.io/name: pse
    app.kubernetes.io/component: learner
  ports:
    - name: metrics
      port: 9102
      targetPort: metrics
    - name: rendezvous  # The learner ranks' TCPStore at pse-learner-0 (services.learner_rendezvous_port).
      port: 29400
      targetPort: rendezvous
