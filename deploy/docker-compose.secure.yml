# DDS Security for the compose cluster (docs/operations.md, "Security"): every service
# authenticates with its role's certificate, is held to its role's grant, and
# every pse topic is encrypted. Make the material once, then add this file:
#
#   pse security init --out deploy/security        (or inside the image:
#     docker run --rm -v "$PWD/deploy/security:/out" pse:latest pse security init --out /out)
#   cd deploy && docker compose -f docker-compose.yml -f docker-compose.secure.yml up
#
# Each container sees the CA certificate, the governance document and its own
# role's folder only; deploy/security/ca.key (the CA's key) is never mounted.
version: "3.8"

x-secure: &secure
  PSE_SECURITY_DIR: /etc/pse/security

services:
  replay:
    environment: *secure
    volumes:
      - ./security/ca.pem:/etc/pse/security/ca.pem:ro
      - ./security/governance.p7s:/etc/pse/security/governance.p7s:ro
      - ./security/replay:/etc/pse/security/replay:ro

  quantifier:
    environment: *secure
    volumes:
      - ./security/ca.pem:/etc/pse/security/ca.pem:ro
      - ./security/governance.p7s:/etc/pse/security/governance.p7s:ro
      - ./security/quantifier:/etc/pse/security/quantifier:ro

  learner:
    environment: *secure
    volumes:
      - ./security/ca.pem:/etc/pse/security/ca.pem:ro
      - ./security/governance.p7s:/etc/pse/security/governance.p7s:ro
      - ./security/learner:/etc/pse/security/learner:ro

  learner-1:
    environment: *secure
    volumes:
      - ./security/ca.pem:/etc/pse/security/ca.pem:ro
      - ./security/governance.p7s:/etc/pse/security/governance.p7s:ro
      - ./security/learner:/etc/pse/security/learner:ro

  actor:
    environment: *secure
    volumes:
      - ./security/ca.pem:/etc/pse/security/ca.pem:ro
      - ./security/governance.p7s:/etc/pse/security/governance.p7s:ro
      - ./security/actor:/etc/pse/security/actor:ro
