# The opt-out: the manifests of k8s/ on the plain bus, without DDS Security
# (no material Job, no Secrets, PSE_SECURITY_DIR unset). Anyone who reaches the
# DDS domain and knows the run id can then read every trajectory and publish
# weights: for a private, trusted network only.
#
#   kubectl kustomize --load-restrictor LoadRestrictionsNone k8s/plain | kubectl apply -f -
#
# (The load restrictor lets this overlay use the manifests one folder up.) Each
# patch first tests that it removes what it means to: the security env, mount
# and volume that k8s/ puts first in each workload.
apiVersion: kustomize.config.k8s.io/v1beta1
kind: Kustomization
resources:
  - ../00-namespace.yaml
  - ../10-config.yaml
  - ../10-cyclonedds.yaml
  - ../20-services.yaml
  - ../30-learner.yaml
  - ../30-quantifier.yaml
  - ../30-replay.yaml
  - ../40-actor.yaml
patches:
  - target: {kind: Deployment, name: pse-replay}
    patch: |-
      - {op: test, path: /spec/template/spec/containers/0/env/0/name, value: PSE_SECURITY_DIR}
      - {op: remove, path: /spec/template/spec/containers/0/env/0}
      - {op: test, path: /spec/template/spec/containers/0/volumeMounts/0/name, value: security}
      - {op: remove, path: /spec/template/spec/containers/0/volumeMounts/0}
      - {op: test, path: /spec/template/spec/volumes/0/name, value: security}
      - {op: remove, path: /spec/template/spec/volumes/0}
  - target: {kind: Deployment, name: pse-quantifier}
    patch: |-
      - {op: test, path: /spec/template/spec/containers/0/env/0/name, value: PSE_SECURITY_DIR}
      - {op: remove, path: /spec/template/spec/containers/0/env/0}
      - {op: test, path: /spec/template/spec/containers/0/volumeMounts/0/name, value: security}
      - {op: remove, path: /spec/template/spec/containers/0/volumeMounts/0}
      - {op: test, path: /spec/template/spec/volumes/0/name, value: security}
      - {op: remove, path: /spec/template/spec/volumes/0}
  - target: {kind: StatefulSet, name: pse-learner}
    patch: |-
      - {op: test, path: /spec/template/spec/containers/0/env/0/name, value: PSE_SECURITY_DIR}
      - {op: remove, path: /spec/template/spec/containers/0/env/0}
      - {op: test, path: /spec/template/spec/containers/0/volumeMounts/0/name, value: security}
      - {op: remove, path: /spec/template/spec/containers/0/volumeMounts/0}
      - {op: test, path: /spec/template/spec/volumes/0/name, value: security}
      - {op: remove, path: /spec/template/spec/volumes/0}
  - target: {kind: Deployment, name: pse-actor}
    patch: |-
      - {op: test, path: /spec/template/spec/containers/0/env/0/name, value: PSE_SECURITY_DIR}
      - {op: remove, path: /spec/template/spec/containers/0/env/0}
      - {op: test, path: /spec/template/spec/containers/0/volumeMounts/0/name, value: security}
      - {op: remove, path: /spec/template/spec/containers/0/volumeMounts/0}
      - {op: test, path: /spec/template/spec/volumes/0/name, value: security}
      - {op: remove, path: /spec/template/spec/volumes/0}
