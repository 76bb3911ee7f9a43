# The typed experiment configuration: parsing, defaults, validation.
pse_library(pse_config SRCS config.cc validate.cc DEPS pse_proto)
