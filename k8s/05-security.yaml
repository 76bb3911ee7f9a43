# DDS Security material, made once in the cluster (docs/operations.md, "Security").
# The Job runs `pse security init` for the run in /etc/pse/run/run.pbtxt and keeps
# each role's folder as the Secret pse-security-<role> (ca.pem, governance.p7s,
# identity.pem, identity.key, permissions.p7s; crl.pem once replaced identities are
# revoked), and the CA as pse-security-ca (its key mounted into no workload). Each
# workload mounts only its own role's Secret; a pod waits in ContainerCreating until
# the Secret exists. Once pse-security-ca exists the Job leaves everything as it is,
# so re-applying k8s/ never replaces the run's identities. Robots take
# pse-security-robot. Rotation and revocation: k8s/README.md#security.
# The plain bus is the opt-out: kubectl apply -k k8s/plain
apiVersion: v1
kind: ServiceAccount
metadata:
  name: pse-security-init
  namespace: pse
  labels:
    app.kubernetes.io/part-of: pse
---
# Only Secrets, only in this namespace.
apiVersion: rbac.authorization.k8s.io/v1
kind: Role
metadata:
  name: pse-security-init
  namespace: pse
  labels:
    app.kubernetes.io/part-of: pse
rules:
  - apiGroups: [""]
    resources: ["secrets"]
    verbs: ["get", "create", "patch"]
---
apiVersion: rbac.authorization.k8s.io/v1
kind: RoleBinding
metadata:
  name: pse-security-init
  namespace: pse
  labels:
    app.kubernetes.io/part-of: pse
subjects:
  - kind: ServiceAccount
    name: pse-security-init
    namespace: pse
roleRef:
  apiGroup: rbac.authorization.k8s.io
  kind: Role
  name: pse-security-init
---
apiVersion: batch/v1
kind: Job
metadata:
  name: pse-security-init
  namespace: pse
  labels:
    app.kubernetes.io/name: pse
    app.kubernetes.io/component: security-init
    app.kubernetes.io/part-of: pse
spec:
  backoffLimit: 4
  template:
    metadata:
      labels:
        app.kubernetes.io/name: pse
        app.kubernetes.io/component: security-init
    spec:
      serviceAccountName: pse-security-init
      restartPolicy: OnFailure
      containers:
        - name: security-init
          image: pse:latest
          imagePullPolicy: IfNotPresent
          command: ["/bin/sh", "-c"]
          # The CA's Secret is written last: it marks the material complete, so a
          # Job that failed half-way makes it all again on its next try.
          args:
            - |
              set -eu
              if kubectl -n pse get secret pse-security-ca >/dev/null 2>&1; then
                echo "pse-security-ca exists: the run's material was made before; left as it is"
                exit 0
              fi
              pse security init --out /work/material --config /etc/pse/run/run.pbtxt
              for role in replay quantifier learner actor robot observer; do
                kubectl -n pse create secret generic "pse-security-$role" --from-file="/work/material/$role/" \
                  --dry-run=client -o yaml | kubectl apply -f -
              done
              kubectl -n pse create secret generic pse-security-ca \
                --from-file=/work/material/ca.pem --from-file=/work/material/ca.key \
                --dry-run=client -o yaml | kubectl apply -f -
              echo "DDS Security material of the run made: Secrets pse-security-<role> and pse-security-ca"
          resources:
            requests:
              cpu: 100m
              memory: 64Mi
            limits:
              memory: 256Mi
          volumeMounts:
            - name: run-config
              mountPath: /etc/pse/run
              readOnly: true
            - name: work
              mountPath: /work
      volumes:
        - name: run-config
          configMap:
            name: pse-config
        - name: work
          emptyDir:
            medium: Memory
