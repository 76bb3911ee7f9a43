# Everything pse runs in one namespace; the Cyclone peer names below are
# namespace-local Service names.
apiVersion: v1
kind: Namespace
metadata:
  name: pse
  labels:
    app.kubernetes.io/part-of: pse
