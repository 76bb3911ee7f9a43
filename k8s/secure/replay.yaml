# pse-replay as role replay: its Secret at /etc/pse/security in the layout of pse security init.
apiVersion: apps/v1
kind: Deployment
metadata:
  name: pse-replay
  namespace: pse
spec:
  template:
    spec:
      containers:
        - name: replay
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
            secretName: pse-security-replay
            defaultMode: 0400
            items:
              - {key: ca.pem, path: ca.pem}
              - {key: governance.p7s, path: governance.p7s}
              - {key: identity.pem, path: replay/identity.pem}
              - {key: identity.key, path: replay/identity.key}
              - {key: permissions.p7s, path: replay/permissions.p7s}
