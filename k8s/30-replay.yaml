# The replay service: one instance (actors and learners find it by name); Recreate, so two never overlap
# (and the claim below, ReadWriteOnce, is free when the next pod starts). With QMIX or MADDPG it saves its
# table to the claim every services.replay_checkpoint_every seconds and a restarted pod resumes from it.
apiVersion: apps/v1
kind: Deployment
metadata:
  name: pse-replay
  namespace: pse
  labels:
    app.kubernetes.io/name: pse
    app.kubernetes.io/component: replay
    app.kubernetes.io/part-of: pse
spec:
  replicas: 1
  strategy:
    type: Recreate
  selector:
    matchLabels:
      app.kubernetes.io/name: pse
      app.kubernetes.io/component: replay
  template:
    metadata:
      labels:
        app.kubernetes.io/name: pse
        app.kubernetes.io/component: replay
        app.kubernetes.io/part-of: pse
      annotations:
        prometheus.io/scrape: "true"
        prometheus.io/port: "9101"
        prometheus.io/path: /metrics
    spec:
      terminationGracePeriodSeconds: 30
      containers:
        - name: replay
          image: pse:latest
          imagePullPolicy: IfNotPresent
          command:
            - wait-for-peers
            - pse-replay
          args:
            - "--config"
            - "/etc/pse/run/run.pbtxt"
            - "--metrics-bind"
            - "0.0.0.0"
            - "--metrics-port"
            - "9101"
            - "--checkpoint-dir"
            - "/var/lib/pse/replay"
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
              containerPort: 9101
              protocol: TCP
          resources:
            requests:
              cpu: "500m"
              memory: 512Mi
            limits:
              cpu: "1"
              memory: 2Gi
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
              mountPath: /etc/pse/security/replay
              readOnly: true
            - name: run-config
              mountPath: /etc/pse/run
              readOnly: true
            - name: cyclonedds
              mountPath: /etc/pse/cyclonedds
              readOnly: true
            - name: replay-table
              mountPath: /var/lib/pse/replay
      volumes:
        - name: security
          secret:
            secretName: pse-security-replay
            defaultMode: 0400
        - name: run-config
          configMap:
            name: pse-config
        - name: cyclonedds
          configMap:
            name: pse-cyclonedds
        - name: replay-table
          persistentVolumeClaim:
            claimName: pse-replay-table
---
# The off-policy table's saves: the two newest, each at most off_policy.buffer_bytes (256 MiB).
apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: pse-replay-table
  namespace: pse
  labels:
    app.kubernetes.io/part-of: pse
spec:
  accessModes: ["ReadWriteOnce"]
  resources:
    requests:
      storage: 1Gi
