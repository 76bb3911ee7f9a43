# Actors: identical replicas; grow with `kubectl -n pse scale deployment/pse-actor --replicas=8`.
# --index -1 seeds each from its pod name and keeps the metrics port as configured.
apiVersion: apps/v1
kind: Deployment
metadata:
  name: pse-actor
  namespace: pse
  labels:
    app.kubernetes.io/name: pse
    app.kubernetes.io/component: actor
    app.kubernetes.io/part-of: pse
spec:
  replicas: 2
  strategy:
    type: RollingUpdate
    rollingUpdate:
      maxUnavailable: 1
      maxSurge: 1
  selector:
    matchLabels:
      app.kubernetes.io/name: pse
      app.kubernetes.io/component: actor
  template:
    metadata:
      labels:
        app.kubernetes.io/name: pse
        app.kubernetes.io/component: actor
        app.kubernetes.io/part-of: pse
      annotations:
        prometheus.io/scrape: "true"
        prometheus.io/port: "9110"
        prometheus.io/path: /metrics
    spec:
      terminationGracePeriodSeconds: 30
      containers:
        - name: actor
          image: pse:latest
          imagePullPolicy: IfNotPresent
          command:
            - wait-for-peers
            - pse-actor
          args:
            - "--config"
            - "/etc/pse/run/run.pbtxt"
            - "--metrics-bind"
            - "0.0.0.0"
            - "--metrics-port"
            - "9110"
            - "--index"
            - "-1"
          env:
            - name: PSE_SECURITY_DIR  # DDS Security on: this role's Secret (05-security.yaml).
              value: /etc/pse/security
            - name: CYCLONEDDS_URI
              value: file:///etc/pse/cyclonedds/cyclonedds.xml
            - name: PSE_DDS_PEERS
              value: pse-replay pse-quantifier pse-learner
            - name: OMP_NUM_THREADS
              value: "1"
          ports:
            - name: metrics
              containerPort: 9110
              protocol: TCP
          resources:
            requests:
              cpu: "1"
              memory: 512Mi
            limits:
              cpu: "1"
              memory: 1Gi
          livenessProbe:
            httpGet:
              path: /healthz
              port: metrics
            initialDelaySeconds: 10
            periodSeconds: 10
            failureThreshold: 3
          readinessProbe:
            httpGet:
              path: /metrics
              port: metrics
            periodSeconds: 5
          startupProbe:
            httpGet:
              path: /healthz
              port: metrics
            periodSeconds: 5
            failureThreshold: 60
          volumeMounts:
            - name: security
              mountPath: /etc/pse/security/actor
              readOnly: true
            - name: run-config
              mountPath: /etc/pse/run
              readOnly: true
            - name: cyclonedds
              mountPath: /etc/pse/cyclonedds
              readOnly: true
      volumes:
        - name: security
          secret:
            secretName: pse-security-actor
            defaultMode: 0400
        - name: run-config
          configMap:
            name: pse-config
        - name: cyclonedds
          configMap:
            name: pse-cyclonedds
