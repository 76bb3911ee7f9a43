# DDS Security on Kubernetes (docs/operations.md, "Security"): the manifests of k8s/ with
# one Secret per role, generated from the material, mounted into that role's
# pods only, and PSE_SECURITY_DIR set so that every service turns it on.
#
#   pse security init --out k8s/secure/material --roles replay,quantifier,learner,actor,robot,observer
#   kubectl kustomize --load-restrictor LoadRestrictionsNone k8s/secure | kubectl apply -f -
#
# (The load restrictor lets this overlay use the plain manifests one folder up.)
# material/ca.key, the CA's key, is never put into the cluster.
apiVersion: kustomize.config.k8s.io/v1beta1
kind: Kustomization
resources:
  - ../00-namespace.yaml
  - ../10-config.yaml
  - ../10-cyclonedds.yaml
  - ../20-services.yaml
  - ../30-replay.yaml
  - ../30-quantifier.yaml
  - ../30-learner.yaml
  - ../40-actor.yaml
generatorOptions:
  disableNameSuffixHash: false
secretGenerator:
  - name: pse-security-replay
    namespace: pse
    files:
      - ca.pem=material/ca.pem
      - governance.p7s=material/governance.p7s
      - identity.pem=material/replay/identity.pem
      - identity.key=material/replay/identity.key
      - permissions.p7s=material/replay/permissions.p7s
  - name: pse-security-quantifier
    namespace: pse
    files:
      - ca.pem=material/ca.pem
      - governance.p7s=material/governance.p7s
      - identity.pem=material/quantifier/identity.pem
      - identity.key=material/quantifier/identity.key
      - permissions.p7s=material/quantifier/permissions.p7s
  - name: pse-security-learner
    namespace: pse
    files:
      - ca.pem=material/ca.pem
      - governance.p7s=material/governance.p7s
      - identity.pem=material/learner/identity.pem
      - identity.key=material/learner/identity.key
      - permissions.p7s=material/learner/permissions.p7s
  - name: pse-security-actor
    namespace: pse
    files:
      - ca.pem=material/ca.pem
      - governance.p7s=material/governance.p7s
      - identity.pem=material/actor/identity.pem
      - identity.key=material/actor/identity.key
      - permissions.p7s=material/actor/permissions.p7s
  - name: pse-security-robot
    namespace: pse
    files:
      - ca.pem=material/ca.pem
      - governance.p7s=material/governance.p7s
      - identity.pem=material/robot/identity.pem
      - identity.key=material/robot/identity.key
      - permissions.p7s=material/robot/permissions.p7s
patches:
  - path: replay.yaml
  - path: quantifier.yaml
  - path: learner.yaml
  - path: actor.yaml
