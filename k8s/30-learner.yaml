# The learner: a StatefulSet so that its checkpoint volume follows it; a restarted pod
# resumes from the newest checkpoint in the claim.
#
# Data-parallel learners (MAPPO): set `replicas` and the config's
# `services { learners: M }` to the same M. Pod pse-learner-r is rank r (the
# ordinal of its name); the ranks meet at rank 0's stable name on the
# `rendezvous` port, only rank 0 publishes weights and writes checkpoints to its
# claim, and a pod that dies makes the others exit, so all restart and re-form
# from rank 0's newest checkpoint (Parallel: no rank waits for another's start).
apiVersion: apps/v1
kind: StatefulSet
metadata:
  name: pse-learner
  namespace: pse
  labels:
    app.kubernetes.io/name: pse
    app.kubernetes.io/component: learner
    app.kubernetes.io/part-of: pse
spec:
  replicas: 1
  podManagementPolicy: Parallel
  serviceName: pse-learner
  selector:
    matchLabels:
      app.kubernetes.io/name: pse
      app.kubernetes.io/component: learner
  template:
    metadata:
      labels:
        app.kubernetes.io/name: pse
        app.kubernetes.io/component: learner
        app.kubernetes.io/part-of: pse
      annotations:
        prometheus.io/scrape: "true"
        prometheus.io/port: "9102"
        prometheus.io/path: /metrics
    spec:
      terminationGracePeriodSeconds: 30
      containers:
        - name: learner
          image: pse:latest
          imagePullPolicy: IfNotPresent
          command:
            - wait-for-peers
            - pse-learner
          args:
            - "--config"
            - "/etc/pse/run/run.pbtxt"
            - "--metrics-bind"
            - "0.0.0.0"
            - "--metrics-port"
            - "9102"
            - "--checkpoint-dir"
            - "/var/lib/pse/checkpoints"
            - "--rendezvous-host"
            - "pse-learner-0.pse-learner"
          env:
            - name: PSE_SECURITY_DIR  # DDS Security on: this role's Secret (05-security.yaml).
              value: /etc/pse/security
            - name: CYCLONEDDS_URI
              value: file:///etc/pse/cyclonedds/cyclonedds.xml
            - name: PSE_DDS_PEERS
              value: pse-replay pse-quantifier pse-learner
            - name: OMP_NUM_THREADS
              value: "2"
          ports:
            - name: metrics
              containerPort: 9102
              protocol: TCP
            - name: rendezvous
              containerPort: 29400
              protocol: TCP
          resources:
            requests:
              cpu: "2"
              memory: 2Gi
            limits:
              cpu: "2"
              memory: 4Gi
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
              mountPath: /etc/pse/security/learner
              readOnly: true
            - name: run-config
              mountPath: /etc/pse/run
              readOnly: true
            - name: cyclonedds
              mountPath: /etc/pse/cyclonedds
              readOnly: true
            - name: checkpoints
              mountPath: /var/lib/pse/checkpoints
      volumes:
        - name: security
          secret:
            secretName: pse-security-learner
            defaultMode: 0400
        - name: run-config
          configMap:
            name: pse-config
        - name: cyclonedds
          configMap:
            name: pse-cyclonedds
  volumeClaimTemplates:
    - metadata:
        name: checkpoints
        labels:
          app.kubernetes.io/part-of: pse
      spec:
        accessModes: ["ReadWriteOnce"]
        resources:
          requests:
            storage: 1Gi
