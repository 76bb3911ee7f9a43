# pse-learner as role learner: its Secret at /etc/pse/security in the layout of pse security init.
apiVersion: apps/v1
kind: StatefulSet
metadata:
  name: pse-learner
  namespace: pse
spec:
  template:
    spec:
      containers:
        - name: learner
          env:
            - name: PSE_SECURITY_DIR
              value: /etc/pse/security
          volumeMounts:
            - name: security
              mountPath: /etc/pse/security
              readOnly: true
      volumes:
        - name: security
          secret:
            secretName: pse-security-learner
            defaultMode: 0400
            items:
              - {key: ca.pem, path: ca.pem}
              - {key: governance.p7s, path: governance.p7s}
              - {key: identity.pem, path: learner/identity.pem}
              - {key: identity.key, path: learner/identity.key}
              - {key: permissions.p7s, path: learner/permissions.p7s}
