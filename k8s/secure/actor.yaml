# pse-actor as role actor: its Secret at /etc/pse/security in the layout of pse security init.
apiVersion: apps/v1
kind: Deployment
metadata:
  name: pse-actor
  namespace: pse
spec:
  template:
    spec:
      containers:
        - name: actor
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
            secretName: pse-security-actor
            defaultMode: 0400
            items:
              - {key: ca.pem, path: ca.pem}
              - {key: governance.p7s, path: governance.p7s}
              - {key: identity.pem, path: actor/identity.pem}
              - {key: identity.key, path: actor/identity.key}
              - {key: permissions.p7s, path: actor/permissions.p7s}
