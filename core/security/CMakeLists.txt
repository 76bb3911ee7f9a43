# DDS Security material: certificates, governance and permissions documents.

find_package(OpenSSL REQUIRED)

pse_library(pse_security
  SRCS x509.cc roles.cc documents.cc material.cc
  DEPS OpenSSL::Crypto)
