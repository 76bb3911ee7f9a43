# The symmetry quantifier: replays (s, a) pairs from the trajectory stream and publishes D and λ.
apiVersion: apps/v1
kind: Deployment
metadata:
  name: pse-quantifier
  namespace: pse
  labels:
    app.kubernetes.io/name: pse
    app.kubernetes.io/component: quantifier
    app.kubernetes.io/part-of: pse
spec:
  replicas: 1
  strategy:
    type: Recreate
  selector:
    matchLabels:
      app.kubernetes.io/name: pse
      app.kubernetes.io/component: quantifier
  template:
    metadata:
      labels:
        app.kubernetes.io/name: pse
        app.kubernetes.io/component: quantifier
        app.kubernetes.io/part-of: pse
      annotations:
        prometheus.io/scrape: "true"
        prometheus.io/port: "9103"
        prometheus.io/path: /metrics
    spec:
      terminationGracePeriodSeconds: 30
      containers:
        - name: quantifier
          image: pse:latest
          imagePullPolicy: IfNotPresent
          command:
            - wait-for-peers
            - pse-quantifier
          args:
            - "--config"
            - "/etc/pse/run/run.pbtxt"
            - "--metrics-bind"
            - "0.0.0.0"
            - "--metrics-port"
            - "9103"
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
              containerPort: 9103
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
              mountPath: /etc/pse/security/quantifier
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
            secretName: pse-security-quantifier
            defaultMode: 0400
        - name: run-config
          configMap:
            name: pse-config
        - name: cyclonedds
          configMap:
            name: pse-cyclonedds
